// The machine's moves as its programs make them: robot.script (the UR5) and print.gcode (the
// 5-axis table), matched to the tool-path rows, swept against the printed part, the cell and
// the arm itself; then what of the tool-paths they leave out, and whether the files agree.
#include "accrete/core/geometry.h"
#include "accrete/core/resources.h"
#include "verify_checks.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

namespace accrete::core::verify {

namespace {

// The rows near a point, to match a machine's moves to them.
class RowMatcher {
public:
  RowMatcher(const std::vector<ToolpathRow>& rows, double tolerance)
      : rows_(rows), tolerance_(tolerance), cell_(std::max(4.0 * tolerance, 0.05)) {
    for (size_t s = 0; s < rows.size(); ++s)
      cells_[key(cellOf(rows[s].point))].push_back(int32_t(s));
  }

  // The first row at or after `from` within the tolerance of p: of the next rows first, then,
  // with `jump`, of any later row. Where rows lie closer together than the tolerance (samples
  // added where the direction turns fast), the first whose direction is also the axis'.
  int64_t match(const Eigen::Vector3d& p, const Eigen::Vector3d& axis, int64_t from,
                bool jump) const {
    const int64_t n = int64_t(rows_.size());
    int64_t near = -1;
    for (int64_t s = std::max<int64_t>(0, from); s < std::min(n, from + 64); ++s)
      if ((rows_[size_t(s)].point - p).norm() <= tolerance_) {
        if (aligned(s, axis))
          return s;
        if (near < 0)
          near = s;
      }
    if (near >= 0 || !jump)
      return near;
    const Eigen::Vector3i c = cellOf(p);
    int64_t best = -1, bestAligned = -1;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end())
            continue;
          for (int32_t s : it->second)
            if (s >= from && (rows_[size_t(s)].point - p).norm() <= tolerance_) {
              if (best < 0 || s < best)
                best = s;
              if (aligned(s, axis) && (bestAligned < 0 || s < bestAligned))
                bestAligned = s;
            }
        }
    return bestAligned >= 0 ? bestAligned : best;
  }

private:
  bool aligned(int64_t s, const Eigen::Vector3d& axis) const {
    return rows_[size_t(s)].direction.dot(axis) >= kAligned;
  }
  static constexpr double kAligned = 0.99996192306; // cos 0.5 degrees

  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>().matrix();
  }
  static int64_t key(const Eigen::Vector3i& c) { return cellKey(c); }
  const std::vector<ToolpathRow>& rows_;
  double tolerance_, cell_;
  std::unordered_map<int64_t, std::vector<int32_t>> cells_;
};

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

// A bounding sphere of a convex prism.
std::pair<Eigen::Vector3d, double> sphereOf(const ConvexPrism& p) {
  const Eigen::Vector3d c = p.centre();
  double r = 0.0;
  for (const Eigen::Vector2d& q : p.outline)
    for (double z : {p.zMin, p.zMax})
      r = std::max(r, (Eigen::Vector3d(q.x(), q.y(), z) - c).norm());
  return {c, r};
}

// The arm at a configuration against itself, the table, the head, the cell and the printed
// beads. The links are the planner's capsules (ur5Capsules, from the DH frames); the tests are
// these.
class ArmCheck {
public:
  ArmCheck(const VerifyInput& in, const Material& m, const CellModel& cell, double tolerance)
      : in_(in), m_(m), cell_(cell), tolerance_(tolerance), plate_(sphereOf(cell.plate)) {
    if (cell.adapter) {
      adapterCentre_ = cell.adapter->centre();
      adapterRadius_ = std::hypot(0.5 * cell.adapter->height, cell.adapter->radius);
    }
    head_ = {in.cell.nozzleTip, -in.cell.nozzleAxis.normalized(), 0.0};
  }

  // The part frame in the world at q.
  Eigen::Isometry3d partPose(const JointVector& q) const {
    return partPose(ur5Frames(q, in_.cell.arm));
  }
  Eigen::Isometry3d partPose(const std::array<Eigen::Isometry3d, 7>& frames) const {
    return in_.cell.base * frames[6] * in_.flangeToPart;
  }

