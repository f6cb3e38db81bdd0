#pragma once

// The verification's checks, shared by its sources: the printed material, the machine's moves
// as the programs make them, and the checks themselves.

#include "accrete/core/verify.h"

#include "bead_index.h"

#include <optional>

namespace accrete::core::verify {

constexpr double kPi = 3.14159265358979323846;

// The beads of the tool-paths, by the row each ends at, and what the checks need per row.
struct Material {
  std::vector<int32_t> path;       // per row: its path's index over the plan
  std::vector<int32_t> layerBegin; // per row: the first row of its layer
  std::vector<int32_t> layerEnd;   // per row: one past the last row of its layer
  std::vector<double> arc;         // per row: arc length along its path, mm
  std::vector<int32_t> bead;       // per row: the bead that ends at it, -1 for none
  double maxRadius = 0.0;
  BeadIndex index;
};
Material buildMaterial(const VerifyInput& in);

// Whether a row is printed into: a bead of non-zero length ends at it.
inline bool extruding(const Material& m, size_t row) {
  return m.bead[row] >= 0;
}

// The least of (distance - radius) between the head at (tip, axis) and the beads laid before
// row `before`, if below -tolerance (a contact, its depth negated); nullopt otherwise. With
// `any` the search stops at the first contact.
std::optional<double> headIntoBeads(const Material& m, const PrintHead& head,
                                    const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
                                    int32_t before, double tolerance, bool any = false);

// The beads laid before row `before` that may come into contact (as headIntoBeads) with the head
// at a pose whose every part lies within `grow` (mm, per PrintHead::Part) of where it is at
// (tip, axis): the short list to test a run of nearby poses against. The head being round, a
// pose whose tip is d away and whose axis turns by a lies within d + a * reach of it.
using HeadGrowth = std::array<double, 3>;
std::vector<const Bead*> beadsNearHead(const Material& m, const PrintHead& head,
                                       const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
                                       int32_t before, double tolerance, const HeadGrowth& grow);
// As headIntoBeads, against `beads` alone (those of them laid before row `before`).
std::optional<double> headIntoCandidates(const std::vector<const Bead*>& beads,
                                         const PrintHead& head, const Eigen::Vector3d& tip,
                                         const Eigen::Vector3d& axis, int32_t before,
                                         double tolerance, bool any = false);

// The head at a run of nearby poses: the beads near them gathered once (beadsNearHead, around
// the middle one, grown by how far the others lie from it), each pose tested against those.
struct HeadPose {
  Eigen::Vector3d tip, axis;
  int32_t before = 0; // the rows laid before it
};
std::vector<std::optional<double>> headRunIntoBeads(const Material& m, const PrintHead& head,
                                                    const std::vector<HeadPose>& run,
                                                    double tolerance, bool any);

// The distance from p to the material below it: the tops of the beads laid before row
// `before`, and the plate.
double restingDistance(const Material& m, const ConvexPrism& plate, const Eigen::Vector3d& p,
                       int32_t before);

// The cell around the part in the part frame: the plate and, with a robot, the adapter that
// carries it.
struct CellModel {
  ConvexPrism plate;
  std::optional<ConvexCylinder> adapter;
};
CellModel cellModel(const VerifyInput& in);

// What of the cell the head at (tip, axis) enters: "plate", "adapter" or nothing.
const char* headIntoCell(const CellModel& cell, const PrintHead& head, const Eigen::Vector3d& tip,
                         const Eigen::Vector3d& axis);

// Ends a check: it ran, `count` of `total` is its fraction, and it fails when it counted
// anything.
inline void conclude(VerifyCheck& c, std::string counted, int64_t total, std::string unit = {}) {
  c.ran = true;
  c.counted = std::move(counted);
  c.total = total;
  c.fraction = total > 0 ? double(c.count) / double(total) : 0.0;
  c.unit = std::move(unit);
  c.passed = c.count == 0;
}

// Appends a location while fewer than `limit` are held.
inline void locate(VerifyCheck& check, int limit, VerifyLocation location) {
  if (int(check.locations.size()) < limit)
    check.locations.push_back(std::move(location));
}

// A machine's moves matched to the tool-path rows and checked along the way.
struct MachineRun {
  std::vector<int64_t> row;      // per move: the row it reaches, -1 for a move between rows
  std::vector<double> extrusion; // per row: what the machine extrudes on the way into it
  std::vector<uint8_t> printed;  // per row: reached from the row before it, extruding
  double strayExtrusion = 0.0;   // extruded on moves that are not from one row to the next
  int64_t strayMoves = 0;
  double maxDirectionErrorDeg = 0.0; // at the rows reached: the nozzle axis against t
  int64_t moves = 0;
  int64_t poses = 0; // checked along the moves
  double seconds = 0.0;
};

// The moves check for robot.script and print.gcode; fills the runs for the checks after it.
void checkMoves(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                const CellModel& cell, VerifyCheck& check, std::optional<MachineRun>& robot,
                std::optional<MachineRun>& gcode, Progress* progress);
void checkCompleteness(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                       const std::optional<MachineRun>& robot,
                       const std::optional<MachineRun>& gcode, VerifyCheck& check);
void checkConsistency(const VerifyInput& in, const VerifyOptions& o,
                      const std::optional<MachineRun>& robot,
                      const std::optional<MachineRun>& gcode, VerifyCheck& check);
void checkVoxelOrder(const VerifyInput& in, const VerifyOptions& o, VerifyCheck& check,
                     Progress* progress);

// p50, p95, p99 and max of `values` (sorted in place).
std::array<double, 4> percentiles(std::vector<double>& values);

} // namespace accrete::core::verify
