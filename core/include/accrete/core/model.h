#pragma once

#include "accrete/core/mesh.h"
#include "accrete/core/mesh_repair.h"
#include "accrete/core/progress.h"

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace accrete::core {

// The file axis that becomes +z on the platform.
enum class UpAxis { PosX, NegX, PosY, NegY, PosZ, NegZ };
std::optional<UpAxis> parseUpAxis(std::string_view text); // "x", "-y", "+z", ...
std::string toString(UpAxis axis);

struct LoadOptions {
  UpAxis up = UpAxis::PosZ;
  double scale = 1.0;                // factor applied to file units (mm)
  std::optional<double> scaleTo;     // scale so the longest side is this many mm (replaces scale)
  int64_t maxTriangles = 10'000'000; // refuse larger meshes (--max-triangles): a plan holds
                                     // about 360 bytes a triangle at its peak
  bool repair = false;               // repairMesh before validation (--repair)
  RepairOptions repairOptions;
};

// The solid H in platform coordinates: mm, +z up, lowest point at z = 0, bounding box centred
// on x = y = 0, triangles oriented outward.
struct Model {
  std::filesystem::path path;
  std::string format;
  TriangleMesh mesh;
  Eigen::Matrix4d fileToPlatform = Eigen::Matrix4d::Identity();
  int64_t fileVertices = 0;
  int64_t fileTriangles = 0;
  int64_t droppedTriangles = 0;
  int64_t components = 0;
  int64_t flippedComponents = 0;
  double volume = 0.0; // mm^3
  MeshRepair repair;   // what --repair did
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

// Reads, welds, validates, orients and places a model. Throws Error naming the file.
Model loadModel(const std::filesystem::path& path, const LoadOptions& options = {},
                Progress* progress = nullptr);

// The rotation taking the file's `up` axis to +z (a proper rotation: never a mirror).
Eigen::Matrix3d upRotation(UpAxis up);

} // namespace accrete::core