  // What the arm at q (its frames) meets first, nullptr when nothing; `before`: the rows printed
  // so far.
  const char* collides(const JointVector& q, const std::array<Eigen::Isometry3d, 7>& frames,
                       const Eigen::Isometry3d& part, int32_t before) const {
    const Ur5Parameters& arm = in_.cell.arm;
    for (int j = 0; j < 6; ++j)
      if (q[j] < arm.lower[j] - 1e-9 || q[j] > arm.upper[j] + 1e-9)
        return "a joint beyond its limits";
    std::array<Capsule, kUr5CapsuleCount> links = ur5Capsules(frames, arm);
    for (Capsule& c : links) {
      c.a = in_.cell.base * c.a;
      c.b = in_.cell.base * c.b;
    }
    for (const auto& [i, j] : kUr5SelfCollisionPairs) {
      const Capsule& u = links[size_t(i)];
      const Capsule& v = links[size_t(j)];
      // Their bounding spheres settle most pairs.
      const double reach = u.radius + v.radius;
      if ((0.5 * (u.a + u.b - v.a - v.b)).norm() -
              0.5 * ((u.b - u.a).norm() + (v.b - v.a).norm()) >=
          reach)
        continue;
      if (segmentSegmentDistance(u.a, u.b, v.a, v.b) < reach)
        return "the arm into itself";
    }
    const Eigen::Isometry3d toPart = part.inverse();
    for (int k = 0; k < kUr5CapsuleCount; ++k) {
      const Capsule& c = links[size_t(k)];
      const double half = 0.5 * (c.b - c.a).norm();
      const Eigen::Vector3d mid = 0.5 * (c.a + c.b);
      if (k > 0) { // the base stands on the table
        if (std::min(c.a.z(), c.b.z()) - c.radius < in_.cell.tableZ)
          return "a link into the table";
        if (in_.head.distance(mid, head_) - half < c.radius &&
            in_.head.distance(ConvexSegment{c.a, c.b}, head_, c.radius, c.radius) < c.radius)
          return "a link into the head";
      }
      const Eigen::Vector3d a = toPart * c.a, b = toPart * c.b, centre = toPart * mid;
      if ((centre - plate_.first).norm() - half - plate_.second < c.radius &&
          convexDistance(ConvexSegment{a, b}, cell_.plate, c.radius, c.radius) < c.radius)
        return "a link into the plate";
      // The last link carries the adapter on its face.
      if (cell_.adapter && k < kUr5CapsuleCount - 1 &&
          (centre - adapterCentre_).norm() - half - adapterRadius_ < c.radius &&
          convexDistance(ConvexSegment{a, b}, *cell_.adapter, c.radius, c.radius) < c.radius)
        return "a link into the adapter";
      // Far from everything printed, a link needs no search.
      if (m_.index.empty() ||
          std::max(0.0, std::sqrt(squaredDistanceToSegment(m_.index.bounds().center(), a, b)) -
                            0.5 * m_.index.bounds().diagonal().norm()) >= c.radius + m_.maxRadius)
        continue;
      if (segmentNearBeads(m_, a, b, c.radius - tolerance_, before))
        return "a link into the printed part";
    }
    return nullptr;
  }

private:
  const VerifyInput& in_;
  const Material& m_;
  const CellModel& cell_;
  double tolerance_;
  std::pair<Eigen::Vector3d, double> plate_;
  Eigen::Vector3d adapterCentre_ = Eigen::Vector3d::Zero();
  double adapterRadius_ = 0.0;
  PrintHead::Pose head_; // the whole head, fixed in the world
};

// The head at (tip, axis), part frame: what it meets first.
const char* headCollides(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                         const PrintHead& head, const CellModel& cell, const Eigen::Vector3d& tip,
                         const Eigen::Vector3d& axis, int32_t before) {
  if (headIntoBeads(m, head, tip, axis, before, o.contactTolerance, true))
    return "the head into the printed part";
  if (const char* what = cell.headInto(head, tip, axis))
    return *what == 'p' ? "the head into the plate" : "the head into the adapter";
  return nullptr;
}

// The segment each printing move lays, pieces included: the row its run of pieces reaches, the
// segment running from the row before it (-1: none, a move that reaches no next row of a path).
std::vector<int64_t> segmentEnds(const MachineRun& run, const std::vector<uint8_t>& printing,
                                 const std::vector<ToolpathRow>& samples) {
  const size_t n = printing.size();
  std::vector<int64_t> end(n, -1);
  for (size_t k = n; k-- > 0;) {
    if (!printing[k])
      continue;
    if (run.row[k] >= 0)
      end[k] = run.row[k] > 0 && !samples[size_t(run.row[k])].pathStart ? run.row[k] : -1;
    else if (run.piece[k] && k + 1 < n)
      end[k] = end[k + 1];
  }
  return end;
}

// A printing move lays its bead where the tip goes: off the segment, the bead is not where the
// tool-paths put it (robot.script moves the joints, print.gcode the axes, in straight lines).
constexpr const char* kOffSegment = "the tip off the segment it prints";
bool offSegment(const VerifyInput& in, const VerifyOptions& o, int64_t end,
                const Eigen::Vector3d& tip) {
  return end > 0 && squaredDistanceToSegment(tip, in.samples[size_t(end - 1)].point,
                                             in.samples[size_t(end)].point) >
                        o.pathTolerance * o.pathTolerance;
}

struct Failure {
  const char* what = nullptr;
  Eigen::Vector3d at = Eigen::Vector3d::Zero(); // the nozzle tip in the part frame
};

double trapezoid(double distance, double speed, double acceleration) {
  if (!(speed > 0.0) || !(acceleration > 0.0))
    return 0.0;
  return distance >= speed * speed / acceleration ? distance / speed + speed / acceleration
                                                  : 2.0 * std::sqrt(distance / acceleration);
}

// The rows that each program's moves reach, and what they extrude on the way (`on`: the
// extruder runs during move k; `extruded`: how much).
// `within`: move k is a piece of the printing move into the next row reached (robot.script's
// "# along" moves), which lays what they extrude together.
void attribute(MachineRun& run, size_t rows, const std::vector<int64_t>& row,
               std::vector<double> extruded, const std::vector<uint8_t>* within = nullptr) {
  run.extrusion.assign(rows, 0.0);
  run.printed.assign(rows, 0);
  int64_t last = -1; // the row the move before reached, through the pieces before it
  for (size_t k = 0; k < row.size(); ++k) {
    const int64_t reachedBefore = last;
    const bool piece = within && (*within)[k] && row[k] < 0;
    last = row[k] >= 0 ? row[k] : piece ? last : -1;
    if (piece && k + 1 < row.size()) {
      extruded[k + 1] += extruded[k]; // laid with the move it is a piece of
      continue;
    }
    if (!(extruded[k] > 1e-9))
      continue;
    const bool along = k > 0 && row[k] > 0 && reachedBefore == row[k] - 1;
    if (along) {
      run.extrusion[size_t(row[k])] += extruded[k];
      run.printed[size_t(row[k])] = 1;
    } else {
      run.strayExtrusion += extruded[k];
      ++run.strayMoves;
    }
  }
}

