#pragma once

#include "accrete/core/cell_model.h"
#include "accrete/core/mesh.h"
#include "accrete/core/platform.h"
#include "accrete/core/progress.h"
#include "accrete/core/toolpaths.h"
#include "accrete/core/ur5_kinematics.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace accrete::core {

// The cell of §5.3 (Fig. 9): a UR5 carries the part on a platform bolted to its flange; the
// nozzle is fixed in the world, pointing down. World frame: the robot's base frame (z up, the
// mounting surface at z = 0), millimetres.
struct RobotCell {
  Ur5Parameters arm;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity(); // the base frame in the world
  Eigen::Vector3d nozzleTip = Eigen::Vector3d(450.0, 0.0, 450.0);
  Eigen::Vector3d nozzleAxis = -Eigen::Vector3d::UnitZ(); // the way the nozzle points
  // The plate's top (the part's z = 0) this far out from the flange face along its z, the
  // plate's centre on the flange axis, its x along the flange's x; the adapter under the plate
  // (CellModel). The plate is the platform T the layers grow from.
  AdapterOptions adapter;
  double tableZ = 0.0;    // the surface the robot stands on: no link below it
  double clearance = 5.0; // mm kept between the links and the nozzle, the table and the part
};

// How the robot's extruder follows the thickness of each segment.
enum class FlowControl {
  Speed,  // the extruder runs at one rate; each printing move's tool speed sets what it lays
  Analog, // the tool speed is constant; a standard analog output sets the extruder's rate
};
std::optional<FlowControl> parseFlowControl(const std::string& name); // "speed", "analog"
std::string toString(FlowControl control);

struct RobotOptions {
  RobotCell cell;
  int rotations = 30; // p: platform poses sampled about the nozzle axis per sample
  // The largest change of the rotation about the nozzle axis between consecutive samples of a
  // path, in sampled steps: the orientation is the same for every rotation, so a larger change
  // is only a wrist spin.
  int maxRotationStep = 3;
  // The largest step of any joint between consecutive samples of a path; where none keeps
  // within it, the cheapest is taken and counted as a discontinuity.
  double maxJointStepDeg = 30.0;
  // The layered graph is searched as a beam: after each sample of a path it keeps the
  // configurations whose cost (joint travel, rad) is within beamMargin of the cheapest, at most
  // beamWidth of them, and the cheapest of each arm branch.
  double beamMargin = 4.0;
  int beamWidth = 128;
  double printFeed = 20.0; // mm/s along the path while extruding
  // The fastest a printing move may go at the tool (the UR5's: about 1 m/s), mm/s: with speed
  // control a segment that needs less than the extruder lays in that time is over-extruded (the
  // verification counts it), not ridden faster.
  double maxToolSpeed = 1000.0;
  // The UR5's joint speed limit (180 deg/s), rad/s: report.json counts the printing moves that
  // would need more.
  double maxJointSpeed = 3.14159265358979;
  double travelFeed = 100.0; // mm/s of the part across the jumps between paths
  // How far the head retracts along the printing direction before a travel, and approaches
  // along the next path's after it, mm.
  double travelClearance = 5.0;
  double jointSpeed = 1.0;        // rad/s, the URScript moves' speed limit
  double jointAcceleration = 1.4; // rad/s^2
  int extrusionOutput = 0;        // URScript standard digital output switching the extruder
  // How robot.script lays what each segment needs (Toolpath::extrusionInto).
  FlowControl flowControl = FlowControl::Speed;
  int extruderAnalogOutput = 0; // with FlowControl::Analog: the standard analog output 0 or 1
  // With FlowControl::Analog: the extruder's rate at the output's full scale (1.0), mm of
  // nominal bead a second; negative: twice the print feed (a nominal bead at half scale).
  double analogFullScale = -1.0;
};

