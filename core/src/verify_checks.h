#pragma once

// The verification's checks, shared by its sources: the printed material, the machine's moves
// as the programs make them, and the checks themselves.

#include "accrete/core/cell_model.h"
#include "accrete/core/verify.h"

#include "printed_material.h"

#include <optional>

namespace accrete::core::verify {

constexpr double kPi = 3.14159265358979323846;

Material buildMaterial(const VerifyInput& in);

// The distance from p to the material below it: the tops of the beads laid before row
// `before`, and the plate.
double restingDistance(const Material& m, const ConvexPrism& plate, const Eigen::Vector3d& p,
                       int32_t before);

// The cell around the part in the part frame, as the plan folder describes it: the plate and,
// with a robot, the adapter that carries it.
CellModel cellModel(const VerifyInput& in);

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
  // Per move: a piece of the move into the next row ("# along", "; along"): it and the moves
  // up to that row are one move in the counts.
  std::vector<uint8_t> piece;
  int64_t moves = 0; // the program's moves, pieces included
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
