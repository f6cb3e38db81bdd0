#pragma once

#include "accrete/core/mesh.h"
#include "accrete/core/plan.h"
#include "accrete/core/platform.h"
#include "accrete/core/voxel_grid.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace accrete::core {

// Writes a plan's outputs into `folder` (normally a StagingFolder's path):
//   report.json  the report (makeReport) with the write stage's own timing added
//   model.ply    the placed, validated mesh in platform coordinates
//   voxels.ply   voxel centres with their cell and attributes
void writePlanOutputs(const Plan& plan, const std::filesystem::path& folder,
                      Progress* progress = nullptr);

void writeMeshPly(const TriangleMesh& mesh, const std::filesystem::path& path);
void writeVoxelsPly(const VoxelGrid& grid, const std::filesystem::path& path);

// What `accrete render DIR` and the GUI read back from an output folder.
struct PlanFolder {
  nlohmann::json report;
  TriangleMesh mesh;
  Platform platform;
  VoxelGrid voxels;
};

// Reads report.json, model.ply and voxels.ply; throws Error naming the file at fault.
PlanFolder readPlanFolder(const std::filesystem::path& folder);

} // namespace accrete::core
