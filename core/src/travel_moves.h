#pragma once

// The travel moves between paths (§5.3 gives the arm's poses at the samples only): the head
// retracts along the printing direction, crosses clear of what is printed, the plate and the
// arm itself, and approaches the next path along its direction.

#include "accrete/core/cell_model.h"
#include "accrete/core/print_head.h"
#include "accrete/core/robot_poses.h"

#include "printed_material.h"

#include <Eigen/Geometry>

#include <functional>
#include <vector>

namespace accrete::core {

// One end of a travel: the sample, its printing direction, the rotation about the nozzle it is
// printed at and its configuration.
struct TravelEnd {
  Eigen::Vector3d point, direction;
  double angle = 0.0;
  JointVector q;
};

struct TravelContext {
  const RobotCell& cell;
  Eigen::Isometry3d flangeToPart; // the part frame in the flange frame
  const Material& material;       // every bead of the plan, by the row it ends at
  const PrintHead& head;
  const CellModel& cellModel;
  // The arm's own checks at a configuration (limits, the table, the nozzle and heater block
  // against the links, the box of what is printed before row `before`, itself) for the part
  // frame it puts in the world.
  std::function<bool(const JointVector&, const Eigen::Isometry3d&, int32_t before)> armClear;
  double clearance = 5.0;    // mm the head retracts along the printing direction
  double jointStepRad = 0.0; // the most any joint turns between checked poses
  double stepMm = 1.0;       // the most the tip moves over the part between checked poses
  double tolerance = 0.05;   // mm of contact with the printed beads that counts as none
  bool search = true;        // round what is in the way by a search in joint space, last
};

struct Travel {
  std::vector<JointVector> waypoints; // between the two ends, in order
  bool lowered = false;               // retracted by less than the clearance
  bool lifted = false;                // round the printed part by the safe poses
  bool searched = false;              // round what is in the way by a search in joint space
  bool clear = true; // every checked pose clear (else the last route tried, counted)
  Eigen::Vector3d blockedAt = Eigen::Vector3d::Zero(); // where the tip was, part frame
};

// The travel from `from` to `to` with the rows before `before` printed and `printed` their box
// (the plate's included): first retract, cross and approach; where that meets anything, by the
// safe poses (retracted beyond the printed box along each end's direction, then round its
// bounding sphere). With `from` null: the approach of the first path alone.
Travel planTravel(const TravelEnd* from, const TravelEnd& to, int32_t before,
                  const Eigen::AlignedBox3d& printed, const TravelContext& context);

// Whether the joint-space move from a to b is clear of the beads laid before row `before`, the
// cell and the arm's own checks, at the poses `context` steps it by (the start not checked, the
// end only with `end`); where the tip was at the first contact, part frame, in `at`.
bool jointMoveClear(const JointVector& a, const JointVector& b, bool end, int32_t before,
                    const TravelContext& context, Eigen::Vector3d* at = nullptr);

// q with each of its first `joints` joints turned by whole turns to the value nearest the
// reference's, brought inside the limits by one more turn where that leaves them.
JointVector nearestTurns(JointVector q, const JointVector& reference, const Ur5Parameters& arm,
                         int joints = 6);

// The configuration of ur5Inverse's solutions for `flange` (base frame) nearest `reference`,
// each joint turned to the value nearest the reference's within its limits; false when out of
// reach.
bool nearestConfiguration(const Eigen::Isometry3d& flange, const Ur5Parameters& arm,
                          const JointVector& reference, JointVector& q);

} // namespace accrete::core