void robotMoves(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                const CellModel& cell, const RowMatcher& matcher, MachineRun& run,
                std::vector<Failure>& failures) {
  const std::vector<UrScriptMove>& moves = in.script->moves;
  const size_t n = moves.size();
  const ArmCheck arm(in, m, cell, o.contactTolerance);
  PrintHead whole = in.head;
  whole.tipZone = 0.0;
  const Ur5Parameters& p = in.cell.arm;
  const Eigen::Isometry3d tcpInverse = in.script->tcp.inverse();
  const Eigen::Vector3d headAxis = -in.cell.nozzleAxis.normalized();
  // The flange (base frame) of a move's target.
  auto flangeOf = [&](const UrScriptMove& move, const JointVector& q) {
    return move.jointTarget ? ur5Frames(q, p)[6] : move.pose * tcpInverse;
  };
  // Targets, in order: a pose target takes the inverse nearest the configuration before it.
  std::vector<JointVector> q(n);
  std::vector<uint8_t> reachable(n, 1);
  for (size_t k = 0; k < n; ++k) {
    if (moves[k].jointTarget) {
      q[k] = moves[k].q;
      continue;
    }
    const JointVector reference = k > 0 ? q[k - 1] : JointVector::Zero();
    const std::vector<JointVector> s = ur5Inverse(moves[k].pose * tcpInverse, p, &reference);
    reachable[k] = !s.empty();
    q[k] = s.empty() ? reference : s.front();
  }
  run.moves = int64_t(n);
  run.row.assign(n, -1);
  std::vector<int32_t> before(n, 0); // the rows laid before each move starts
  std::vector<double> extruded(n, 0.0);
  std::vector<uint8_t> printingMove(n, 0); // the extruder runs during the move
  for (size_t k = 0; k < n; ++k)
    printingMove[k] = (moves[k].digitalOut >> in.extruderOutput) & 1u;
  int64_t cursor = 0;
  for (size_t k = 0; k < n; ++k) {
    before[k] = int32_t(cursor);
    const Eigen::Isometry3d part = in.cell.base * flangeOf(moves[k], q[k]) * in.flangeToPart;
    const Eigen::Vector3d tip = part.inverse() * in.cell.nozzleTip;
    const bool target = reachable[k] && !moves[k].travel && !moves[k].along;
    const Eigen::Vector3d axis = part.linear().transpose() * headAxis;
    int64_t row = target ? matcher.match(tip, axis, cursor, true) : -1;
    // Back at the row just reached: where a joint winds back a turn over a travel, the path
    // resumes from it.
    if (row < 0 && target && cursor > 0 &&
        matcher.match(tip, axis, cursor - 1, false) == cursor - 1)
      row = cursor - 1;
    run.row[k] = row;
    if (row >= 0) {
      cursor = row + 1;
      run.maxDirectionErrorDeg =
          std::max(run.maxDirectionErrorDeg, angleDeg(part.linear().transpose() * headAxis,
                                                      in.samples[size_t(row)].direction));
    }
    const UrScriptMove& move = moves[k];
    if (!printingMove[k])
      continue;
    // How long the move takes: its time, else the controller's trapezoid on the leading joint
    // (movej) or on the tool's path (movel).
    double seconds = move.t > 0.0 ? move.t : 0.0;
    if (!(seconds > 0.0) && k > 0) {
      if (move.kind == UrScriptMove::Kind::Joint)
        seconds = trapezoid((q[k] - q[k - 1]).cwiseAbs().maxCoeff(), move.v > 0 ? move.v : 1.05,
                            move.a > 0 ? move.a : 1.4);
      else
        seconds = trapezoid(1e-3 * (flangeOf(move, q[k]).translation() -
                                    flangeOf(moves[k - 1], q[k - 1]).translation())
                                       .norm(),
                            move.v > 0 ? move.v : 0.25, move.a > 0 ? move.a : 1.2);
    }
    const double rate = in.extruderAnalogOutput >= 0
                            ? in.extruderFullScale * move.analogOut[size_t(in.extruderAnalogOutput)]
                            : in.extruderRate;
    extruded[k] = rate * seconds;
  }
  run.piece.assign(n, 0);
  for (size_t k = 0; k < n; ++k)
    run.piece[k] = moves[k].along;
  attribute(run, in.samples.size(), run.row, extruded, &run.piece);

  const std::vector<int64_t> segmentEnd = segmentEnds(run, printingMove, in.samples);

  // Along every move; the first starts wherever the arm is, so only its end is checked.
  const double stepRad = o.jointStepDeg * kPi / 180.0;
  failures.assign(n, Failure{});
  std::vector<int32_t> poses(n, 0);
  tbb::parallel_for(size_t(0), n, [&](size_t k) {
    Failure& f = failures[k];
    if (!reachable[k]) {
      f.what = "a pose the arm cannot reach";
      return;
    }
    const bool reachesRow = run.row[k] >= 0;
    // Off a path nothing is laid at the tip: the whole head counts (PrintHead::tipZone).
    const bool printing = printingMove[k];
    const PrintHead& head = printing ? in.head : whole;
    // Printing, the joints move between samples by at most the planner's step, pieces included:
    // a larger turn is the wrist turning over, or a joint wound round, as the bead is laid.
    if (printing && k > 0 && moves[k].kind == UrScriptMove::Kind::Joint &&
        in.jointStepLimitDeg > 0.0 &&
        (q[k] - q[k - 1]).cwiseAbs().maxCoeff() > in.jointStepLimitDeg * kPi / 180.0 + 1e-6) {
      f = {"a joint turning past the step as it prints",
           Eigen::Vector3d(arm.partPose(q[k]).inverse() * in.cell.nozzleTip)};
      return;
    }
    auto check = [&](const JointVector& c, bool end) {
      ++poses[k];
      const std::array<Eigen::Isometry3d, 7> frames = ur5Frames(c, p);
      const Eigen::Isometry3d part = arm.partPose(frames);
      const Eigen::Vector3d tip = part.inverse() * in.cell.nozzleTip;
      const Eigen::Vector3d axis = part.linear().transpose() * headAxis;
      // At a row the head is the rows' own check (head_printed, head_cell).
      const char* what =
          end && reachesRow ? nullptr : headCollides(in, o, m, head, cell, tip, axis, before[k]);
      if (!what)
        what = arm.collides(c, frames, part, before[k]);
      if (!what && offSegment(in, o, segmentEnd[k], tip))
        what = kOffSegment;
      if (what)
        f = {what, tip};
      return what != nullptr;
    };
    if (k == 0) {
      check(q[0], true);
      return;
    }
    if (moves[k].kind == UrScriptMove::Kind::Joint) {
      // At most jointStepDeg of any joint, and at most stepMm of the tip over the part,
      // between the poses checked.
      const JointVector delta = q[k] - q[k - 1];
      const double turn = delta.cwiseAbs().maxCoeff();
      const double travel = tipTravel(
          [&](double s) {
            return Eigen::Vector3d(arm.partPose(q[k - 1] + s * delta).inverse() *
                                   in.cell.nozzleTip);
          },
          turn > stepRad ? 8 : 1);
      const int steps =
          std::max({1, int(std::ceil(turn / stepRad)), int(std::ceil(travel / o.stepMm))});
      for (int j = 1; j <= steps; ++j)
        if (check(q[k - 1] + delta * (double(j) / steps), j == steps))
          return;
      return;
    }
    // movel: the flange along a line, turning evenly; the arm follows by its inverse nearest
    // the step before, and must not turn over on the way.
    const Eigen::Isometry3d a = flangeOf(moves[k - 1], q[k - 1]), b = flangeOf(moves[k], q[k]);
    const Eigen::Quaterniond ra(a.linear()), rb(b.linear());
    auto flangeAt = [&](double s) {
      Eigen::Isometry3d f2 = Eigen::Isometry3d::Identity();
      f2.linear() = ra.slerp(s, rb).toRotationMatrix();
      f2.translation() = a.translation() + s * (b.translation() - a.translation());
      return f2;
    };
    const double turn = ra.angularDistance(rb);
    const double travel = tipTravel(
        [&](double s) {
          return Eigen::Vector3d((in.cell.base * flangeAt(s) * in.flangeToPart).inverse() *
                                 in.cell.nozzleTip);
        },
        turn > stepRad ? 8 : 1);
    const int steps =
        std::max({1, int(std::ceil(travel / o.stepMm)), int(std::ceil(turn / stepRad))});
    JointVector previous = q[k - 1];
    for (int j = 1; j <= steps; ++j) {
      const Eigen::Isometry3d f2 = flangeAt(double(j) / steps);
      const std::vector<JointVector> solutions = ur5Inverse(f2, p, &previous);
      if (solutions.empty()) {
        f = {"a pose the arm cannot reach on the way",
             (in.cell.base * f2 * in.flangeToPart).inverse() * in.cell.nozzleTip};
        return;
      }
      if ((solutions.front() - previous).cwiseAbs().maxCoeff() > 30.0 * kPi / 180.0) {
        f = {"the arm turning over on the way (a singular pose)",
             (in.cell.base * f2 * in.flangeToPart).inverse() * in.cell.nozzleTip};
        return;
      }
      previous = solutions.front();
      if (check(previous, j == steps))
        return;
    }
  });
  for (int32_t p : poses)
    run.poses += p;
}

