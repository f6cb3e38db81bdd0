// Curved-layer decomposition figures in the shape of the paper's Table 1 and Fig. 13:
//   bench_decompose MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] [--hollow MM]
//                         [--strategy gcfa|sp-gcfa|pg-sp-gcfa|all] [--shadow recursive|incremental]
//                         [--delta-f N] [--threads N]
// Prints one row per strategy; never fails on timing.
#include "bench_options.h"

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

namespace {

struct Run {
  std::string label;
  std::string path;
  core::LoadOptions load;
  core::VoxelizeOptions voxelize;
};

void printHeader() {
  std::printf("%-22s %-11s %9s %7s %8s %8s %9s %9s %9s %9s %8s\n", "model", "strategy", "voxels",
              "layers", "missed", "checks", "peel s", "grow s", "shadow s", "total s", "peak MB");
}

// One row per strategy: the paper's Table 1 and Fig. 13 columns.
void runModel(const Run& run, core::GrowOptions grow,
              const std::vector<core::GrowStrategy>& strategies, bool listMissed) {
  const core::Model model = core::loadModel(run.path, run.load);
  const core::VoxelGrid grid = core::computeVoxelization(model.mesh, run.voxelize);
  const core::Platform platform = core::computePlatform(model.mesh, grid.width);
  // The peeling field is computed once; only the governed growth uses it, so only its rows
  // count its time.
  core::resetPeakMemory();
  const core::PeelingField peeling = core::computePeelingField(grid, platform);
  for (core::GrowStrategy s : strategies) {
    const double peelSeconds = s == core::GrowStrategy::PgSpGcfa ? peeling.seconds : 0.0;
    grow.strategy = s;
    core::Stopwatch clock;
    const core::GrowingField g = core::computeGrowingField(grid, platform, &peeling, grow);
    const double growSeconds = clock.seconds();
    std::printf("%-22s %-11s %9lld %7d %8lld %8lld %9.2f %9.2f %9.2f %9.2f %8.0f\n",
                run.label.c_str(), core::toString(s).c_str(), static_cast<long long>(grid.size()),
                g.layers, static_cast<long long>(g.missed), static_cast<long long>(g.shadowChecks),
                peelSeconds, g.secondsGrowing, g.secondsShadow, peelSeconds + growSeconds,
                core::peakMemoryMb());
    if (listMissed)
      for (int32_t v = 0; v < int32_t(grid.size()); ++v)
        if (g.layer[size_t(v)] == 0)
          std::printf("    missed %d %d %d%s\n", grid.voxels[v].x(), grid.voxels[v].y(),
                      grid.voxels[v].z(), g.shadowed[size_t(v)] ? " shadowed" : "");
    std::fflush(stdout);
  }
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: bench_decompose MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] "
                 "[--hollow MM] [--strategy S|all] [--shadow S] [--delta-f N] [--epsilon MM] "
                 "[--threads N]\n"
                 "       bench_decompose --suite MODELS_DIR   (the Armadillo and Bunny table)\n");
    return 2;
  }
  core::GrowOptions grow;
  std::vector<core::GrowStrategy> all = {core::GrowStrategy::Gcfa, core::GrowStrategy::SpGcfa,
                                         core::GrowStrategy::PgSpGcfa};
  try {
    if (std::string(argv[1]) == "--suite" && argc >= 3) {
      const std::string dir = argv[2];
      std::vector<Run> runs;
      for (double nozzle : {1.0, 1.5, 2.0}) {
        Run r{"armadillo d=" + std::to_string(nozzle).substr(0, 3), dir + "/armadillo.off", {}, {}};
        r.load.up = core::UpAxis::PosY;
        r.voxelize.nozzle = nozzle;
        runs.push_back(r);
      }
      Run hollowArmadillo{"armadillo hollow 3", dir + "/armadillo.off", {}, {}};
      hollowArmadillo.load.up = core::UpAxis::PosY;
      hollowArmadillo.voxelize.hollow = 3.0;
      runs.push_back(hollowArmadillo);
      for (bool hollow : {false, true}) {
        Run b{hollow ? "bunny 63 hollow 3" : "bunny 63", dir + "/bunny.off", {}, {}};
        b.load.up = core::UpAxis::PosY;
        b.load.scaleTo = 63.0;
        if (hollow)
          b.voxelize.hollow = 3.0;
        runs.push_back(b);
      }
      printHeader();
      for (const Run& r : runs)
        runModel(r, grow, all, false);
      return 0;
    }

    Run run{argv[1], argv[1], {}, {}};
    std::string strategy = "all";
    int threads = 0;
    for (int i = 2; i + 1 < argc; i += 2) {
      const std::string key = argv[i];
      const char* value = argv[i + 1];
      if (bench::applyModelOption(key, value, run.load, run.voxelize))
        continue;
      if (key == "--strategy")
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
    std::vector<core::GrowStrategy> strategies = all;
    if (strategy != "all")
      strategies = {core::parseGrowStrategy(strategy).value_or(core::GrowStrategy::PgSpGcfa)};
    printHeader();
    runModel(run, grow, strategies, std::getenv("ACCRETE_BENCH_LIST_MISSED") != nullptr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_decompose: %s\n", e.what());
    return 1;
  }
  return 0;
}
