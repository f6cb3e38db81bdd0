// Voxelization figures: bench_voxelize MODEL [--up AXIS] [--scale-to MM] [--nozzle MM]
//                                      [--hollow MM] [--repeat N] [--threads N]
// Prints the best and median seconds of N runs; never fails on timing.
#include "bench_options.h"

#include "accrete/core/model.h"
#include "accrete/core/resources.h"
#include "accrete/core/voxelization.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

using namespace accrete;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_voxelize MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] "
                         "[--hollow MM] [--repeat N] [--threads N]\n");
    return 2;
  }
  core::LoadOptions load;
  core::VoxelizeOptions voxelize;
  int repeat = 5, threads = 0;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (bench::applyModelOption(key, value, load, voxelize))
      continue;
    if (key == "--repeat")
      repeat = std::max(1, std::atoi(value));
    else if (key == "--threads")
      threads = std::atoi(value);
  }
  std::optional<tbb::global_control> limit;
  if (threads > 0)
    limit.emplace(tbb::global_control::max_allowed_parallelism, threads);

  try {
    core::Stopwatch loadClock;
    const core::Model model = core::loadModel(argv[1], load);
    const double loadSeconds = loadClock.seconds();
    std::vector<double> seconds;
    core::VoxelGrid grid;
    for (int r = 0; r < repeat; ++r) {
      core::Stopwatch clock;
      grid = core::computeVoxelization(model.mesh, voxelize);
      seconds.push_back(clock.seconds());
    }
    std::sort(seconds.begin(), seconds.end());
    std::printf("model        %s (%zu triangles, %.1f x %.1f x %.1f mm)\n", argv[1],
                model.mesh.triangles.size(), model.size.x(), model.size.y(), model.size.z());
    std::printf("load         %.3f s\n", loadSeconds);
    std::printf("voxel width  %.3f mm (nozzle %.2f mm%s)\n", grid.width, voxelize.nozzle,
                voxelize.hollow ? ", hollow" : "");
    std::printf("grid         %d x %d x %d cells\n", grid.dims.x(), grid.dims.y(), grid.dims.z());
    std::printf("voxels       %lld\n", static_cast<long long>(grid.size()));
    std::printf("voxelize     best %.3f s, median %.3f s over %d runs\n", seconds.front(),
                seconds[seconds.size() / 2], repeat);
    std::printf("peak memory  %.0f MB\n", core::peakMemoryMb());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_voxelize: %s\n", e.what());
    return 1;
  }
  return 0;
}