// One chosen configuration per reachable sample of the tool-paths, in printing order.
struct RobotPlan {
  RobotCell cell;
  Eigen::Isometry3d flangeToPart = Eigen::Isometry3d::Identity(); // part frame in flange frame
  int rotations = 0;
  std::vector<int64_t> sample;     // the tool-path sample index (over all paths, in order)
  std::vector<JointVector> joints; // radians, unwrapped along the trajectory
  std::vector<uint8_t> extruding;  // the move into this sample extrudes
  std::vector<int32_t> rotation;   // the chosen rotation about the nozzle axis, of `rotations`
  // mm from the sample before (part frame), 0 at the first; along a travel, the tip's path
  // through its waypoints.
  std::vector<double> segmentLength;
  // The travel into each configuration that does not extrude: its waypoints, in order (the
  // retract, the crossing, the approach), every one clear of the printed beads, the cell and the
  // arm itself unless counted in travelsBlocked.
  std::vector<std::vector<JointVector>> travel;
  // The pieces of the printing move into each configuration, in order: where the joints' straight
  // move would take the tip off the segment, configurations along it.
  std::vector<std::vector<JointVector>> along;
  int64_t printingPieces = 0;
  // Printing moves whose head meets a bead laid before or the cell on the way, pieces or not.
  // Of them, those that meet one deeper than verify's tolerance and have a clear travel between
  // their samples are not printed: the head goes over their segments by that travel.
  int64_t printingMovesInContact = 0;
  // Printing moves whose tip no pieces keep on the segment (a wrist singularity, a rotation the
  // flange cannot turn through): travelled over where a clear travel exists, as above.
  int64_t printingMovesOffPath = 0;
  int64_t unprintedSegments = 0;                    // those segments
  double unprintedSegmentLength = 0.0;              // mm of bead
  std::vector<Eigen::Vector3d> unprintedSegmentsAt; // their ends (part frame, at most 100)
  int64_t travels = 0;
  int64_t travelsLowered = 0;  // retracted by half or a quarter of the clearance
  int64_t travelsLifted = 0;   // round the printed part by the safe poses
  int64_t travelsSearched = 0; // round what is in the way by a search in joint space
  int64_t travelsBlocked = 0;  // with no clear route found (the direct one kept)
  // Paths whose start, or end, was chosen again so that a travel between paths is clear.
  int64_t startsChosenAgain = 0, endsChosenAgain = 0;
  std::vector<Eigen::Vector3d> travelBlockedAt; // where (part frame, at most 100)
  // What the move into this sample lays (Toolpath::extrusionInto), mm of nominal bead; 0 when
  // not extruding.
  std::vector<double> segmentExtrusion;
  int64_t samples = 0;          // tool-path samples
  int64_t unreachable = 0;      // samples without a feasible configuration
  int64_t headInCell = 0;       // of them, those whose head meets the plate or its adapter
  double unprintedLength = 0.0; // mm of bead into or out of them, along their paths
  std::vector<Eigen::Vector3d> unreachableAt; // where (part frame, at most 100)
  int64_t candidates = 0;                     // feasible configurations considered
  double maxJointStepDeg = 0.0;       // between consecutive configurations of a path (extruding)
  double maxTravelJointStepDeg = 0.0; // across the jumps between paths
  // Runs that turn a joint past its range, split where they would leave it: the joint winds
  // back a turn over a travel, and the run resumes from the same sample.
  int64_t windups = 0;
  int64_t discontinuities = 0; // samples of a path reached by no step within maxJointStepDeg
  double jointTravel = 0.0;    // sum of |joint steps|, radians
  double printLength = 0.0, travelLength = 0.0; // mm
  double fabricationMinutes = 0.0;              // print length / printFeed + jumps / travelFeed
  double seconds = 0.0;
  // Wall time spent on the search for poses (the inverse kinematics, the checks and the layered
  // graph), and on the printing moves' pieces.
  double secondsPoses = 0.0, secondsPieces = 0.0;
  double secondsTravel = 0.0; // planning the travels
};

// The world pose of the part frame that puts part point c at the nozzle tip with the printing
// direction t along the nozzle (the nozzle on the +t side), turned by `angle` about the nozzle.
Eigen::Isometry3d partPose(const Eigen::Vector3d& c, const Eigen::Vector3d& t, double angle,
                           const RobotCell& cell);

// The part frame in the flange frame for a platform: its centre on the flange axis.
Eigen::Isometry3d flangeToPart(const Platform& platform, const RobotCell& cell);

// The cell the robot carries the plate in: the plate on its adapter, with the adapter and the
// arm's last link kept `cell.clearance` from the head as feasible() keeps them (CellModel's
// carrier), so that the orientations leave the arm a way to hold the plate.
CellModel robotCellModel(const Platform& platform, const RobotCell& cell);

// Whether configuration q keeps clear of itself, the table, the nozzle and heater block (links
// and the flange adapter), and the part's bounding box `partBox` (part frame, platform
// included; an empty box skips it) when the part frame sits at `part` in the world.
bool feasible(const JointVector& q, const RobotCell& cell, const NozzleModel& nozzle,
              const Eigen::AlignedBox3d& partBox, const Eigen::Isometry3d& part);

// §5.3: for each oriented sample the platform poses at p rotations about the nozzle axis and
// their inverse kinematics, the infeasible ones dropped, then one configuration per sample
// minimising sum |a_j - a_j+1|_1 over the layered graph (dynamic programming, across the jumps
// between paths too).
RobotPlan computeRobotPlan(const Toolpaths& toolpaths, const Platform& platform,
                           const TriangleMesh& model, const NozzleModel& nozzle,
                           const RobotOptions& options = {}, Progress* progress = nullptr);

// How long robot.script's printing move into configuration n takes, s (the flow control's
// rule, no faster than the tool's speed limit), and the extruder's rate at the analog output's full
// scale (mm of nominal bead a second).
double printingMoveSeconds(const RobotPlan& robot, const RobotOptions& options, size_t n);
double analogFullScale(const RobotOptions& options);

// What robot.script's printing moves ask of the arm, timed by printingMoveSeconds: the fastest
// tool speed (mm/s) and joint speed (rad/s), and how many moves ask a joint for more than
// RobotOptions::maxJointSpeed.
struct PrintingSpeeds {
  double maxToolSpeed = 0.0;
  double maxJointSpeed = 0.0;
  int64_t moves = 0;
  int64_t beyondJointSpeed = 0;
};
PrintingSpeeds printingSpeeds(const RobotPlan& robot, const RobotOptions& options);

} // namespace accrete::core
