#pragma once

// An independent check of a plan's physical claims, from what its output folder holds. The
// checks have geometry of their own (a spatial index of the printed beads, the head as a solid
// of revolution, GJK distances, swept moves) so that a planner bug is not repeated by its
// checker; what they share with the planner is the description of the machine: the head's and
// the arm's dimensions, read from report.json.

#include "accrete/core/plan_io.h"
#include "accrete/core/print_head.h"
#include "accrete/core/progress.h"
#include "accrete/core/robot_poses.h"
#include "accrete/core/table_gcode.h"
#include "accrete/core/urscript.h"
#include "accrete/core/voxel_grid.h"

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace accrete::core {

struct Plan;

// One row of toolpaths.csv.
struct ToolpathRow {
  int32_t layer = 0, region = 0, path = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double extrusion = 0.0; // mm of nominal bead on the segment that ends here
  double thickness = 0.0; // mm, the planner's thickness of the layer there (0: not given)
  std::string role;       // spiral, sliver, gap_fill, bare_spot or support (empty: not given)
  bool pathStart = false; // the first row of a path: reached by a travel
};

// Reads toolpaths.csv's rows exactly as written; throws Error naming the file and line.
std::vector<ToolpathRow> readToolpathRows(std::istream& in, const std::string& name);

// What verify reads of a plan folder.
struct VerifyInput {
  std::string folder; // for messages
  nlohmann::json report;

  // From report.json.
  double layerHeight = 1.0; // nominal, mm
  double pathWidth = 1.0;   // mm
  Platform platform;        // T, where the layers grow from
  ConvexPrism plate;        // the plate the part stands on, part frame (the robot's when given)
  PrintHead head;
  bool hasRobot = false;
  RobotCell cell;
  Eigen::Isometry3d flangeToPart = Eigen::Isometry3d::Identity();
  double extruderRate = 0.0; // mm of full-width bead a second while the extruder's output is on
  int extruderOutput = 0;
  // The most a joint may turn between two samples of a path (the planner's step); 0: not given.
  double jointStepLimitDeg = 0.0;
  // With analog flow control: the analog output that scales the rate, and the rate at 1.0
  // (-1: none, the rate is extruderRate).
  int extruderAnalogOutput = -1;
  double extruderFullScale = 0.0;
  bool hasGcode = false;
  GcodeOptions gcodeOptions; // the table's kinematics and the extrusion letter

  // The files.
  std::vector<ToolpathRow> samples;                  // toolpaths.csv
  std::optional<JointRows> joints;                   // joints.csv
  std::optional<UrScriptProgram> script;             // robot.script
  std::optional<std::vector<GcodeMove>> gcode;       // print.gcode
  VoxelGrid voxels;                                  // voxels.ply, support voxels included
  std::vector<int32_t> voxelLayer;                   // G per voxel, 0 for a missed one
  std::optional<std::vector<int32_t>> surfaceLayers; // layers.ply: the layer of every face
  std::vector<BoundaryEdge> surfaceBoundary;         // layers.ply: each layer's boundary
  std::optional<SurfaceFairness> surfaceFairness;    // layers.ply: folds, crossings, slivers
};

// Reads a plan folder; throws Error naming the file (and line) that cannot be read.
VerifyInput readVerifyInput(const std::filesystem::path& folder);

// The same for a plan in memory: its outputs are written to memory by the writers that write
// the folder and read back by the same readers, so that the window checks what an export holds.
VerifyInput verifyInputOf(const Plan& plan);

struct VerifyOptions {
  double restingLimit = 1.5;                // layer heights: no bead farther from what it rests on
  double restingFigure = 1.25;              // layer heights: the share beyond is reported
  double flowLow = 0.8, flowHigh = 1.2;     // the deposited cross-section against the space
  double flowShare = 0.99;                  // of the extruding length, within [flowLow, flowHigh]
  double flowOver = 1.25, flowUnder = 0.75; // reported shares over and under
  // How deep (mm) a bead may seem to meet the head before it counts: the beads are modelled as
  // round, about this much off a real bead's shape.
  double contactTolerance = 0.05;
  // Moves are checked at poses at most this far apart: no joint of robot.script's turning more
  // than jointStepDeg, the nozzle's axis of print.gcode no more than tableStepDeg over the part,
  // the nozzle tip of either moving no more than stepMm over the part.
  double jointStepDeg = 2.0, tableStepDeg = 1.0, stepMm = 1.0;
  double matchTolerance = 0.02; // mm between a machine move's target and its sample
  // mm the nozzle tip may leave the segment it prints along: a printing move of robot.script
  // moves the joints, not the tip, in a straight line, and lays its bead where the tip goes.
  double pathTolerance = 0.1;
  int64_t accessSamples = 20000; // voxels whose free ray is looked for (all when fewer)
  int accessDirections = 512;    // directions tried from each
  uint64_t seed = 1;             // of the voxels sampled
  int maxLocations = 100;
};

// A place where a check fails.
struct VerifyLocation {
  int64_t sample = -1; // toolpaths.csv row (from 0), -1 when none
  int32_t layer = 0;
  Eigen::Vector3d at = Eigen::Vector3d::Zero(); // part frame, mm
  double value = 0.0;                           // the check's measure there
  std::string what;                             // the kind of failure
};

struct VerifyCheck {
  std::string name; // resting, flow, head_printed, head_cell, moves, completeness,
                    // voxel_order, surfaces, consistency
  bool passed = true;
  bool ran = false;      // false when the folder lacks what it needs
  int64_t count = 0;     // what fails
  std::string counted;   // what `count` counts: beads, samples, moves...
  int64_t total = 0;     // what was checked
  double fraction = 0.0; // of what was checked (of the length, for flow)
  double worst = 0.0;
  std::string unit;                      // of worst
  std::string summary;                   // one line
  std::vector<VerifyLocation> locations; // at most VerifyOptions::maxLocations, printing order
  nlohmann::ordered_json figures = nlohmann::ordered_json::object();
  double seconds = 0.0;
};

struct Verification {
  std::vector<VerifyCheck> checks;
  double secondsMaterial = 0.0; // building the beads' index
  double seconds = 0.0;
  bool passed() const;
  const VerifyCheck* check(const std::string& name) const;
};

// Runs every check that the input has the files for.
Verification computeVerification(const VerifyInput& input, const VerifyOptions& options = {},
                                 Progress* progress = nullptr);

// Adds the verification to the report.json of a written plan folder: its "verify" section, the
// stage's seconds and memory, and the total.
void addVerificationToReport(const std::filesystem::path& folder, const Verification& verification,
                             double peakMemoryMb);

// The report's "verify" section, and read back (in the checks' own order; their figures stay
// in `figures`); throws Error (`name` the file) when it is malformed.
nlohmann::ordered_json verificationToJson(const Verification& verification);
Verification verificationFromJson(const nlohmann::json& section, const std::string& name);

// The locations of the checks that fail, check by check, in their order.
std::vector<VerifyLocation> failureLocations(const Verification& verification);
// One line: "all 9 checks hold" or, for each that fails, its count, for the end of `accrete plan`.
std::string verificationSummary(const Verification& verification);
// A check's worst value with its unit ("1.86 mm", "x3.20", "146.2 deg"), or "-" for the checks
// that only count.
std::string formatWorst(const VerifyCheck& check);
// The table `accrete verify` prints.
std::string verificationTable(const Verification& verification);

} // namespace accrete::core
