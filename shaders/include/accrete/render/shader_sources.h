#pragma once

#include <string_view>
#include <vector>

namespace accrete::render {

// The GLSL source of an embedded shader file, by its file name in shaders/ ("mesh.vert");
// empty when there is no such file. The views point into static storage.
std::string_view shaderSource(std::string_view name);

// The names of all embedded shader files, sorted.
std::vector<std::string_view> shaderNames();

} // namespace accrete::render