// Part frame of a table printer's machine pose (table_gcode.h's convention, by its own
// rotations): machine = pivot + R(tilt) Rz(c) (part + offset).
struct TablePart {
  Eigen::Vector3d tip, axis;
};
TablePart tablePart(const GcodeMove& g, const TableKinematics& k) {
  const double tilt = g.tilt * kPi / 180.0, c = g.c * kPi / 180.0;
  const Eigen::Matrix3d r =
      (k.axes == TableAxes::AC ? Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX())
                               : Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()))
          .toRotationMatrix() *
      Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return {r.transpose() * (Eigen::Vector3d(g.x, g.y, g.z) - k.pivot) - k.partOffset,
          r.transpose() * Eigen::Vector3d::UnitZ()};
}

void gcodeMoves(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                const CellModel& cell, const RowMatcher& matcher, MachineRun& run,
                std::vector<Failure>& failures) {
  const std::vector<GcodeMove>& moves = *in.gcode;
  const size_t n = moves.size();
  const TableKinematics& k = in.gcodeOptions.kinematics;
  // Off a path (the rapid moves) nothing is laid at the tip: the whole head counts.
  PrintHead whole = in.head;
  whole.tipZone = 0.0;
  run.moves = int64_t(n);
  run.row.assign(n, -1);
  std::vector<int32_t> before(n, 0);
  std::vector<double> extruded(n, 0.0);
  run.piece.assign(n, 0); // "; along": a piece of the move into the next sample
  int64_t cursor = 0;
  for (size_t i = 0; i < n; ++i) {
    before[i] = int32_t(cursor);
    const TablePart p = tablePart(moves[i], k);
    // A row is reached by a feed move or by the rapid that ends a travel; a rapid on the way
    // (up, across) may match only the row expected next.
    const bool landing = !moves[i].rapid || (i + 1 < n && !moves[i + 1].rapid);
    const int64_t row =
        moves[i].travel || moves[i].along ? -1 : matcher.match(p.tip, p.axis, cursor, landing);
    run.row[i] = row;
    if (row >= 0) {
      cursor = row + 1;
      run.maxDirectionErrorDeg =
          std::max(run.maxDirectionErrorDeg, angleDeg(p.axis, in.samples[size_t(row)].direction));
    }
    extruded[i] = i > 0 ? moves[i].e - moves[i - 1].e : 0.0;
    run.piece[i] = moves[i].along;
  }
  attribute(run, in.samples.size(), run.row, extruded, &run.piece);
  std::vector<uint8_t> printingMove(n, 0);
  for (size_t i = 0; i < n; ++i)
    printingMove[i] = !moves[i].rapid && extruded[i] > 0.0;
  const std::vector<int64_t> segmentEnd = segmentEnds(run, printingMove, in.samples);
  failures.assign(n, Failure{});
  std::vector<int32_t> poses(n, 0);
  // Along every move; the first starts wherever the machine is, so only its end is checked.
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const GcodeMove& a = moves[i > 0 ? i - 1 : 0];
    const GcodeMove& b = moves[i];
    Failure& f = failures[i];
    if (b.tilt < k.minTiltDeg - 1e-9 || b.tilt > k.maxTiltDeg + 1e-9) {
      f = {"the table tilted beyond its travel", tablePart(b, k).tip};
      return;
    }
    auto at = [&](double s) {
      GcodeMove g = a;
      g.x += s * (b.x - a.x);
      g.y += s * (b.y - a.y);
      g.z += s * (b.z - a.z);
      g.tilt += s * (b.tilt - a.tilt);
      g.c += s * (b.c - a.c);
      return tablePart(g, k);
    };
    // What moves the head over the part: its tip's travel and its axis' turn (the head is
    // round, so the table's turn about the nozzle's axis moves nothing), each along eight pieces
    // of the move where the table turns more than a step.
    const bool turning = std::max(std::abs(b.tilt - a.tilt), std::abs(b.c - a.c)) > o.tableStepDeg;
    const int pieces = turning ? 8 : 1;
    double travel = 0.0, turn = 0.0;
    TablePart previous = at(0.0);
    for (int j = 1; j <= pieces; ++j) {
      const TablePart p = at(double(j) / pieces);
      travel += (p.tip - previous.tip).norm();
      turn += angleDeg(p.axis, previous.axis);
      previous = p;
    }
    const int steps =
        std::max({1, int(std::ceil(travel / o.stepMm)), int(std::ceil(turn / o.tableStepDeg))});
    // The poses to check: every step, but the end when it is a row's (the rows' own check).
    const int last = run.row[i] >= 0 ? steps - 1 : steps;
    // In runs of a few poses (headRunIntoBeads).
    constexpr int kRun = 4;
    std::vector<HeadPose> heads;
    for (int j0 = 1; j0 <= last; j0 += kRun) {
      const int count = std::min(kRun, last - j0 + 1);
      heads.clear();
      for (int j = 0; j < count; ++j) {
        const TablePart p = at(double(j0 + j) / steps);
        heads.push_back({p.tip, p.axis, before[i]});
      }
      poses[i] += count;
      const std::vector<std::optional<double>> into =
          headRunIntoBeads(m, b.rapid ? whole : in.head, heads, o.contactTolerance, true);
      for (int j = 0; j < count; ++j) {
        const HeadPose& p = heads[size_t(j)];
        if (into[size_t(j)]) {
          f = {"the head into the printed part", p.tip};
          return;
        }
        if (const char* what = cell.headInto(in.head, p.tip, p.axis)) {
          f = {*what == 'p' ? "the head into the plate" : "the head into the adapter", p.tip};
          return;
        }
        if (offSegment(in, o, segmentEnd[i], p.tip)) {
          f = {kOffSegment, p.tip};
          return;
        }
      }
    }
  });
  for (int32_t p : poses)
    run.poses += p;
}

