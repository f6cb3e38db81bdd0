#version 330 core
// Shared lighting for meshes and voxel faces: a key light that follows the camera, a fill
// light, a sky/ground hemisphere ambient in world z, and a small specular highlight. Optional
// face edges (voxels) and a millimetre grid on upward faces (the platform).

in vec3 vWorldPos;
in vec3 vNormal;
in vec3 vColor;
in vec2 vFaceUV;

uniform vec3 uEye;
uniform vec3 uKeyLight;   // unit direction towards the light, world space
uniform vec3 uFillLight;  // unit direction towards the light, world space
uniform float uSpecular;  // 0 = matte
uniform float uEdgeStrength; // darkening of voxel face borders, 0 = off
uniform float uGridSpacing;  // mm between grid lines on upward faces, 0 = off
uniform vec3 uGridColor;

out vec4 fragColor;

void main() {
  vec3 n = normalize(vNormal);
  vec3 base = vColor;
  if (!gl_FrontFacing) {
    // Two-sided: inner sides (seen through a cut, or of a mis-oriented triangle) are lit as
    // surfaces but darker, so that a section reads as the inside.
    n = -n;
    base *= 0.62;
  }
  vec3 view = normalize(uEye - vWorldPos);

  if (uGridSpacing > 0.0 && n.z > 0.9) {
    vec2 cell = vWorldPos.xy / uGridSpacing;
    vec2 dist = abs(fract(cell - 0.5) - 0.5) / max(fwidth(cell), vec2(1e-6));
    float line = 1.0 - clamp(min(dist.x, dist.y), 0.0, 1.0);
    base = mix(base, uGridColor, 0.6 * line);
  }

  float key = max(dot(n, uKeyLight), 0.0);
  float fill = max(dot(n, uFillLight), 0.0);
  vec3 ambient = mix(vec3(0.55, 0.52, 0.50), vec3(0.80, 0.84, 0.90), 0.5 + 0.5 * n.z);
  vec3 color = base * (0.38 * ambient + 0.62 * key + 0.22 * fill);
  vec3 halfway = normalize(uKeyLight + view);
  color += uSpecular * pow(max(dot(n, halfway), 0.0), 48.0) * vec3(1.0);

  if (uEdgeStrength > 0.0) {
    // Border lines about one pixel wide, faded out when a face covers only a few pixels.
    vec2 width = max(fwidth(vFaceUV), vec2(1e-6));
    vec2 edge = min(vFaceUV, 1.0 - vFaceUV) / width;
    float line = 1.0 - clamp(min(edge.x, edge.y), 0.0, 1.0);
    float facePixels = 1.0 / max(width.x, width.y);
    float visible = clamp((facePixels - 4.0) / 8.0, 0.0, 1.0);
    color *= 1.0 - uEdgeStrength * line * visible;
  }

  fragColor = vec4(clamp(color, 0.0, 1.0), 1.0);
}
