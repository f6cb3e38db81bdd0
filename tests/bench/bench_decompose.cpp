// Curved-layer decomposition figures in the shape of the paper's Table 1 and Fig. 13:
//   bench_decompose MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] [--hollow MM]
//                         [--strategy gcfa|sp-gcfa|pg-sp-gcfa|all] [--shadow recursive|incremental]
//                         [--delta-f N] [--threads N]
// Prints one row per strategy; never fails on timing.
#include "accrete/core/growing_field.h"
#include "accrete/core/model.h"
#include "accrete/core/peeling_field.h"
#include "accrete/core/platform.h"
#include "accrete/core/resources.h"
#include "accrete/core/voxelization.h"

#include <tbb/global_control.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

using namespace accrete;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_decompose MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] "
                         "[--hollow MM] [--strategy S|all] [--shadow S] [--delta-f N] "
                         "[--threads N]\n");
    return 2;
  }
  core::LoadOptions load;
  core::VoxelizeOptions voxelize;
  core::GrowOptions grow;
  std::string strategy = "all";
  int threads = 0;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (key == "--up")
      load.up = core::parseUpAxis(value).value_or(core::UpAxis::PosZ);
    else if (key == "--scale-to")
      load.scaleTo = std::atof(value);
    else if (key == "--nozzle")
      voxelize.nozzle = std::atof(value);
    else if (key == "--hollow")
      voxelize.hollow = std::atof(value);
    else if (key == "--strategy")
      strategy = value;
    else if (key == "--shadow")
      grow.shadow = core::parseShadowScheme(value).value_or(core::ShadowScheme::Recursive);
    else if (key == "--delta-f")
      grow.deltaF = std::atoi(value);
    else if (key == "--epsilon")
      grow.epsilon = std::atof(value);
    else if (key == "--threads")
      threads = std::atoi(value);
  }
  std::optional<tbb::global_control> limit;
  if (threads > 0)
    limit.emplace(tbb::global_control::max_allowed_parallelism, threads);

  try {
    const core::Model model = core::loadModel(argv[1], load);
    const core::VoxelGrid grid = core::computeVoxelization(model.mesh, voxelize);
    const core::Platform platform = core::computePlatform(model.mesh, grid.width);
    std::vector<core::GrowStrategy> strategies;
    if (strategy == "all")
      strategies = {core::GrowStrategy::Gcfa, core::GrowStrategy::SpGcfa,
                    core::GrowStrategy::PgSpGcfa};
    else
      strategies = {core::parseGrowStrategy(strategy).value_or(core::GrowStrategy::PgSpGcfa)};

    std::printf("model %s, %.1f x %.1f x %.1f mm, nozzle %.2f mm%s, %lld voxels\n", argv[1],
                model.size.x(), model.size.y(), model.size.z(), voxelize.nozzle,
                voxelize.hollow ? " hollow" : "", static_cast<long long>(grid.size()));
    std::printf("%-11s %9s %7s %8s %8s %9s %9s %9s %9s %8s\n", "strategy", "voxels", "layers",
                "missed", "hulls", "peel s", "grow s", "shadow s", "total s", "peak MB");
    std::optional<core::PeelingField> peeling;
    for (core::GrowStrategy s : strategies) {
      core::resetPeakMemory();
      double peelSeconds = 0.0;
      if (s == core::GrowStrategy::PgSpGcfa && !peeling) {
        peeling = core::computePeelingField(grid, platform);
        peelSeconds = peeling->seconds;
        std::printf("peeling: %d sheets from %lld hulls\n", peeling->sheets,
                    static_cast<long long>(peeling->hulls));
      }
      grow.strategy = s;
      core::Stopwatch clock;
      const core::GrowingField g =
          core::computeGrowingField(grid, platform, peeling ? &*peeling : nullptr, grow);
      const double growSeconds = clock.seconds();
      std::printf("%-11s %9lld %7d %8lld %8lld %9.2f %9.2f %9.2f %9.2f %8.0f\n",
                  core::toString(s).c_str(), static_cast<long long>(grid.size()), g.layers,
                  static_cast<long long>(g.missed), static_cast<long long>(g.shadowHulls),
                  peelSeconds, g.secondsGrowing, g.secondsShadow, peelSeconds + growSeconds,
                  core::peakMemoryMb());
      std::printf(
          "            checks %lld, deferred %lld, sacrificed %lld, shadowed %lld, thresholds "
          "%lld\n",
          static_cast<long long>(g.shadowChecks), static_cast<long long>(g.deferred),
          static_cast<long long>(g.sacrificed), static_cast<long long>(g.shadowedCount),
          static_cast<long long>(g.thresholds));
      if (std::getenv("ACCRETE_BENCH_LIST_MISSED"))
        for (int32_t v = 0; v < int32_t(grid.size()); ++v)
          if (g.layer[size_t(v)] == 0)
            std::printf("            missed %d %d %d%s\n", grid.voxels[v].x(), grid.voxels[v].y(),
                        grid.voxels[v].z(), g.shadowed[size_t(v)] ? " shadowed" : "");
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_decompose: %s\n", e.what());
    return 1;
  }
  return 0;
}