void summarizeMoves(const VerifyInput& in, const VerifyOptions& o, const char* program,
                    const MachineRun& run, const std::vector<Failure>& failures, VerifyCheck& check,
                    nlohmann::ordered_json& figures) {
  std::map<std::string, int64_t> kinds;
  int64_t failing = 0, moves = 0;
  int64_t last = -1;    // the last row reached, for the locations
  bool counted = false; // the move these pieces belong to has failed already
  for (size_t k = 0; k < failures.size(); ++k) {
    if (run.row[k] >= 0)
      last = run.row[k];
    const bool piece = k < run.piece.size() && run.piece[k];
    moves += !piece;
    const bool again = counted;
    counted = piece && (counted || failures[k].what);
    if (!failures[k].what || again)
      continue;
    ++failing;
    ++kinds[failures[k].what];
    const int64_t row = run.row[k] >= 0 ? run.row[k] : last;
    locate(
        check, o.maxLocations,
        {row, row >= 0 ? in.samples[size_t(row)].layer : 0, failures[k].at, double(k + 1),
         std::string(failures[k].what) + " (" + program + ", move " + std::to_string(k + 1) + ")"});
  }
  nlohmann::ordered_json byKind = nlohmann::ordered_json::object();
  for (const auto& [what, count] : kinds)
    byKind[what] = count;
  figures[program] = {
      {"moves", moves},     {"pieces", run.moves - moves}, {"poses_checked", run.poses},
      {"failing", failing}, {"by_kind", byKind},           {"seconds", run.seconds}};
  check.count += failing;
  check.total += moves;
}

} // namespace

