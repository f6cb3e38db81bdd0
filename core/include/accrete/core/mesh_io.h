#pragma once

#include "accrete/core/mesh.h"

#include <cstdint>
#include <filesystem>
#include <string>

namespace accrete::core {

// What reading a mesh file found, before validation.
struct MeshFileStats {
  std::string format;           // "stl", "obj", "ply", "off" or "3mf"
  int64_t fileVertices = 0;     // vertices as stored (an STL repeats them per triangle)
  int64_t fileTriangles = 0;    // triangles after triangulating polygons
  int64_t droppedTriangles = 0; // triangles with a repeated vertex after welding
};

// The formats readMeshFile accepts, as error messages name them.
inline constexpr const char* kSupportedMeshFormats = ".stl, .obj, .ply, .off or .3mf";

// True when the extension names a format readMeshFile accepts (case-insensitive).
bool isSupportedMeshFile(const std::filesystem::path& path);

class Progress;

// Reads STL (ASCII and binary), OBJ, PLY, OFF or 3MF through assimp, applies the file's node
// transforms and welds vertices with identical coordinates into one. Assimp's STL import keeps
// a vertex per triangle corner (each carrying its face normal), so the weld is ours: exact
// coordinates, never a tolerance, so that no two distinct vertices are ever merged.
// Throws Error naming the file on anything it cannot read, and on more than `maxTriangles`
// triangles (0: no limit): a binary STL's count is read from its header, before the file is.
// Assimp runs in a child process (a file that crashes it is an error, not the end of the
// program); a cancel of `progress` stops it.
TriangleMesh readMeshFile(const std::filesystem::path& path, MeshFileStats* stats = nullptr,
                          int64_t maxTriangles = 0, Progress* progress = nullptr);

} // namespace accrete::core
