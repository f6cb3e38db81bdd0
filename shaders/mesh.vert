#version 330 core
// Triangle meshes (the model, the platform): positions and normals in world millimetres.

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;

uniform mat4 uViewProjection;
uniform vec3 uColor;
uniform vec4 uClipPlane; // world-space plane; points with dot(plane, p) > 0 are cut away
uniform bool uClipEnabled;

out vec3 vWorldPos;
out vec3 vNormal;
out vec3 vColor;
out vec2 vFaceUV;

void main() {
  vWorldPos = aPosition;
  vNormal = aNormal;
  vColor = uColor;
  vFaceUV = vec2(0.5); // no face edges on meshes
  gl_ClipDistance[0] = uClipEnabled ? -dot(uClipPlane, vec4(aPosition, 1.0)) : 1.0;
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
