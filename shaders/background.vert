#version 330 core
// A full-screen triangle from gl_VertexID alone (no buffers): the vertical background gradient.

out float vHeight; // 0 at the bottom edge of the viewport, 1 at the top

void main() {
  vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  vHeight = corner.y * 0.5;
  gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
