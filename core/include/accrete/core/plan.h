#pragma once

#include "accrete/core/decomposition.h"
#include "accrete/core/model.h"
#include "accrete/core/peeling_field.h"
#include "accrete/core/platform.h"
#include "accrete/core/progress.h"
#include "accrete/core/robot_poses.h"
#include "accrete/core/table_gcode.h"
#include "accrete/core/toolpaths.h"
#include "accrete/core/voxel_grid.h"
#include "accrete/core/voxelization.h"
#include "accrete/core/working_surfaces.h"

#include <filesystem>
#include <string>
#include <vector>

namespace accrete::core {

// Every option of a run. Defaults are the paper's where it gives one.
struct PlanOptions {
  LoadOptions load;
  VoxelizeOptions voxelize;
  PlatformOptions platform;
  DecomposeOptions decompose;
  SurfaceOptions surfaces;   // layerHeight < 0: the nozzle diameter (one step of G, §6.2.1)
  ToolpathOptions toolpaths; // pathWidth < 0: the nozzle diameter
  RobotOptions robot;        // the UR5 cell (§5.3)
  GcodeOptions gcode;        // the 5-axis table printer's program
  int threads = 0;           // worker threads; 0: all cores
};

// The layer height a run uses: --layer-height, else d at the default w = 0.8 d (1.25 w).
double layerHeightOf(const PlanOptions& options);

// The pipeline's stages in order. Changing an option re-runs from the first stage it affects.
enum class Stage { Load, Voxelize, Platform, Peel, Grow, Surfaces, Toolpaths, Robot };
const char* stageName(Stage stage);

struct StageRecord {
  std::string name;
  double seconds = 0.0;
  double peakMemoryMb = 0.0; // peak resident memory while the stage ran
};

// All results of one run. Stages read earlier results and never change them.
struct Plan {
  PlanOptions options;
  Model model;
  VoxelGrid voxels;
  Platform platform;
  PeelingField peeling;        // of `voxels`
  Decomposition decomposition; // G, on `voxels` and any support voxels
  WorkingSurfaces surfaces;    // the curved layers S_i (§4.5)
  Toolpaths toolpaths;         // connected spirals and orientations (§5.1-5.2)
  RobotPlan robot;             // one UR5 configuration per sample (§5.3)
  std::vector<StageRecord> stages;
  double secondsTotal = 0.0;
  double peakMemoryMb = 0.0;

  const StageRecord* stage(const std::string& name) const;
  // The plate the layers grow from and the machine carries: the platform stage's, widened by the
  // decomposition under support columns (Decomposition::platform) once it has run.
  const Platform& plate() const {
    return decomposition.platform.outline.empty() ? platform : decomposition.platform;
  }
};

// Runs the pipeline on a model file. Throws Error (bad input or options) or Cancelled.
Plan computePlan(const std::filesystem::path& modelPath, const PlanOptions& options = {},
                 Progress* progress = nullptr);

// Re-runs `plan` from `from` on (up to `until`, for a preview of the earlier stages) with
// `options` (for the GUI's sliders); earlier results are kept. On an exception the plan is
// left unchanged.
void recomputePlan(Plan& plan, Stage from, const PlanOptions& options, Progress* progress = nullptr,
                   Stage until = Stage::Robot);

} // namespace accrete::core
