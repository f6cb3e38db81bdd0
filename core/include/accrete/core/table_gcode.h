#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace accrete::core {

// G-code for a 5-axis printer whose nozzle is fixed, pointing down (-Z machine), and moves in
// X, Y, Z, while the part sits on a trunnion table that tilts and rotates.
//
// Conventions (angles are degrees in the G-code and in these functions' arguments):
//  - Part frame: the plan's coordinates, z up the platform's build direction, platform top at
//    z = 0. The table frame is the part frame shifted by partOffset: at tilt = c = 0 it is
//    parallel to the machine frame, its z along the table normal.
//  - A-C table: machine point = pivot + Rx(A) * Rz(C) * (part point + partOffset).
//    B-C table: machine point = pivot + Ry(B) * Rz(C) * (part point + partOffset).
//    Rx, Ry, Rz are right-handed rotations about the machine's X, Y, Z axes; C turns the table
//    (and the part with it) about its own normal, then the tilt turns the whole table about
//    machine X (A) or Y (B), both axes through the pivot. So positive angles are the table's
//    physical right-handed rotation; a controller following ISO 841's sense for rotating
//    workpieces (A', C') needs the opposite signs.
//  - Machine X, Y, Z are the nozzle tip's position (the controller applies the tool length).
//  - The nozzle lies along the printing direction t (coming from the +t side, pointing along
//    -t) when the table's rotation takes t to machine +Z.
//  - C is unwrapped (continuous, it may exceed +-360): each pose takes, of the two rotations
//    that put t on +Z, (tilt, C) and (-tilt, C + 180), the nearer to the previous C.
enum class TableAxes {
  AC, // tilt A about machine X, then C about the table normal
  BC, // tilt B about machine Y, then C about the table normal
};

struct TableKinematics {
  TableAxes axes = TableAxes::AC;
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();      // where the axes meet, machine mm
  Eigen::Vector3d partOffset = Eigen::Vector3d::Zero(); // part origin from the pivot, table frame
  // Below this tilt C is held at its previous value: at the vertical C does not change the
  // direction, and near it following the direction exactly would spin the table.
  double singularTiltDeg = 0.5;
  double minTiltDeg = -120.0, maxTiltDeg = 120.0; // the tilt axis' travel
};

// 'A' or 'B'.
char tiltLetter(TableAxes axes);

// The table's rotation from the part (table) frame to the machine frame.
Eigen::Matrix3d tableRotation(double tiltDeg, double cDeg, TableAxes axes);

// Part point -> machine coordinates at the given rotary angles, and back.
Eigen::Vector3d tableToMachine(const Eigen::Vector3d& partPoint, double tiltDeg, double cDeg,
                               const TableKinematics& kinematics);
Eigen::Vector3d machineToTable(const Eigen::Vector3d& machinePoint, double tiltDeg, double cDeg,
                               const TableKinematics& kinematics);
// Directions (no pivot or offset). directionToTable(UnitZ(), ...) is the printing direction
// the nozzle lies along.
Eigen::Vector3d directionToMachine(const Eigen::Vector3d& partDirection, double tiltDeg,
                                   double cDeg, const TableKinematics& kinematics);
Eigen::Vector3d directionToTable(const Eigen::Vector3d& machineDirection, double tiltDeg,
                                 double cDeg, const TableKinematics& kinematics);

// The machine pose for one sample.
struct TablePose {
  double x = 0.0, y = 0.0, z = 0.0; // nozzle tip, machine mm
  double tilt = 0.0;                // A or B, degrees
  double c = 0.0;                   // degrees, unwrapped
  bool beyondLimits = false;        // tilt outside [minTiltDeg, maxTiltDeg]
  bool held = false;                // C held near the vertical (singularTiltDeg)
  double errorDeg = 0.0; // angle between the nozzle axis and t: below singularTiltDeg when held,
                         // rounding otherwise
};

// The pose putting `point` under the nozzle with the nozzle along `direction` (part frame, any
// length but zero), continuous with `previous`. Of the two solutions, one within the tilt's
// travel is preferred, then the one with the smaller C step, then the smaller tilt step. When
// the direction is within singularTiltDeg of the part's +z, C stays at previous.c and the tilt
// is the one nearest the direction.
TablePose tablePose(const Eigen::Vector3d& point, const Eigen::Vector3d& direction,
                    const TablePose& previous, const TableKinematics& kinematics);

// The poses from pa (its tip at a, part frame) to pb (at b) that keep the tip within
// maxDeviation of the segment a-b when the machine moves linearly from each to the next, pb
// last: {pb} when the direct move does, else the ends of the fewest equal pieces (a power of
// two, at most 256) over which the tilt and C turn evenly, each with its point of the segment
// under the nozzle.
std::vector<TablePose> posesAlong(const Eigen::Vector3d& a, const TablePose& pa,
                                  const Eigen::Vector3d& b, const TablePose& pb,
                                  const TableKinematics& k, double maxDeviation);