void checkMoves(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                const CellModel& cell, VerifyCheck& check, std::optional<MachineRun>& robot,
                std::optional<MachineRun>& gcode, Progress* progress) {
  const RowMatcher matcher(in.samples, o.matchTolerance);
  nlohmann::ordered_json figures = nlohmann::ordered_json::object();
  auto sweep = [&](const char* program, bool present, std::optional<MachineRun>& run,
                   const auto& moves) {
    if (!present)
      return;
    run.emplace();
    std::vector<Failure> failures;
    const Stopwatch clock;
    moves(in, o, m, cell, matcher, *run, failures);
    run->seconds = clock.seconds();
    summarizeMoves(in, o, program, *run, failures, check, figures);
    check.ran = true;
  };
  sweep("robot.script", in.script && in.hasRobot, robot, robotMoves);
  reportProgress(progress, 0.6);
  sweep("print.gcode", in.gcode && in.hasGcode, gcode, gcodeMoves);
  std::sort(check.locations.begin(), check.locations.end(),
            [](const VerifyLocation& a, const VerifyLocation& b) { return a.sample < b.sample; });
  const bool ran = check.ran;
  conclude(check, "moves into something", check.total);
  check.ran = ran;
  figures["steps"] = {
      {"joint_deg", o.jointStepDeg}, {"table_deg", o.tableStepDeg}, {"tip_mm", o.stepMm}};
  check.figures = figures;
  std::string summary;
  for (const char* program : {"robot.script", "print.gcode"})
    if (figures.contains(program)) {
      const auto& f = figures[program];
      char part[200];
      std::snprintf(part, sizeof part, "%s%s %lld of %lld moves meet something",
                    summary.empty() ? "" : "; ", program,
                    static_cast<long long>(f["failing"].get<int64_t>()),
                    static_cast<long long>(f["moves"].get<int64_t>()));
      summary += part;
      std::string kinds;
      for (const auto& [what, count] : f["by_kind"].items())
        kinds += (kinds.empty() ? " (" : ", ") + std::to_string(count.get<int64_t>()) + " " + what;
      summary += kinds.empty() ? "" : kinds + ")";
    }
  check.summary = summary.empty() ? "no machine program" : summary;
}

void checkCompleteness(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                       const std::optional<MachineRun>& robot,
                       const std::optional<MachineRun>& gcode, VerifyCheck& check) {
  const size_t n = in.samples.size();
  std::vector<uint8_t> inJoints(n, 0), inScript(n, 0), inGcode(n, 0);
  if (in.joints)
    for (int64_t s : in.joints->sample)
      if (s >= 0 && size_t(s) < n)
        inJoints[size_t(s)] = 1;
  auto mark = [&](const std::optional<MachineRun>& run, std::vector<uint8_t>& into) {
    if (run)
      for (int64_t r : run->row)
        if (r >= 0)
          into[size_t(r)] = 1;
  };
  mark(robot, inScript);
  mark(gcode, inGcode);
  int64_t missingJoints = 0, missingScript = 0, missingGcode = 0;
  int64_t robotUnprinted = 0, gcodeUnprinted = 0, leftOut = 0;
  int64_t travelledOver = 0;
  bool previousPresent = true;
  double robotLost = 0.0, gcodeLost = 0.0;
  for (size_t s = 0; s < n; ++s) {
    const bool j = !in.joints || inJoints[s], r = !robot || inScript[s], g = !gcode || inGcode[s];
    missingJoints += !j;
    missingScript += !r;
    missingGcode += !g;
    bool unprintedByRobot = false, unprintedByGcode = false;
    if (extruding(m, s)) {
      if (robot && !robot->printed[s]) {
        ++robotUnprinted;
        robotLost += in.samples[s].extrusion;
        unprintedByRobot = true;
      }
      if (gcode && !gcode->printed[s]) {
        ++gcodeUnprinted;
        gcodeLost += in.samples[s].extrusion;
        unprintedByGcode = true;
      }
    }
    const bool present = j && r && g;
    if (present && previousPresent && (unprintedByRobot || unprintedByGcode)) {
      // Its sample and the one before are reached, but the bead between them is not laid (a
      // travel over its segment); beside a sample left out it is that sample's.
      ++check.count;
      ++travelledOver;
      std::string what = "bead not printed by";
      what += unprintedByRobot ? " robot.script" : "";
      what += unprintedByGcode ? " print.gcode" : "";
      locate(check, o.maxLocations,
             {int64_t(s), in.samples[s].layer, in.samples[s].point, in.samples[s].extrusion, what});
    } else if (!j || !r || !g) {
      ++check.count;
      ++leftOut;
      std::string what = "left out of";
      what += !j ? " joints.csv" : "";
      what += !r ? " robot.script" : "";
      what += !g ? " print.gcode" : "";
      locate(check, o.maxLocations,
             {int64_t(s), in.samples[s].layer, in.samples[s].point, in.samples[s].extrusion, what});
    }
    previousPresent = present;
  }
  // The samples the tool-path stage left out because no direction kept the head out of the cell
  // or the beads laid before them are not in toolpaths.csv: report.json counts and locates them,
  // each given the layer of the nearest sample that is.
  int64_t outOfPaths = 0;
  if (const auto tp = in.report.find("toolpaths"); tp != in.report.end() && tp->is_object()) {
    auto leftOutBy = [&](const char* count, const char* where, const char* what) {
      if (const auto c = tp->find(count); c != tp->end() && c->is_number_integer())
        outOfPaths += std::clamp<int64_t>(c->get<int64_t>(), 0, int64_t(1) << 40); // no overflow
      if (const auto at = tp->find(where); at != tp->end() && at->is_array())
        for (const auto& p : *at) {
          if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() ||
              !p[2].is_number())
            continue;
          const Eigen::Vector3d point(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
          int32_t layer = 0;
          double nearest = std::numeric_limits<double>::infinity();
          for (const auto& sample : in.samples)
            if (const double d = (sample.point - point).squaredNorm(); d < nearest) {
              nearest = d;
              layer = sample.layer;
            }
          locate(check, o.maxLocations, {-1, layer, point, 0.0, what});
        }
    };
    leftOutBy("cell_contacts", "cell_contacts_at_mm",
              "left out of toolpaths.csv (the head would meet the plate or its adapter)");
    leftOutBy("bead_contacts", "bead_contacts_at_mm",
              "left out of toolpaths.csv (the head would meet a bead laid before)");
  }
  check.count += outOfPaths;
  leftOut += outOfPaths;
  conclude(check, travelledOver > 0 ? "samples left out or not printed" : "samples left out",
           int64_t(n) + outOfPaths, "mm");
  check.ran = in.joints || robot || gcode;
  check.worst = std::max(robotLost, gcodeLost);
  check.passed &= robotUnprinted == 0 && gcodeUnprinted == 0;
  check.figures = {{"samples", n},
                   {"left_out_of_toolpaths", outOfPaths},
                   {"missing_from_joints", missingJoints},
                   {"missing_from_robot_script", missingScript},
                   {"missing_from_gcode", missingGcode},
                   {"robot_beads_not_printed", robotUnprinted},
                   {"robot_extrusion_left_out_mm", robotLost},
                   {"gcode_beads_not_printed", gcodeUnprinted},
                   {"gcode_extrusion_left_out_mm", gcodeLost}};
  char line[300];
  std::snprintf(line, sizeof line,
                "%lld of %lld samples left out (toolpaths.csv %lld, joints.csv %lld, robot.script "
                "%lld, print.gcode %lld); beads not printed: robot %lld (%.1f mm), G-code %lld "
                "(%.1f mm)",
                static_cast<long long>(leftOut), static_cast<long long>(int64_t(n) + outOfPaths),
                static_cast<long long>(outOfPaths), static_cast<long long>(missingJoints),
                static_cast<long long>(missingScript), static_cast<long long>(missingGcode),
                static_cast<long long>(robotUnprinted), robotLost,
                static_cast<long long>(gcodeUnprinted), gcodeLost);
  check.summary = line;
}

