#version 330 core

uniform vec3 uTopColor;
uniform vec3 uBottomColor;

in float vHeight;
out vec4 fragColor;

void main() {
  fragColor = vec4(mix(uBottomColor, uTopColor, clamp(vHeight, 0.0, 1.0)), 1.0);
}
