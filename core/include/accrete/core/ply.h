#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace accrete::core {

// A column of a PLY element: one value per row.
using PlyColumn = std::variant<std::vector<float>, std::vector<double>, std::vector<int32_t>,
                               std::vector<uint8_t>>;

struct PlyProperty {
  std::string name;
  PlyColumn values;
};

struct PlyElement {
  std::string name;
  int64_t count = 0;
  std::vector<PlyProperty> properties;
  // Optional triangle list ("vertex_indices", uchar count + int indices), for faces.
  std::vector<std::array<int32_t, 3>> triangles;
};

// Binary little-endian PLY, readable by MeshLab, CloudCompare and Python's plyfile.
struct PlyFile {
  std::vector<std::string> comments;
  std::vector<PlyElement> elements;

  const PlyElement* find(const std::string& name) const;
};

void writePly(const PlyFile& ply, const std::filesystem::path& path);

// Reads what writePly writes (binary little-endian, scalar properties and triangle lists);
// throws Error naming the file otherwise.
PlyFile readPly(const std::filesystem::path& path);

// The column as doubles, whatever its stored type; throws Error if the property is missing.
std::vector<double> plyColumnAsDouble(const PlyElement& element, const std::string& property,
                                      const std::string& file);

} // namespace accrete::core