struct GcodeOptions {
  TableKinematics kinematics;
  char extrusionLetter = 'E';
  double printFeed = 1200.0;  // mm/min of the nozzle in machine XYZ
  double travelFeed = 6000.0; // mm/min, given with the G0 moves for firmware that honours it
  // A travel retracts this far along the printing direction (machine Z: the nozzle's axis),
  // rises to the safe height, turns the table and crosses there, comes down to this far above
  // the next path's first sample and approaches it, mm.
  double clearance = 5.0;
  // The safe height: this far (mm) above the ball about the pivot that holds what is printed so
  // far and `keepClear`, which the part never leaves however the table turns.
  double safeZ = 5.0;
  std::vector<Eigen::Vector3d> keepClear; // part frame: the plate's corners
  // The most the tip may stray from a bead's segment (mm): the machine's axes move linearly
  // while the table turns, so a printing move that turns it far goes through poses along the
  // segment, written as G1 moves marked "; along".
  double maxTipDeviation = 0.05;
  // Whether the head at a pose (part frame: the tip, and the axis from it into the head) comes
  // within `margin` mm of what carries the part (the plate, its adapter; 0: enters them).
  // Between two samples whose own poses are clear the table's linear turn can still dip the head
  // into them: such a move is not printed, and the sample starts a path instead. Null: not
  // checked. Both checks are called from several threads at once.
  using HeadCheck =
      std::function<bool(const Eigen::Vector3d& tip, const Eigen::Vector3d& axis, double margin)>;
  HeadCheck headWithin;
  double headReach = 0.0; // how far the head's points lie from its tip, at most (mm)
  // Whether the head at any of a run of poses (part frame: tip, axis) meets the beads laid
  // before sample `before` (its index among those written). A printing move is checked at the
  // verification's steps (a degree of the nozzle's turn, a millimetre of the tip's travel), both
  // ends left out, in runs of a few poses: where the head meets what is printed, the move is not
  // printed either and the sample starts a path. Null: not checked.
  using PartCheck = std::function<bool(
      const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& poses, int64_t before)>;
  PartCheck headIntoPart;
  int decimals = 4;   // digits after the point of every number, 0..12
  std::string header; // written first, each line as a ';' comment
};

struct GcodeSample {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      // part frame, mm
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ(); // printing direction t, part frame
  // Extruded on the move into this sample. A travel leads to a path's first sample, so its
  // extrusion is not used.
  double extrusion = 0.0;
  // A travel (no extrusion) leads to this sample: the first sample of a path. The first sample
  // of the program is always reached by one.
  bool travelBefore = false;
};

struct GcodeStats {
  int64_t samples = 0;
  int64_t paths = 0;
  // Samples whose tilt is outside the axis' travel: left out of the program (each ends its path
  // and the next sample starts one), and so is a sample left alone between them.
  int64_t beyondLimits = 0;
  int64_t firstBeyondLimit = -1; // index of the first of them
  int64_t leftOut = 0;           // samples not written: those beyond, and those alone between
  double leftOutExtrusion = 0.0; // the bead into and out of them, and of the breaks, not laid
  static constexpr size_t kLocations = 100;
  std::vector<Eigen::Vector3d> leftOutAt; // part frame, the first kLocations
  int64_t held = 0;                       // samples with C held near the vertical
  double maxHeldErrorDeg = 0.0;           // largest direction error of those
  int64_t movesSplit = 0;  // printing moves that go through poses along their segment
  int64_t piecesAdded = 0; // those poses ("; along" moves)
  // Printing moves the head would meet the plate or its adapter on (GcodeOptions::headWithin):
  // their bead is not laid (in leftOutExtrusion), and a travel leads to the sample instead.
  int64_t headBreaks = 0;
  std::vector<Eigen::Vector3d> headBreaksAt; // part frame, the first kLocations
  // Those it would meet the printed part on (GcodeOptions::headIntoPart), the same way.
  int64_t partBreaks = 0;
  std::vector<Eigen::Vector3d> partBreaksAt; // part frame, the first kLocations
  double maxTiltStepDeg = 0.0;               // between consecutive samples of a path
  double maxCStepDeg = 0.0;
  double extrusion = 0.0; // the final (absolute) E
};

// Writes the program: the header as comments, G21 G90, M82 (absolute E: every value is rounded
// once, so rounding does not accumulate) and G92 E0, then for each path a travel (G0 up to the
// safe height, G0 X Y and rotary axes there, G0 down to the first sample) and one
// G1 X Y Z tilt C E move per further sample, F given where it changes, and M2 at the end. A
// sample beyond the tilt's travel is not written (GcodeStats::beyondLimits). The
// text does not depend on the stream's or the global locale. Throws Error for invalid options
// or a sample with a non-finite value or a zero direction. LinuxCNC has no E axis and no M82:
// tests/tools/check_gcode_linuxcnc.sh adapts a program to its interpreter.
GcodeStats writeTableGcode(std::ostream& out, const std::vector<GcodeSample>& samples,
                           const GcodeOptions& options);

// One G0/G1 move read back: the machine state after it (modal values carried, G92 offsets
// applied, so e is the total extruded since the start even across G92 E0).
struct GcodeMove {
  int line = 0; // from 1
  bool rapid = false;
  double x = 0.0, y = 0.0, z = 0.0, tilt = 0.0, c = 0.0, e = 0.0; // mm and degrees
  double feed = 0.0;                                              // mm/min
  // The line's ';' comment starts with "travel": a waypoint between paths (retract, rise,
  // crossing, descent), which reaches no sample even where it passes over one.
  bool travel = false;
  // The comment starts with "along": a piece of the printing move into the next sample.
  bool along = false;
};

// Reads G0/G1 moves with any subset of X Y Z, the tilt letter (A or B, from the kinematics),
// C, the extrusion letter and F. Understood: ';' and '(...)' comments, N line numbers, '*'
// checksums, '%', G20/G21, G90/G91 (all axes and E, as printer firmware does), G92 (sets the
// current position of the axes given), M82/M83 (E absolute/relative). Lines with other G or M
// codes have no move (their axis words are parameters, as with G28 or M92), G2/G3 and other
// motion modes are not followed, and M117/M118 messages are skipped. Throws Error (a
// std::runtime_error) naming the line for a malformed number or an unexpected character.
std::vector<GcodeMove> readGcode(std::istream& in, const GcodeOptions& options);

} // namespace accrete::core
