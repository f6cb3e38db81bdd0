// Verification figures:
//   bench_verify DIR                      a plan folder written by `accrete plan`
//   bench_verify MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] [--hollow MM]
// The second plans the model into a temporary folder first. Reports the seconds of reading the
// folder, building the beads' index and each check, the poses swept along the machine's moves,
// the peak memory and the verdict; never fails on timing.
#include "accrete/core/plan.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/resources.h"
#include "accrete/core/verify.h"
#include "bench_options.h"

#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

using namespace accrete;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_verify DIR | MODEL [--up AXIS] [--scale-to MM] "
                         "[--nozzle MM] [--hollow MM]\n");
    return 2;
  }
  std::filesystem::path folder = argv[1];
  std::filesystem::path temporary;
  try {
    if (!std::filesystem::is_directory(folder)) {
      core::PlanOptions options;
      for (int i = 2; i + 1 < argc; i += 2)
        bench::applyModelOption(argv[i], argv[i + 1], options.load, options.voxelize);
      const core::Plan plan = core::computePlan(folder, options);
      temporary =
          std::filesystem::temp_directory_path() / ("bench-verify-" + std::to_string(::getpid()));
      std::filesystem::create_directories(temporary);
      core::writePlanOutputs(plan, temporary);
      std::printf("planned        %s in %.1f s -> %s\n", argv[1], plan.secondsTotal,
                  temporary.string().c_str());
      folder = temporary;
    }
    core::resetPeakMemory();
    core::Stopwatch clock;
    const core::VerifyInput input = core::readVerifyInput(folder);
    const double reading = clock.seconds();
    const core::Verification v = core::computeVerification(input);
    const double total = clock.seconds();
    std::printf("folder         %s: %zu samples, %zu voxels, %zu robot.script moves, %zu "
                "G-code moves\n",
                folder.string().c_str(), input.samples.size(), input.voxels.voxels.size(),
                input.script ? input.script->moves.size() : size_t(0),
                input.gcode ? input.gcode->size() : size_t(0));
    std::printf("seconds        %.2f in all: reading %.2f, the beads' index %.2f, checks %.2f\n",
                total, reading, v.secondsMaterial, v.seconds - v.secondsMaterial);
    for (const core::VerifyCheck& c : v.checks)
      std::printf("  %-13s %6.2f s  %-4s %s\n", c.name.c_str(), c.seconds, c.passed ? "ok" : "FAIL",
                  c.summary.c_str());
    if (const core::VerifyCheck* m = v.check("moves"))
      for (const char* program : {"robot.script", "print.gcode"})
        if (m->figures.contains(program))
          std::printf("poses swept    %s: %lld in %.2f s\n", program,
                      static_cast<long long>(m->figures[program]["poses_checked"].get<int64_t>()),
                      m->figures[program]["seconds"].get<double>());
    std::printf("peak memory    %.0f MB\n", core::peakMemoryMb());
    std::printf("verdict        %s\n", core::verificationSummary(v).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_verify: %s\n", e.what());
    if (!temporary.empty())
      std::filesystem::remove_all(temporary);
    return 1;
  }
  if (!temporary.empty())
    std::filesystem::remove_all(temporary);
  return 0;
}
