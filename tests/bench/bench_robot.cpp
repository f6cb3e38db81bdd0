// Robot pose figures (§5.3):
//   bench_robot MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] [--hollow MM] [--rotations N]
// Plans the model, then reports the pose optimisation: samples, unreachable ones, the largest
// joint step, joint travel, fabrication time and seconds; never fails on timing.
#include "accrete/core/plan.h"
#include "accrete/core/resources.h"
#include "bench_options.h"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace accrete;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_robot MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] "
                         "[--hollow MM] [--rotations N]\n");
    return 2;
  }
  core::PlanOptions options;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (bench::applyModelOption(key, value, options.load, options.voxelize))
      continue;
    if (key == "--rotations")
      options.robot.rotations = std::atoi(value);
  }
  try {
    const core::Plan plan = core::computePlan(argv[1], options);
    const core::RobotPlan& r = plan.robot;
    std::printf("model          %s, %zu paths\n", argv[1], plan.toolpaths.paths.size());
    std::printf("samples        %lld, %lld unreachable, %lld feasible configurations (%d "
                "rotations)\n",
                static_cast<long long>(r.samples), static_cast<long long>(r.unreachable),
                static_cast<long long>(r.candidates), r.rotations);
    std::printf("joint steps    largest %.2f deg along paths, %.2f deg across jumps; %lld "
                "discontinuities, %lld windups\n",
                r.maxJointStepDeg, r.maxTravelJointStepDeg,
                static_cast<long long>(r.discontinuities), static_cast<long long>(r.windups));
    std::printf("joint travel   %.1f rad\n", r.jointTravel);
    std::printf("fabrication    %.1f min (%.0f mm printed at %.0f mm/s, %.0f mm of jumps at %.0f "
                "mm/s)\n",
                r.fabricationMinutes, r.printLength, options.robot.printFeed, r.travelLength,
                options.robot.travelFeed);
    std::printf(
        "seconds        robot %.2f: poses %.2f, pieces %.2f, travels %.2f (plan total %.2f)\n",
        r.seconds, r.secondsPoses, r.secondsPieces, r.secondsTravel, plan.secondsTotal);
    if (const core::StageRecord* s = plan.stage("robot"))
      std::printf("peak memory    %.0f MB in the robot stage\n", s->peakMemoryMb);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_robot: %s\n", e.what());
    return 1;
  }
  return 0;
}