void checkConsistency(const VerifyInput& in, const VerifyOptions& o,
                      const std::optional<MachineRun>& robot,
                      const std::optional<MachineRun>& gcode, VerifyCheck& check) {
  const nlohmann::json& r = in.report;
  std::vector<std::string> mismatches;
  auto compare = [&](const char* what, double stated, double held, double tolerance = 0.5) {
    if (!(std::abs(stated - held) <= tolerance)) {
      char line[200];
      std::snprintf(line, sizeof line, "%s: report.json says %.6g, the files hold %.6g", what,
                    stated, held);
      mismatches.push_back(line);
    }
  };
  auto number = [&](std::initializer_list<const char*> keys) -> std::optional<double> {
    const nlohmann::json* j = &r;
    for (const char* k : keys) {
      if (!j->is_object() || !j->contains(k))
        return std::nullopt;
      j = &j->at(k);
    }
    return j->is_number() ? std::optional<double>(j->get<double>()) : std::nullopt;
  };
  const size_t n = in.samples.size();
  int64_t paths = 0;
  double extrusion = 0.0;
  bool ordered = true;
  for (size_t s = 0; s < n; ++s) {
    paths += in.samples[s].pathStart;
    extrusion += in.samples[s].extrusion;
    ordered &= s == 0 || in.samples[s].layer >= in.samples[s - 1].layer;
  }
  if (!ordered)
    mismatches.push_back("toolpaths.csv: layers are not in printing order");
  if (auto v = number({"toolpaths", "samples"}))
    compare("tool-path samples", *v, double(n));
  if (auto v = number({"toolpaths", "paths"}))
    compare("tool-paths", *v, double(paths));
  if (auto v = number({"toolpaths", "extrusion_mm"}))
    compare("extrusion (mm)", *v, extrusion, 1e-4 * double(n) + 1e-6 * extrusion);
  // The voxels: the model's and the supports added under missed ones.
  int64_t missed = 0;
  for (int32_t layer : in.voxelLayer)
    missed += layer == 0;
  if (auto v = number({"voxels", "count"}))
    compare("voxels", *v + number({"decomposition", "support_voxels"}).value_or(0.0),
            double(in.voxels.size()));
  if (auto v = number({"decomposition", "missed_voxels"}))
    compare("missed voxels", *v, double(missed));
  if (in.surfaceLayers) {
    std::vector<int32_t> layers = *in.surfaceLayers;
    std::sort(layers.begin(), layers.end());
    const double distinct = double(std::unique(layers.begin(), layers.end()) - layers.begin());
    if (auto v = number({"surfaces", "layers"}))
      compare("working surfaces", *v, distinct);
    if (auto v = number({"surfaces", "triangles"}))
      compare("working surface triangles", *v, double(in.surfaceLayers->size()));
  }
  // joints.csv: rows in order, each putting its sample under the nozzle along its direction.
  int64_t jointMismatch = 0;
  if (in.joints && in.hasRobot) {
    const JointRows& j = *in.joints;
    if (auto v = number({"robot", "samples"}))
      compare("robot samples", *v, double(n));
    if (auto v = number({"robot", "unreachable"}))
      compare(
          "unreachable samples", *v,
          double(int64_t(n) - int64_t(std::set<int64_t>(j.sample.begin(), j.sample.end()).size())));
    if (auto v = number({"robot", "unprinted_segments"})) {
      // The moves between two consecutive samples of a path that do not extrude.
      int64_t travelled = 0;
      for (size_t i = 1; i < j.sample.size(); ++i) {
        const int64_t s = j.sample[i];
        travelled += s == j.sample[i - 1] + 1 && s > 0 && size_t(s) < n &&
                     !in.samples[size_t(s)].pathStart && !j.extruding[i];
      }
      compare("unprinted segments", *v, double(travelled));
    }
    const Eigen::Vector3d headAxis = -in.cell.nozzleAxis.normalized();
    std::vector<uint8_t> off(j.sample.size(), 0);
    tbb::parallel_for(size_t(0), j.sample.size(), [&](size_t i) {
      const int64_t s = j.sample[i];
      // In order; a sample twice in a row where a joint winds back a turn over a travel.
      if (s < 0 || size_t(s) >= n ||
          (i > 0 && (s < j.sample[i - 1] || (s == j.sample[i - 1] && j.extruding[i])))) {
        off[i] = 1;
        return;
      }
      const Eigen::Isometry3d part =
          in.cell.base * ur5Frames(j.joints[i], in.cell.arm)[6] * in.flangeToPart;
      const Eigen::Vector3d tip = part.inverse() * in.cell.nozzleTip;
      const Eigen::Vector3d axis = part.linear().transpose() * headAxis;
      const ToolpathRow& row = in.samples[size_t(s)];
      // Extruding only into the next sample of a path; a move between two such samples may
      // also be a travel (a segment the robot leaves unprinted, which completeness counts).
      const bool extrudes = !row.pathStart && i > 0 && j.sample[i - 1] == s - 1;
      if ((tip - row.point).norm() > o.matchTolerance || angleDeg(axis, row.direction) > 0.05 ||
          (j.extruding[i] && !extrudes))
        off[i] = 1;
    });
    for (size_t i = 0; i < off.size(); ++i)
      if (off[i]) {
        ++jointMismatch;
        const int64_t s = j.sample[i];
        const bool valid = s >= 0 && size_t(s) < n;
        locate(check, o.maxLocations,
               {valid ? s : -1, valid ? in.samples[size_t(s)].layer : 0,
                valid ? in.samples[size_t(s)].point : Eigen::Vector3d::Zero(), double(i + 2),
                "joints.csv line " + std::to_string(i + 2) +
                    " does not put its sample under the nozzle"});
      }
    if (jointMismatch)
      mismatches.push_back(std::to_string(jointMismatch) +
                           " joints.csv rows do not put their sample under the nozzle");
    if (in.script) {
      // The moves that reach a row, in order, are joints.csv's; the travels' waypoints between
      // them reach none.
      const std::vector<UrScriptMove>& all = in.script->moves;
      std::vector<const UrScriptMove*> moves;
      for (size_t k = 0; k < all.size(); ++k)
        if (!robot || (k < robot->row.size() && robot->row[k] >= 0))
          moves.push_back(&all[k]);
      int64_t differ = 0;
      for (size_t i = 0; i < std::min(moves.size(), j.joints.size()); ++i)
        differ +=
            !moves[i]->jointTarget || (moves[i]->q - j.joints[i]).cwiseAbs().maxCoeff() > 1e-5;
      if (moves.size() != j.joints.size())
        mismatches.push_back("robot.script has " + std::to_string(moves.size()) +
                             " moves to samples, joints.csv " + std::to_string(j.joints.size()) +
                             " rows");
      if (differ)
        mismatches.push_back(std::to_string(differ) +
                             " robot.script moves differ from their joints.csv rows");
    }
  }
  if (robot && robot->maxDirectionErrorDeg > 0.05)
    compare("robot.script nozzle axis against t (deg)", 0.0, robot->maxDirectionErrorDeg, 0.05);
  if (gcode) {
    if (auto v = number({"gcode", "samples"}))
      compare("G-code samples", *v, double(n));
    // Near the vertical the table holds C, by up to its hold angle.
    const double held = number({"gcode", "max_held_error_deg"}).value_or(0.0);
    compare("print.gcode nozzle axis against t (deg)", 0.0, gcode->maxDirectionErrorDeg,
            std::max(0.05, held + 0.01));
    // Less what the table cannot reach (table_gcode.h: left out, and said so in report.json).
    const double leftOut = number({"gcode", "left_out_extrusion_mm"}).value_or(0.0);
    if (!in.gcode->empty())
      compare("G-code extrusion (mm)", extrusion - leftOut, in.gcode->back().e,
              1e-4 * double(n) + 1e-3);
  }
  check.count = int64_t(mismatches.size());
  conclude(check, "mismatches", int64_t(n));
  check.fraction = n ? double(jointMismatch) / double(n) : 0.0; // of the joints.csv rows
  check.figures = {{"mismatches", mismatches}};
  std::string summary;
  for (const std::string& m : mismatches)
    summary += (summary.empty() ? "" : "; ") + m;
  check.summary = summary.empty() ? "report.json and the files agree" : summary;
}

} // namespace accrete::core::verify
