#include "accrete/core/plan.h"

#include "accrete/core/errors.h"
#include "accrete/core/resources.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <memory>
#include <optional>

namespace accrete::core {

double layerHeightOf(const PlanOptions& options) {
  return options.surfaces.layerHeight > 0.0 ? options.surfaces.layerHeight
                                            : 1.25 * options.voxelize.width();
}

const char* stageName(Stage stage) {
  switch (stage) {
  case Stage::Load:
    return "load";
  case Stage::Voxelize:
    return "voxelize";
  case Stage::Platform:
    return "platform";
  case Stage::Peel:
    return "peel";
  case Stage::Grow:
    return "grow";
  case Stage::Surfaces:
    return "surfaces";
  case Stage::Toolpaths:
    return "toolpaths";
  case Stage::Robot:
    return "robot";
  }
  return "?";
}

const StageRecord* Plan::stage(const std::string& name) const {
  for (const StageRecord& s : stages)
    if (s.name == name)
      return &s;
  return nullptr;
}

namespace {

// Runs one stage: progress, timing and its own peak memory.
template <class F>
void runStage(Plan& plan, Stage stage, Progress* progress, F&& body) {
  const char* name = stageName(stage);
  if (progress)
    progress->beginStage(name);
  resetPeakMemory();
  Stopwatch clock;
  // What escapes a stage says where: a library's failure on this input is the input's problem
  // (exit 2); anything else of ours is a bug, worded as one (exit 1).
  try {
    body();
  } catch (const LibraryError& e) {
    throw LibraryError(std::string("in the ") + name + " stage, " + e.what(),
                       e.file().empty() ? plan.model.path.string() : e.file());
  } catch (const Error&) {
    throw;
  } catch (const Cancelled&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (what.rfind("internal error: ", 0) == 0)
      what.erase(0, 16);
    throw InternalError(std::string("internal error in the ") + name + " stage: " + what);
  }
  StageRecord record{name, clock.seconds(), peakMemoryMb()};
  std::erase_if(plan.stages, [&](const StageRecord& s) { return s.name == record.name; });
  plan.stages.push_back(record);
  if (progress)
    progress->endStage();
}

void runFrom(Plan& plan, Stage from, const std::filesystem::path& path, Progress* progress,
             Stage until = Stage::Robot) {
  const PlanOptions& options = plan.options;
  std::optional<tbb::global_control> threads;
  if (options.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism, size_t(options.threads));
  if (from <= Stage::Load)
    plan.model.path = path; // named by what goes wrong in any stage
  if (from <= Stage::Load && Stage::Load <= until)
    runStage(plan, Stage::Load, progress,
             [&] { plan.model = loadModel(path, options.load, progress); });
  if (from <= Stage::Voxelize && Stage::Voxelize <= until)
    runStage(plan, Stage::Voxelize, progress, [&] {
      try {
        plan.voxels = computeVoxelization(plan.model.mesh, options.voxelize, progress);
        // The pads under low undersides, printed as support: the layers grow from the plate.
        const double pad = options.voxelize.padHeight >= 0.0 ? options.voxelize.padHeight
                                                             : 2.0 * layerHeightOf(options);
        const std::vector<Eigen::Vector3i> pads = padCells(plan.voxels, pad, options.platform.size);
        if (!pads.empty())
          plan.voxels = plan.voxels.withCells(pads, VoxelGrid::Support);
      } catch (Error& e) {
        if (!e.file().empty())
          throw;
        throw Error(e.what(), plan.model.path.string());
      }
    });
  if (from <= Stage::Platform && Stage::Platform <= until)
    runStage(plan, Stage::Platform, progress, [&] {
      plan.platform = computePlatform(plan.model.mesh, options.voxelize.width(), options.platform);
      // An automatic plate stands under the pads' feet too.
      if (plan.platform.automatic) {
        std::vector<Eigen::Vector2d> feet;
        const double r = 0.5 * plan.voxels.width;
        for (size_t v = 0; v < plan.voxels.voxels.size(); ++v)
          if ((plan.voxels.flags[v] & VoxelGrid::Support) && plan.voxels.voxels[v].z() == 0) {
            const Eigen::Vector2d p = plan.voxels.cellCenter(plan.voxels.voxels[v]).head<2>();
            for (const Eigen::Vector2d& q : {Eigen::Vector2d(p + Eigen::Vector2d(-r, -r)),
                                             Eigen::Vector2d(p + Eigen::Vector2d(r, -r)),
                                             Eigen::Vector2d(p + Eigen::Vector2d(r, r)),
                                             Eigen::Vector2d(p + Eigen::Vector2d(-r, r))})
              if (!plan.platform.contains(q))
                feet.push_back(q);
          }
        if (!feet.empty())
          plan.platform = widenedPlatform(plan.platform, feet);
      }
    });
  if (from <= Stage::Peel && Stage::Peel <= until)
    runStage(plan, Stage::Peel, progress, [&] {
      const PeelingOptions& peel = options.decompose.peel;
      plan.peeling = computePeelingField(plan.voxels, plan.platform, peel, progress);
    });
  if (from <= Stage::Grow && Stage::Grow <= until)
    runStage(plan, Stage::Grow, progress, [&] {
      plan.decomposition = computeDecomposition(plan.voxels, plan.platform, plan.peeling,
                                                options.decompose, progress);
    });
  if (from <= Stage::Surfaces && Stage::Surfaces <= until)
    runStage(plan, Stage::Surfaces, progress, [&] {
      SurfaceOptions surfaces = options.surfaces;
      surfaces.layerHeight = layerHeightOf(options);
      plan.surfaces = computeWorkingSurfaces(plan.decomposition.grid, plan.decomposition.growing,
                                             plan.model.mesh, surfaces, progress);
    });
  if (from <= Stage::Toolpaths && Stage::Toolpaths <= until)
    runStage(plan, Stage::Toolpaths, progress, [&] {
      ToolpathOptions toolpaths = options.toolpaths;
      if (!(toolpaths.pathWidth > 0.0))
        toolpaths.pathWidth = 1.25 * plan.voxels.width; // d at the default w = 0.8 d
      const TableKinematics& table = options.gcode.kinematics;
      toolpaths.maxTiltDeg = std::max(std::abs(table.minTiltDeg), std::abs(table.maxTiltDeg));
      plan.toolpaths =
          computeToolpaths(plan.surfaces, plan.decomposition.grid, plan.decomposition.growing,
                           robotCellModel(plan.plate(), options.robot.cell), toolpaths, progress);
    });
  if (from <= Stage::Robot && Stage::Robot <= until)
    runStage(plan, Stage::Robot, progress, [&] {
      plan.robot = computeRobotPlan(plan.toolpaths, plan.plate(), plan.model.mesh,
                                    options.toolpaths.nozzle, options.robot, progress);
    });
  // Stages are listed in pipeline order whatever order they ran in.
  std::stable_sort(
      plan.stages.begin(), plan.stages.end(), [](const StageRecord& a, const StageRecord& b) {
        auto order = [](const std::string& n) {
          for (Stage s : {Stage::Load, Stage::Voxelize, Stage::Platform, Stage::Peel, Stage::Grow,
                          Stage::Surfaces, Stage::Toolpaths, Stage::Robot})
            if (n == stageName(s))
              return int(s);
          return 99;
        };
        return order(a.name) < order(b.name);
      });
  plan.secondsTotal = 0.0;
  plan.peakMemoryMb = 0.0;
  for (const StageRecord& s : plan.stages) {
    plan.secondsTotal += s.seconds;
    plan.peakMemoryMb = std::max(plan.peakMemoryMb, s.peakMemoryMb);
  }
}

} // namespace

Plan computePlan(const std::filesystem::path& modelPath, const PlanOptions& options,
                 Progress* progress) {
  Plan plan;
  plan.options = options;
  runFrom(plan, Stage::Load, modelPath, progress);
  return plan;
}

void recomputePlan(Plan& plan, Stage from, const PlanOptions& options, Progress* progress,
                   Stage until) {
  Plan next = plan;
  next.options = options;
  runFrom(next, from, plan.model.path, progress, until);
  plan = std::move(next);
}

} // namespace accrete::core
