#include "commands.h"
#include "terminal_progress.h"

#include "accrete/core/errors.h"
#include "accrete/core/output_folder.h"
#include "accrete/core/plan.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/resources.h"
#include "accrete/core/verify.h"

#include <cstdio>
#include <optional>

namespace accrete::app {

void printError(const std::string& message) {
  std::fprintf(stderr, "accrete: error: %s\n", message.c_str());
}

std::filesystem::path defaultModelPath() {
  for (const char* dir : {ACCRETE_SOURCE_ASSETS_DIR, ACCRETE_INSTALL_ASSETS_DIR}) {
    const std::filesystem::path p = std::filesystem::path(dir) / "hook.stl";
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec))
      return p;
  }
  return std::filesystem::path(ACCRETE_SOURCE_ASSETS_DIR) / "hook.stl";
}

std::filesystem::path defaultOutputFolder(const std::filesystem::path& model) {
  return model.stem().string() + ".accrete";
}

int runPlan(const CommandLine& cl) {
  const std::filesystem::path model = *cl.input;
  const std::filesystem::path out = cl.out ? *cl.out : defaultOutputFolder(model);

  TerminalProgress progress(!cl.quiet);
  CancelOnSignal cancelOnSignal(progress);
  std::optional<CancelAfter> timeLimit;
  if (cl.timeLimit)
    timeLimit.emplace(progress, *cl.timeLimit);
  // Check the destination before the work, and stage everything beside it.
  core::StagingFolder staging(out);
  try {
    const core::Plan plan = core::computePlan(model, cl.plan, &progress);
    const core::GcodeStats gcode = core::writePlanOutputs(plan, staging.path(), &progress);
    // The plan as written, checked from its files alone (verify.h).
    std::optional<core::Verification> verification;
    if (cl.verify) {
      core::resetPeakMemory();
      verification =
          core::computeVerification(core::readVerifyInput(staging.path()), {}, &progress);
      core::addVerificationToReport(staging.path(), *verification, core::peakMemoryMb());
    }
    staging.commit();
    progress.clear();
    std::printf("accrete: %s: %lld voxels (%.3g mm) in %.2f s -> %s\n", model.string().c_str(),
                static_cast<long long>(plan.voxels.size()), plan.voxels.width, plan.secondsTotal,
                out.string().c_str());
    // What the machine leaves out is a hole in the part: said, not only counted.
    if (plan.toolpaths.cellContacts > 0)
      std::printf("accrete: %lld samples are left out of the tool-paths: every direction tried "
                  "puts the head into the plate or its adapter there; report.json's "
                  "toolpaths.cell_contacts_at_mm locates them\n",
                  static_cast<long long>(plan.toolpaths.cellContacts));
    if (plan.toolpaths.beadContacts > 0)
      std::printf("accrete: %lld samples are left out of the tool-paths: every direction tried "
                  "puts the head into a bead laid before them there (each path goes on after "
                  "them by a travel); report.json's toolpaths.bead_contacts_at_mm locates them\n",
                  static_cast<long long>(plan.toolpaths.beadContacts));
    if (plan.robot.unreachable > 0)
      std::printf("accrete: %lld samples (%.1f mm of bead) cannot be printed by this cell "
                  "(%lld with the head into the plate or its adapter); report.json's "
                  "robot.unreachable_at_mm locates them\n",
                  static_cast<long long>(plan.robot.unreachable), plan.robot.unprintedLength,
                  static_cast<long long>(plan.robot.headInCell));
    if (plan.robot.unprintedSegments > 0)
      std::printf("accrete: %lld segments (%.1f mm of bead) are not printed by the robot: the "
                  "head would meet a bead laid before as it lays them, or the arm cannot keep the "
                  "tip on them, and goes over them by a travel; report.json's "
                  "robot.unprinted_segments_at_mm locates them\n",
                  static_cast<long long>(plan.robot.unprintedSegments),
                  plan.robot.unprintedSegmentLength);
    if (gcode.leftOut > 0)
      std::printf("accrete: %lld samples (%.1f mm of bead) are left out of print.gcode, %lld of "
                  "them beyond the table's tilt travel (%g to %g deg); report.json's "
                  "gcode.left_out_at_mm locates them\n",
                  static_cast<long long>(gcode.leftOut), gcode.leftOutExtrusion,
                  static_cast<long long>(gcode.beyondLimits),
                  plan.options.gcode.kinematics.minTiltDeg,
                  plan.options.gcode.kinematics.maxTiltDeg);
    if (gcode.headBreaks > 0)
      std::printf("accrete: %lld beads are not printed by print.gcode: the table's turn into them "
                  "would put the head into the plate or its adapter, and a travel leads on "
                  "instead; report.json's gcode.moves_left_out_for_the_cell_at_mm locates them\n",
                  static_cast<long long>(gcode.headBreaks));
    if (gcode.partBreaks > 0)
      std::printf("accrete: %lld beads are not printed by print.gcode: the table's turn into them "
                  "would put the head into what is printed, and a travel leads on instead; "
                  "report.json's gcode.moves_left_out_for_the_part_at_mm locates them\n",
                  static_cast<long long>(gcode.partBreaks));
    if (verification) {
      std::printf("accrete: verify: %s\n", core::verificationSummary(*verification).c_str());
      if (!verification->passed())
        return kExitVerifyFailed;
    }
  } catch (const core::Cancelled&) {
    progress.clear();
    if (!timeLimit || !timeLimit->expired())
      throw;
    // The staging folder goes with the stack: nothing half written, nothing the user had lost.
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g s", *cl.timeLimit);
    printError(model.string() + ": stopped by --time-limit " + limit + " in the " +
               timeLimit->stage() + " stage; nothing written");
    return kExitTimeLimit;
  } catch (...) {
    progress.clear();
    throw;
  }
  return kExitOk;
}

} // namespace accrete::app
