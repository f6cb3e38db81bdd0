#version 330 core
// One record per exposed voxel face: the cell (i, j, k) and the face direction, expanded here
// into a quad. The scalar comes from its own buffer so that re-colouring uploads only scalars.
//
// Two ways to feed the records, chosen by the renderer (it defines VOXEL_PULLED or not):
//  - instanced: one instance per face, a 4-vertex triangle strip, records as instanced
//    attributes. Best on GPUs.
//  - pulled: one non-instanced draw of 6 vertices per face that fetches its record from buffer
//    textures. Several times faster on llvmpipe, whose per-instance overhead dominates.

#ifdef VOXEL_PULLED
uniform usamplerBuffer uFaces;  // RGBA16UI: i, j, k, direction
uniform samplerBuffer uScalars; // R32F
#else
layout(location = 0) in uvec4 aFace;  // i, j, k, direction (0..5 = -x +x -y +y -z +z)
layout(location = 1) in float aScalar;
#endif

uniform mat4 uViewProjection;
uniform vec3 uOrigin;
uniform float uWidth;
uniform vec2 uRange;        // scalar mapped to the colormap's ends
uniform int uColormap;      // 0 turbo, 1 viridis, 2 grey
uniform vec4 uClipPlane;    // voxels whose centre has dot(plane, c) > 0 are hidden
uniform bool uClipEnabled;

out vec3 vWorldPos;
out vec3 vNormal;
out vec3 vColor;
out vec2 vFaceUV;

// The unit vector along axis 0, 1 or 2.
vec3 axisVector(int axis) { return vec3(equal(ivec3(axis), ivec3(0, 1, 2))); }

// Polynomial approximation of Google's Turbo colormap (Mikhailov 2019).
vec3 turbo(float t) {
  const vec4 kRed4 = vec4(0.13572138, 4.61539260, -42.66032258, 132.13108234);
  const vec4 kGreen4 = vec4(0.09140261, 2.19418839, 4.84296658, -14.18503333);
  const vec4 kBlue4 = vec4(0.10667330, 12.64194608, -60.58204836, 110.36276771);
  const vec2 kRed2 = vec2(-152.94239396, 59.28637943);
  const vec2 kGreen2 = vec2(4.27729857, 2.82956604);
  const vec2 kBlue2 = vec2(-89.90310912, 27.34824973);
  vec4 v4 = vec4(1.0, t, t * t, t * t * t);
  vec2 v2 = v4.zw * v4.z;
  return vec3(dot(v4, kRed4) + dot(v2, kRed2), dot(v4, kGreen4) + dot(v2, kGreen2),
              dot(v4, kBlue4) + dot(v2, kBlue2));
}

// Polynomial fit of matplotlib's viridis.
vec3 viridis(float t) {
  const vec3 c0 = vec3(0.2777273272234177, 0.005407344544966578, 0.3340998053353061);
  const vec3 c1 = vec3(0.1050930431085774, 1.404613529898575, 1.384590162594685);
  const vec3 c2 = vec3(-0.3308618287255563, 0.214847559468213, 0.09509516302823659);
  const vec3 c3 = vec3(-4.634230498983486, -5.799100973351585, -19.33244095627987);
  const vec3 c4 = vec3(6.228269936347081, 14.17993336680509, 56.69055260068105);
  const vec3 c5 = vec3(4.776384997670288, -13.74514537774601, -65.35303263337234);
  const vec3 c6 = vec3(-5.435455855934631, 4.645852612178535, 26.3124352495832);
  return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
}

vec3 colormap(float s) {
  if (isnan(s))
    return vec3(0.55); // no value: neutral grey
  float span = uRange.y - uRange.x;
  float t = clamp(span > 0.0 ? (s - uRange.x) / span : 0.5, 0.0, 1.0);
  if (uColormap == 1)
    return clamp(viridis(t), 0.0, 1.0);
  if (uColormap == 2)
    return vec3(0.15 + 0.8 * t);
  return clamp(turbo(t), 0.0, 1.0);
}

void main() {
#ifdef VOXEL_PULLED
  int faceIndex = gl_VertexID / 6;
  // Vertices 0..5 of a face take corners 0 1 2 2 1 3: two triangles with the strip's winding.
  int k = gl_VertexID - 6 * faceIndex;
  int corner = k < 3 ? k : (k == 5 ? 3 : 5 - k);
  uvec4 face = texelFetch(uFaces, faceIndex);
  float scalar = texelFetch(uScalars, faceIndex).r;
#else
  int corner = gl_VertexID;
  uvec4 face = aFace;
  float scalar = aScalar;
#endif
  // Face frame: normal n along axis dir / 2, negative for even dir; in-face axes u, v with
  // cross(u, v) = n, so that corners (0,0) (1,0) (0,1) (1,1) wind counter-clockwise seen from
  // outside. Arithmetic rather than table look-ups: dynamic indexing is slow on llvmpipe.
  int dir = int(face.w);
  int axis = dir >> 1;
  bool positive = (dir & 1) == 1;
  vec3 n = (positive ? 1.0 : -1.0) * axisVector(axis);
  vec3 next = axisVector(axis == 2 ? 0 : axis + 1);
  vec3 after = axisVector(axis == 0 ? 2 : axis - 1);
  vec3 u = positive ? next : after;
  vec3 v = positive ? after : next;
  vec3 cell = vec3(face.xyz);
  // The face's own corner: cube corner 0 for negative directions, 1 along n for positive ones.
  vec3 base = cell + max(n, vec3(0.0));
  vec2 uv = vec2(float(corner & 1), float((corner >> 1) & 1));
  vec3 world = uOrigin + uWidth * (base + uv.x * u + uv.y * v);

  vWorldPos = world;
  vNormal = n;
  vColor = colormap(scalar);
  vFaceUV = uv;
  gl_Position = uViewProjection * vec4(world, 1.0);

  vec3 centre = uOrigin + uWidth * (cell + 0.5);
  if (uClipEnabled && dot(uClipPlane, vec4(centre, 1.0)) > 0.0)
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0); // every corner outside: the face vanishes
}
