#include "accrete/core/robot_poses.h"

#include "accrete/core/errors.h"
#include "accrete/core/geometry.h"
#include "accrete/core/print_head.h"
#include "accrete/core/resources.h"
#include "printed_material.h"
#include "travel_moves.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <utility>

namespace accrete::core {

std::optional<FlowControl> parseFlowControl(const std::string& name) {
  if (name == "speed")
    return FlowControl::Speed;
  if (name == "analog")
    return FlowControl::Analog;
  return std::nullopt;
}

std::string toString(FlowControl control) {
  return control == FlowControl::Speed ? "speed" : "analog";
}

double printingMoveSeconds(const RobotPlan& robot, const RobotOptions& options, size_t n) {
  // Speed: the extruder's one rate (a nominal bead at the print feed) for as long as the
  // segment's extrusion takes. Analog: the segment at the print feed.
  const double along =
      options.flowControl == FlowControl::Speed && n < robot.segmentExtrusion.size()
          ? robot.segmentExtrusion[n]
          : robot.segmentLength[n];
  // No faster than the tool can go; a microsecond is what robot.script states a time to.
  return std::max({1e-6, robot.segmentLength[n] / options.maxToolSpeed, along / options.printFeed});
}

PrintingSpeeds printingSpeeds(const RobotPlan& robot, const RobotOptions& options) {
  PrintingSpeeds out;
  for (size_t n = 1; n < robot.joints.size(); ++n) {
    if (!robot.extruding[n])
      continue;
    const double seconds = printingMoveSeconds(robot, options, n);
    const double joint = (robot.joints[n] - robot.joints[n - 1]).cwiseAbs().maxCoeff() / seconds;
    out.maxToolSpeed = std::max(out.maxToolSpeed, robot.segmentLength[n] / seconds);
    out.maxJointSpeed = std::max(out.maxJointSpeed, joint);
    ++out.moves;
    out.beyondJointSpeed += joint > options.maxJointSpeed;
  }
  return out;
}

double analogFullScale(const RobotOptions& options) {
  return options.analogFullScale > 0.0 ? options.analogFullScale : 2.0 * options.printFeed;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapAngle(double a) {
  return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi));
}

// Added to the cost of a step along a path that no smooth step can replace.
constexpr double kDiscontinuityCost = 1000.0;

constexpr uint8_t kOtherTurn = 0x80; // Candidate::solution's flag: q6 one turn from the IK's
constexpr uint8_t kBranch = 0x07;    // Candidate::solution's arm branch (Ur5Solution::branch)

// The last joint's other value one turn away (the inverse returns it in [-pi, pi]).
double otherTurn(double q6) {
  return q6 + (q6 > 0.0 ? -2.0 * kPi : 2.0 * kPi);
}

// The distance from a segment to a box, sampled every `step` along it (low by at most step/2).
double segmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::AlignedBox3d& box, double step) {
  const int pieces = std::max(1, int(std::ceil((b - a).norm() / step)));
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= pieces; ++k)
    best = std::min(best, box.exteriorDistance(a + (b - a) * (double(k) / pieces)));
  return best;
}

// Whether two capsules come closer than `gap`; their bounding spheres (about their middles, of
// their half lengths `uHalf` and `vHalf`) rule most pairs out.
bool closerThan(const Capsule& u, double uHalf, const Capsule& v, double vHalf, double gap) {
  const double reach = u.radius + v.radius + gap;
  const double spheres = uHalf + vHalf + reach;
  if ((0.5 * (u.a + u.b - v.a - v.b)).squaredNorm() >= spheres * spheres)
    return false;
  return segmentSegmentDistance(u.a, u.b, v.a, v.b) < reach;
}

double halfLength(const Capsule& c) {
  return 0.5 * (c.b - c.a).norm();
}

struct Candidate {
  JointVector q;
  uint8_t rotation = 0;
  uint8_t solution = 0; // the arm's branch, and kOtherTurn
};

} // namespace

namespace {

// The part turned by `turn` with its point c at the nozzle tip.
Eigen::Isometry3d turnedPart(const Eigen::Vector3d& c, const Eigen::Quaterniond& turn,
                             const RobotCell& cell) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = turn.toRotationMatrix();
  pose.translation() = cell.nozzleTip - pose.linear() * c;
  return pose;
}

} // namespace

Eigen::Isometry3d partPose(const Eigen::Vector3d& c, const Eigen::Vector3d& t, double angle,
                           const RobotCell& cell) {
  const Eigen::Vector3d up = -cell.nozzleAxis.normalized();
  const Eigen::Quaterniond toUp = Eigen::Quaterniond::FromTwoVectors(t.normalized(), up);
  return turnedPart(c, Eigen::Quaterniond(Eigen::AngleAxisd(angle, up)) * toUp, cell);
}

namespace {

// The part's poses for the rotations about the nozzle (partPose) with what they share computed
// once: each rotation's quaternion, and per sample the turn of its direction onto the nozzle's
// axis (onto). The same values to the bit as partPose's.
class RotatedPoses {
public:
  RotatedPoses(const RobotCell& cell, int rotations)
      : cell_(cell), up_(-cell.nozzleAxis.normalized()) {
    spins_.reserve(size_t(rotations));
    for (int k = 0; k < rotations; ++k)
      spins_.emplace_back(Eigen::AngleAxisd(2.0 * kPi * k / rotations, up_));
  }
  Eigen::Quaterniond onto(const Eigen::Vector3d& t) const {
    return Eigen::Quaterniond::FromTwoVectors(t.normalized(), up_);
  }
  Eigen::Isometry3d pose(const Eigen::Vector3d& c, const Eigen::Quaterniond& onto, int k) const {
    return turnedPart(c, spins_[size_t(k)] * onto, cell_);
  }

private:
  const RobotCell& cell_;
  Eigen::Vector3d up_;
  std::vector<Eigen::Quaterniond> spins_;
};

} // namespace

Eigen::Isometry3d flangeToPart(const Platform& platform, const RobotCell& cell) {
  const Eigen::Vector2d centre = platform.centre();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(-centre.x(), -centre.y(), cell.adapter.offset);
  return t;
}

namespace {

// The checks of feasible(), split so that those fixed by the flange's pose alone (the last link,
// the adapter) run once per platform pose, before its inverse kinematics.
class CellCheck {
public:
  CellCheck(const RobotCell& cell, const NozzleModel& nozzle, const Eigen::AlignedBox3d& partBox)
      : cell_(cell), box_(partBox) {
    // The nozzle's cone, then its heater block and the carriage above it, as capsules along the
    // nozzle axis from the tip. The cone's capsule starts a radius up, so that its cap ends at the
    // tip and still holds the cone: below the tip is the platform, at the first layer.
    const Eigen::Vector3d up = -cell.nozzleAxis.normalized();
    const double coneRadius = nozzle.coneLength * std::tan(nozzle.coneHalfAngleDeg * kPi / 180.0);
    const double blockRadius = 0.5 * std::sqrt(2.0) * nozzle.blockWidth;
    const Eigen::Vector3d coneTop = cell.nozzleTip + nozzle.coneLength * up;
    head_[0] = {cell.nozzleTip + coneRadius * up, coneTop, coneRadius};
    // The block's capsule starts a radius above its bottom face and is widened by sqrt(2) so that
    // it holds that face's rim too; the capsules only say where the exact head is to be asked.
    head_[1] = {coneTop + blockRadius * up,
                coneTop + (nozzle.blockHeight + nozzle.carriageLength) * up,
                std::sqrt(2.0) * blockRadius};
    for (int i = 0; i < 2; ++i)
      headHalf_[i] = halfLength(head_[i]);
    // The links are rigid: their lengths are those of any configuration.
    const std::array<Capsule, kUr5CapsuleCount> links =
        ur5Capsules(ur5Trig(JointVector::Zero()), cell.arm);
    for (int i = 0; i < kUr5CapsuleCount; ++i)
      linkHalf_[size_t(i)] = halfLength(links[size_t(i)]);
    whole_ = PrintHead::of(nozzle, 1.0);
    pose_ = {cell.nozzleTip, up, 0.0};
    adapterLength_ = std::max(0.0, cell.adapter.offset + (box_.isEmpty() ? 0.0 : box_.min().z()));
  }

  // The last link (wrist 3, ending at the flange face) and the adapter from the flange to the
  // platform's bottom, for the flange at `flange` (world) and the part frame at `part`.
  bool flangeClear(const Eigen::Isometry3d& flange, const Eigen::Isometry3d& part) const {
    const Eigen::Vector3d face = flange.translation(), axis = flange.linear().col(2);
    const Capsule wrist{face - cell_.arm.d6 * axis, face, cell_.arm.capsuleRadii[6]};
    if (std::min(wrist.a.z(), wrist.b.z()) - wrist.radius < cell_.tableZ + cell_.clearance)
      return false;
    // The adapter: a capsule along its axis whose cap stops the clearance short of the
    // platform, and its end's rim every 45 degrees where the platform does not cover it.
    const double r = cell_.adapter.radius;
    const Capsule adapter{face, face + std::max(0.0, adapterLength_ - r - cell_.clearance) * axis,
                          r};
    if (nearHead(wrist, halfLength(wrist)) || nearHead(adapter, halfLength(adapter)))
      return false;
    // The rim lies within r of its centre: far enough from the head, none of it is near.
    const Eigen::Vector3d end = face + adapterLength_ * axis;
    bool near = false;
    for (const Capsule& h : head_) {
      const double reach = r + h.radius + cell_.clearance;
      near |= squaredDistanceToSegment(end, h.a, h.b) < reach * reach;
    }
    if (!near)
      return true;
    const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
    const Eigen::Isometry3d toPart = part.inverse();
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d rim = end + r * (std::cos(k * kPi / 4) * u + std::sin(k * kPi / 4) * v);
      // Under the platform, within a micron: the adapter is as wide as the plate allows, so its
      // rim touches the plate's edge, and rounding must not take it out from under the plate.
      const Eigen::Vector3d local = toPart * rim;
      constexpr double kUnder = 1e-6;
      if (!box_.isEmpty() && local.x() >= box_.min().x() - kUnder &&
          local.x() <= box_.max().x() + kUnder && local.y() >= box_.min().y() - kUnder &&
          local.y() <= box_.max().y() + kUnder)
        continue;
      if (whole_.distance(rim, pose_) < cell_.clearance)
        return false;
    }
    return true;
  }

  // The rest, for configuration q: the limits, the table, the nozzle, the part and platform
  // by their box (its bounding sphere first; the wrist's last two links hold the platform from
  // below, kept apart from it by the adapter), and the arm itself. `printed`: the box of what is
  // printed so far and the plate, for the part's (the whole part's when null).
  bool armClear(const JointVector& q, const JointTrig& trig, const Eigen::Isometry3d& part,
                const Eigen::AlignedBox3d* printed = nullptr) const {
    const Eigen::AlignedBox3d& box = printed ? *printed : box_;
    if (!withinLimits(q, cell_.arm))
      return false;
    std::array<Capsule, kUr5CapsuleCount> links = ur5Capsules(trig, cell_.arm);
    for (Capsule& c : links) {
      c.a = cell_.base * c.a;
      c.b = cell_.base * c.b;
    }
    for (int i = 1; i < kUr5CapsuleCount - 1; ++i) // the base stands on the table
      if (std::min(links[i].a.z(), links[i].b.z()) - links[i].radius <
          cell_.tableZ + cell_.clearance)
        return false;
    for (int i = 1; i < kUr5CapsuleCount - 1; ++i)
      if (nearHead(links[i], linkHalf_[size_t(i)]))
        return false;
    if (!box.isEmpty()) {
      const Eigen::Vector3d centre = part * box.center();
      const double radius = 0.5 * box.diagonal().norm();
      const Eigen::Isometry3d toPart = part.inverse();
      for (int i = 0; i < kUr5CapsuleCount - 2; ++i) {
        const double reach = links[i].radius + cell_.clearance;
        const double step = 10.0;
        if (std::sqrt(squaredDistanceToSegment(centre, links[i].a, links[i].b)) >=
            radius + reach + 0.5 * step)
          continue;
        if (segmentBoxDistance(toPart * links[i].a, toPart * links[i].b, box, step) <
            reach + 0.5 * step)
          return false;
      }
    }
    for (const auto& [i, j] : kUr5SelfCollisionPairs) // as ur5SelfCollides, from the capsules
      if (closerThan(links[size_t(i)], linkHalf_[size_t(i)], links[size_t(j)], linkHalf_[size_t(j)],
                     0.0))
        return false;
    return true;
  }

private:
  // Whether the capsule comes within the clearance of the head: the capsules that hold the head
  // first, then the head as verify sees it (its cone, heater block and carriage).
  bool nearHead(const Capsule& c, double half) const {
    const double reach = c.radius + cell_.clearance;
    for (int i = 0; i < 2; ++i)
      if (closerThan(c, half, head_[i], headHalf_[i], cell_.clearance))
        return whole_.distance(ConvexSegment{c.a, c.b}, pose_, reach, reach) < reach;
    return false;
  }

  const RobotCell& cell_;
  Eigen::AlignedBox3d box_;
  Capsule head_[2];
  double headHalf_[2] = {0.0, 0.0};
  std::array<double, kUr5CapsuleCount> linkHalf_{};
  PrintHead whole_;
  PrintHead::Pose pose_;
  double adapterLength_ = 0.0;
};

} // namespace

CellModel robotCellModel(const Platform& platform, const RobotCell& cell) {
  return cellModel(platform, cell.adapter, cell.arm.d6, cell.arm.capsuleRadii[6], cell.clearance);
}

bool feasible(const JointVector& q, const RobotCell& cell, const NozzleModel& nozzle,
              const Eigen::AlignedBox3d& partBox, const Eigen::Isometry3d& part) {
  const CellCheck check(cell, nozzle, partBox);
  return check.flangeClear(cell.base * ur5Forward(q, cell.arm), part) &&
         check.armClear(q, ur5Trig(q), part);
}

RobotPlan computeRobotPlan(const Toolpaths& toolpaths, const Platform& platform,
                           const TriangleMesh& model, const NozzleModel& nozzle,
                           const RobotOptions& options, Progress* progress) {
  Stopwatch clock;
  if (options.rotations < 1 || options.rotations > 255)
    throw Error("--rotations must be between 1 and 255");
  if (!(options.printFeed > 0.0) || !(options.travelFeed > 0.0))
    throw Error("feed rates must be positive");
  RobotPlan out;
  out.cell = options.cell;
  out.cell.adapter.radius = adapterRadiusUnder(platform, options.cell.adapter.radius);
  out.rotations = options.rotations;
  out.flangeToPart = flangeToPart(platform, options.cell);
  const Eigen::Isometry3d partToFlange = out.flangeToPart.inverse();
  const Eigen::Isometry3d baseInverse = options.cell.base.inverse();

  // The part and platform's box, part frame.
  Eigen::AlignedBox3d partBox;
  for (const Eigen::Vector3d& v : model.vertices)
    partBox.extend(v);
  for (const Eigen::Vector2d& p : platform.outline) {
    partBox.extend(Eigen::Vector3d(p.x(), p.y(), -platform.thickness));
    partBox.extend(Eigen::Vector3d(p.x(), p.y(), 0.0));
  }

  // Every sample in printing order, with where its path starts.
  struct Sample {
    const Eigen::Vector3d* point;
    const Eigen::Vector3d* direction;
    bool pathStart;
    double extrusion; // into it along its path
  };
  std::vector<Sample> samples;
  for (const Toolpath& p : toolpaths.paths)
    for (size_t i = 0; i < p.points.size(); ++i)
      samples.push_back(
          {&p.points[i], &p.directions[i], i == 0, p.extrusionInto(i, toolpaths.layerHeight)});
  out.samples = int64_t(samples.size());
  const int p = options.rotations;

  const CellCheck check(out.cell, nozzle, partBox);
  const double width = toolpaths.pathWidth > 0.0 ? toolpaths.pathWidth : 1.0;
  const PrintHead head = PrintHead::of(nozzle, width);
  const CellModel cellModel = core::cellModel(platform, out.cell.adapter);
  std::vector<uint8_t> intoCell(samples.size(), 0);
  tbb::parallel_for(size_t(0), samples.size(), [&](size_t s) {
    intoCell[s] = cellModel.headInto(head, *samples[s].point, *samples[s].direction) != nullptr;
  });
  // The box of what is printed up to each sample (it included) and the plate, a bead wider: the
  // links keep clear of that, not of the finished part.
  std::vector<Eigen::AlignedBox3d> printed(samples.size() + 1);
  for (const Eigen::Vector2d& q : platform.outline) {
    printed[0].extend(Eigen::Vector3d(q.x(), q.y(), -platform.thickness));
    printed[0].extend(Eigen::Vector3d(q.x(), q.y(), 0.0));
  }
  for (size_t s = 0; s < samples.size(); ++s) {
    printed[s + 1] = printed[s];
    printed[s + 1].extend(*samples[s].point);
  }
  for (Eigen::AlignedBox3d& b : printed)
    b = Eigen::AlignedBox3d(b.min().array() - width, b.max().array() + width);
  const RotatedPoses rotated(out.cell, p);
  auto candidatesOf = [&](const Sample& s, std::vector<Candidate>& list) {
    list.clear();
    const size_t index = size_t(&s - samples.data());
    // The head is round: where it meets the plate or the adapter, it does at every rotation.
    if (intoCell[index])
      return;
    const Eigen::Quaterniond onto = rotated.onto(*s.direction);
    for (int k = 0; k < p; ++k) {
      const Eigen::Isometry3d part = rotated.pose(*s.point, onto, k);
      const Eigen::Isometry3d flange = part * partToFlange;
      if (!check.flangeClear(flange, part))
        continue;
      const Ur5Solutions solutions = ur5InverseSolutions(baseInverse * flange, out.cell.arm);
      for (size_t n = 0; n < solutions.size(); ++n)
        if (check.armClear(solutions[n].q, solutions[n].trig, part, &printed[index + 1])) {
          list.push_back({solutions[n].q, uint8_t(k), solutions[n].branch});
          JointVector other = solutions[n].q;
          other[5] = otherTurn(other[5]);
          if (other[5] >= out.cell.arm.lower[5] && other[5] <= out.cell.arm.upper[5])
            list.push_back({other, uint8_t(k), uint8_t(solutions[n].branch | kOtherTurn)});
        }
    }
  };

  // §5.3's layered graph, searched as a beam. Along a path the next sample's configurations are
  // sought only within one smooth step (maxJointStepDeg, maxRotationStep) of those the graph
  // keeps: the ones within beamMargin of the cheapest, and the cheapest of each arm branch and
  // turn of the last joint, so that a branch that runs into a wall is not the only one followed.
  // At a path's start, after a sample left out, or where no kept configuration has a smooth way
  // on, every rotation is tried. The samples are searched in groups of whole paths, each from
  // scratch (the jump into a group's first path is not weighed), in parallel: the groups are
  // fixed by the samples, so the plan does not depend on the threads.
  struct Choice {
    uint8_t rotation, solution;
    bool forced;  // no smooth way here from the sample before: a discontinuity
    int32_t back; // index among the previous reachable sample's candidates
  };
  struct Kept {
    JointVector q;
    double cost;  // less the cheapest
    double wrist; // sin q5, the side of the wrist's singularity it is on
    int32_t index;
    uint8_t rotation, solution;
  };
  const double maxStep = options.maxJointStepDeg * kPi / 180.0;
  const int band = std::min(options.maxRotationStep, p / 2);
  // The cost of a step is |a - b|_1: the last joint, which turns the platform about the flange
  // and winds up along spirals (the orientations' azimuth turns with them), as it is, both of its
  // values within the limits being candidates; the others by their shorter way round. Smooth:
  // no joint moves more than maxStep, and the wrist stays on its side of its singularity
  // (sin q5 = 0): near it the two wrist branches lie close in joint space, but the straight move
  // from one to the other turns the tool off both, taking the tip millimetres off the segment,
  // and pieces along the segment would turn the first and last wrist joints half a turn.
  // A joint that cannot wind (the elbow) takes the direct way.
  std::array<bool, 6> winds{};
  for (int j = 0; j < 5; ++j)
    winds[size_t(j)] = windsThrough(out.cell.arm, j);
  auto jointStep = [&](const JointVector& a, const JointVector& b, int j) {
    const double e = std::abs(a[j] - b[j]);
    return winds[size_t(j)] ? std::min(e, 2.0 * kPi - e) : e;
  };
  auto stepCost = [&](const JointVector& a, const JointVector& b) {
    double sum = 0.0;
    for (int j = 0; j < 6; ++j)
      sum += jointStep(a, b, j);
    return sum;
  };
  std::vector<std::vector<Choice>> choices(samples.size());
  std::vector<size_t> groups{0};
  constexpr size_t kGroupSamples = 8192;
  for (size_t s = 1; s < samples.size(); ++s)
    if (samples[s].pathStart && s - groups.back() >= kGroupSamples)
      groups.push_back(s);
  groups.push_back(samples.size());
  std::vector<int64_t> picked(samples.size(), -1);
  // The beam over samples [first, last), from scratch, or with `start` from that configuration
  // at sample first - 1 (a path's start chosen again for its travel); the steps it forced.
  // With `endFilter`, the path's end is the cheapest of the first kRepairTries kept there that
  // it lets through (none: -1).
  constexpr int kRepairTries = 24;
  using EndFilter = std::function<bool(const JointVector&, uint8_t rotation, size_t sample)>;
  auto searchRun = [&](size_t first, size_t last, const Candidate* start,
                       const EndFilter* endFilter = nullptr) -> int64_t {
    std::vector<Kept> kept, nextKept;
    std::vector<Candidate> list;
    std::vector<double> cost;
    std::vector<int32_t> order;
    std::vector<int32_t> keptStart(static_cast<size_t>(p) + 1, 0); // where each rotation's begin
    int64_t previousSample = -1;
    // Where the beam loses every smooth way on, the path is searched again with nothing
    // dropped (the layered graph as it is) from a checkpoint some samples back, up to some
    // samples past where it was lost; if that too finds no way, from four times further back, at
    // most from the path's start, and then the step is forced.
    struct Checkpoint {
      size_t sample;
      std::vector<Kept> kept;
      std::vector<int32_t> keptStart;
      int64_t previousSample;
    };
    constexpr size_t kCheckpointEvery = 32;
    std::vector<Checkpoint> checkpoints;
    size_t exhaustiveUntil = 0; // searched with nothing dropped before this sample
    bool fromEarliest = false;  // and from the earliest checkpoint
    size_t restartAt = std::numeric_limits<size_t>::max();
    size_t attempts = 0;
    int64_t forcedSteps = 0;
    if (start) {
      choices[first - 1] = {{start->rotation, start->solution, false, -1}};
      kept.push_back({start->q, 0.0, std::sin(start->q[4]), 0, start->rotation, start->solution});
      for (int r = start->rotation; r < p; ++r)
        keptStart[size_t(r) + 1] = 1;
      previousSample = int64_t(first) - 1;
    }
    for (size_t s = first; s < last; ++s) {
      const Sample& sample = samples[s];
      if (sample.pathStart)
        checkCancel(progress);
      if ((sample.pathStart || s == first) && s != restartAt) {
        checkpoints.clear();
        exhaustiveUntil = 0; // a new path
      }
      restartAt = std::numeric_limits<size_t>::max();
      const bool exhaustive = s < exhaustiveUntil;
      if (!exhaustive)
        fromEarliest = false;
      if (!exhaustive && (checkpoints.empty() || s - checkpoints.back().sample >= kCheckpointEvery))
        checkpoints.push_back({s, kept, keptStart, previousSample});
      const bool along = previousSample == int64_t(s) - 1 && !sample.pathStart;
      std::vector<Choice>& chosen = choices[s];
      chosen.clear();
      list.clear();
      cost.clear();
      if (along && !intoCell[s]) {
        const Eigen::Quaterniond onto = rotated.onto(*sample.direction);
        for (int r = 0; r < p; ++r) {
          // The branches kept within the band: a configuration keeps its branch except through
          // a singularity, where the branches meet (and the exhaustive search takes over).
          uint8_t wanted = exhaustive ? 0xFF : 0;
          for (int d = -band; d <= band && !exhaustive; ++d) {
            const size_t at = size_t((r + d + p) % p);
            for (int32_t i = keptStart[at]; i < keptStart[at + 1]; ++i)
              wanted |= uint8_t(1u << (kept[size_t(i)].solution & kBranch));
          }
          if (!wanted)
            continue; // no kept configuration within the band
          const Eigen::Isometry3d part = rotated.pose(*sample.point, onto, r);
          const Eigen::Isometry3d flange = part * partToFlange;
          if (!check.flangeClear(flange, part))
            continue;
          const Ur5Solutions solutions =
              ur5InverseSolutions(baseInverse * flange, out.cell.arm, nullptr, wanted);
          for (size_t n = 0; n < solutions.size(); ++n) {
            int clear = -1; // the arm's check, once for both turns of the last joint
            const double wrist = std::sin(solutions[n].q[4]);
            for (int turn = 0; turn < 2; ++turn) {
              JointVector q = solutions[n].q;
              if (turn == 1) {
                q[5] = otherTurn(q[5]);
                if (q[5] < out.cell.arm.lower[5] || q[5] > out.cell.arm.upper[5])
                  continue;
              }
              double best = std::numeric_limits<double>::infinity();
              int32_t back = -1;
              // The kept ones within the band, by rotation (one run, or two where it wraps).
              auto from = [&](int lo, int hi) {
                // stepCost, given up as soon as the step cannot be smooth (a joint turning more
                // than maxStep, the wrist crossing sin q5 = 0) or cheaper than the best so far.
                for (int32_t i = keptStart[size_t(lo)]; i < keptStart[size_t(hi)]; ++i) {
                  const Kept& k = kept[size_t(i)];
                  if (!(k.cost < best) || !(k.wrist * wrist > 0.0))
                    continue;
                  double sum = 0.0;
                  int j = 0;
                  for (; j < 6; ++j) {
                    const double e = jointStep(k.q, q, j);
                    if (!(e <= maxStep))
                      break;
                    sum += e;
                  }
                  if (j < 6)
                    continue;
                  const double c = k.cost + sum;
                  if (c < best) {
                    best = c;
                    back = k.index;
                  }
                }
              };
              if (2 * band + 1 >= p) {
                from(0, p);
              } else if (r - band < 0) {
                from(r - band + p, p);
                from(0, r + band + 1);
              } else if (r + band >= p) {
                from(r - band, p);
                from(0, r + band - p + 1);
              } else {
                from(r - band, r + band + 1);
              }
              if (back < 0)
                continue;
              if (clear < 0)
                clear = check.armClear(solutions[n].q, solutions[n].trig, part, &printed[s + 1]);
              if (!clear)
                continue;
              list.push_back(
                  {q, uint8_t(r), uint8_t(solutions[n].branch | (turn ? kOtherTurn : 0))});
              cost.push_back(best);
              chosen.push_back({uint8_t(r), list.back().solution, false, back});
            }
          }
        }
      }
      if (list.empty() && along && !fromEarliest && !intoCell[s]) {
        // The latest checkpoint at least kCheckpointEvery back, four times as far at each
        // attempt for the same loss, or the path's start.
        attempts = exhaustive ? attempts + 1 : 0;
        const size_t back = kCheckpointEvery << std::min<size_t>(2 * attempts, 40);
        size_t c = checkpoints.size() - 1;
        while (c > 0 && checkpoints[c].sample + back > s)
          --c;
        const Checkpoint& from = checkpoints[c];
        fromEarliest = c == 0;
        exhaustiveUntil = std::max(exhaustiveUntil, s + kCheckpointEvery);
        kept = from.kept;
        keptStart = from.keptStart;
        previousSample = from.previousSample;
        checkpoints.resize(c + 1);
        restartAt = from.sample;
        s = from.sample - 1;
        continue;
      }
      if (list.empty()) {
        // Every rotation; from any kept configuration, a jump within a path costing more than
        // any smooth way round it.
        chosen.clear();
        candidatesOf(sample, list);
        for (const Candidate& c : list) {
          double best = kept.empty() ? 0.0 : std::numeric_limits<double>::infinity();
          int32_t back = -1;
          for (const Kept& k : kept) {
            const double d = k.cost + stepCost(k.q, c.q);
            if (d < best) {
              best = d;
              back = k.index;
            }
          }
          cost.push_back(best + (along ? kDiscontinuityCost : 0.0));
          chosen.push_back({c.rotation, c.solution, along, back});
        }
        forcedSteps += along && !list.empty();
      }
      if (list.empty())
        continue; // left out: the kept configurations wait for the next reachable sample
      // Keep the cheapest within the margin (at most beamWidth), then each branch's cheapest.
      order.resize(list.size());
      for (size_t j = 0; j < list.size(); ++j)
        order[j] = int32_t(j);
      std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
        return cost[size_t(a)] < cost[size_t(b)] || (cost[size_t(a)] == cost[size_t(b)] && a < b);
      });
      const double cheapest = cost[size_t(order[0])];
      nextKept.clear();
      uint32_t branches = 0; // (branch, turn) pairs kept
      auto bitOf = [](const Candidate& c) {
        return 1u << (2 * (c.solution & kBranch) + ((c.solution & kOtherTurn) ? 1 : 0));
      };
      auto keep = [&](int32_t j) {
        const Candidate& c = list[size_t(j)];
        nextKept.push_back(
            {c.q, cost[size_t(j)] - cheapest, std::sin(c.q[4]), j, c.rotation, c.solution});
        branches |= bitOf(c);
      };
      size_t within = 0;
      for (; within < order.size() &&
             (exhaustive || (int(within) < options.beamWidth &&
                             cost[size_t(order[within])] <= cheapest + options.beamMargin));
           ++within)
        keep(order[within]);
      for (size_t i = within; i < order.size(); ++i) {
        if (!(branches & bitOf(list[size_t(order[i])])))
          keep(order[i]);
      }
      // By rotation, for the band's runs.
      std::stable_sort(nextKept.begin(), nextKept.end(),
                       [](const Kept& a, const Kept& b) { return a.rotation < b.rotation; });
      std::fill(keptStart.begin(), keptStart.end(), 0);
      for (const Kept& k : nextKept)
        ++keptStart[size_t(k.rotation) + 1];
      for (int r = 0; r < p; ++r)
        keptStart[size_t(r) + 1] += keptStart[size_t(r)];
      kept.swap(nextKept);
      previousSample = int64_t(s);
    }
    // Back along the pointers from the group's cheapest last configuration.
    if (previousSample >= 0) {
      std::vector<const Kept*> byCost;
      for (const Kept& k : kept)
        byCost.push_back(&k);
      std::sort(byCost.begin(), byCost.end(), [](const Kept* a, const Kept* b) {
        return a->cost < b->cost || (a->cost == b->cost && a->index < b->index);
      });
      const Kept* end = byCost.front();
      if (endFilter) {
        end = nullptr;
        for (size_t i = 0; i < byCost.size() && i < size_t(kRepairTries) && !end; ++i)
          if ((*endFilter)(byCost[i]->q, byCost[i]->rotation, size_t(previousSample)))
            end = byCost[i];
        if (!end)
          return -1;
      }
      int32_t at = end->index;
      const int64_t lowest = int64_t(first) - (start ? 1 : 0);
      for (int64_t s = previousSample; s >= lowest && at >= 0; --s) {
        if (choices[size_t(s)].empty())
          continue;
        picked[size_t(s)] = at;
        at = choices[size_t(s)][size_t(at)].back;
      }
    }
    return forcedSteps;
  };
  std::atomic<size_t> searched{0};
  Stopwatch searchClock;
  tbb::parallel_for(size_t(0), groups.size() - 1, [&](size_t g) {
    searchRun(groups[g], groups[g + 1], nullptr);
    const size_t done = searched += groups[g + 1] - groups[g];
    reportProgress(progress, 0.9 * double(done) / double(std::max<size_t>(1, samples.size())));
  });
  out.secondsPoses = searchClock.seconds();
  for (size_t s = 0; s < samples.size(); ++s) {
    out.candidates += int64_t(choices[s].size());
    if (choices[s].empty()) {
      ++out.unreachable;
      if (out.unreachableAt.size() < 100)
        out.unreachableAt.push_back(*samples[s].point);
    }
  }

  // The configuration chosen at a sample, again (the inverse kinematics is deterministic).
  auto configurationOf = [&](size_t s) {
    const Choice& c = choices[s][size_t(picked[s])];
    const Eigen::Isometry3d part =
        partPose(*samples[s].point, *samples[s].direction, 2.0 * kPi * c.rotation / p, out.cell);
    JointVector q = ur5InverseSolutions(baseInverse * part * partToFlange, out.cell.arm, nullptr,
                                        uint8_t(1u << (c.solution & kBranch)))[0]
                        .q;
    if (c.solution & kOtherTurn)
      q[5] = otherTurn(q[5]);
    return q;
  };
  const Ur5Parameters& arm = out.cell.arm;
  // The whole turns that bring [lo, hi] of joint j inside its limits: [first, last], empty when
  // first > last. A run's values are unwrapped from where the run before it ended, however many
  // turns that has wound.
  auto turnsInto = [&](double lo, double hi, int j) {
    const double slack = 1e-12;
    return std::pair<double, double>(std::ceil((arm.lower[j] - slack - lo) / (2.0 * kPi)),
                                     std::floor((arm.upper[j] + slack - hi) / (2.0 * kPi)));
  };
  // The chosen configurations, unwrapped.
  std::vector<int64_t> reached;
  std::vector<uint8_t> forced;
  auto realise = [&] {
    reached.clear();
    out.windups = 0;
    for (size_t s = 0; s < samples.size(); ++s)
      if (picked[s] >= 0)
        reached.push_back(int64_t(s));
    out.sample = reached;
    out.joints.resize(reached.size());
    out.rotation.resize(reached.size());
    forced.assign(reached.size(), 0);
    out.extruding.resize(reached.size());
    out.segmentLength.assign(reached.size(), 0.0);
    out.segmentExtrusion.assign(reached.size(), 0.0);
    tbb::parallel_for(size_t(0), reached.size(), [&](size_t n) {
      const size_t s = size_t(reached[n]);
      const Choice& c = choices[s][size_t(picked[s])];
      forced[n] = c.forced;
      out.joints[n] = configurationOf(s);
      out.rotation[n] = c.rotation;
    });
    for (size_t n = 0; n < reached.size(); ++n) {
      const size_t s = size_t(reached[n]);
      // Extruding into a sample that follows the one before it on the same path.
      out.extruding[n] = !samples[s].pathStart && n > 0 && reached[n - 1] == int64_t(s) - 1;
      out.segmentExtrusion[n] = out.extruding[n] ? samples[s].extrusion : 0.0;
    }
    // Unwrapped along each run of extruding moves; where a run would leave a joint's limits the
    // whole run turns by a full turn, so that the joint winds back during the travel before it.
    // A run that turns a joint through more than its range is split where it would leave it: the
    // head lifts off at that sample, the joint winds back a turn, and the run goes on from the
    // same sample (it is reached twice, the second time by the travel).
    constexpr double kLimitMargin = 10.0 * kPi / 180.0;
    // A run is split where it would come within kLimitMargin of a limit however it turned: the
    // head lifts off with room to retract at the same turn.
    auto fits = [&](const JointVector& lo, const JointVector& hi) {
      for (int j = 0; j < 5; ++j) {
        const auto [first, last] = turnsInto(lo[j] - kLimitMargin, hi[j] + kLimitMargin, j);
        if (first > last)
          return false;
      }
      return true;
    };
    for (size_t begin = 0; begin < reached.size();) {
      size_t end = begin + 1;
      while (end < reached.size() && out.extruding[end])
        ++end;
      for (size_t n = begin + 1; n < end; ++n)
        for (int j = 0; j < 5; ++j)
          if (winds[size_t(j)])
            out.joints[n][j] =
                out.joints[n - 1][j] + wrapAngle(out.joints[n][j] - out.joints[n - 1][j]);
      JointVector lo = out.joints[begin], hi = out.joints[begin];
      for (size_t n = begin + 1; n < end; ++n) {
        lo = lo.cwiseMin(out.joints[n]);
        hi = hi.cwiseMax(out.joints[n]);
        if (fits(lo, hi))
          continue;
        // The run ends at n - 1; n - 1 again starts the next, reached by a travel. A single step
        // always fits (windsThrough), so the next run is shorter than this one.
        const size_t at = n;
        ACCRETE_ASSERT(at - 1 > begin, "a single step of the arm leaves its joint limits");
        reached.insert(reached.begin() + long(at), reached[at - 1]);
        out.sample.insert(out.sample.begin() + long(at), out.sample[at - 1]);
        out.joints.insert(out.joints.begin() + long(at), out.joints[at - 1]);
        out.rotation.insert(out.rotation.begin() + long(at), out.rotation[at - 1]);
        forced.insert(forced.begin() + long(at), 1, uint8_t(0));
        out.extruding.insert(out.extruding.begin() + long(at), 1, uint8_t(0));
        out.segmentLength.insert(out.segmentLength.begin() + long(at), 0.0);
        out.segmentExtrusion.insert(out.segmentExtrusion.begin() + long(at), 0.0);
        ++out.windups;
        end = at;
        break;
      }
      // The last joint's values are continuous along a run too (the graph steps it as it is).
      for (int j = 0; j < 6; ++j) {
        if (j < 5 && !winds[size_t(j)])
          continue;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (size_t n = begin; n < end; ++n) {
          lo = std::min(lo, out.joints[n][j]);
          hi = std::max(hi, out.joints[n][j]);
        }
        // The turn that keeps the run inside the limits, nearest to where the joint was; and of
        // those, one that keeps it kLimitMargin inside them where one does: a printing move's
        // pieces may turn the joint a little past its samples' range.
        const double from = begin > 0 ? out.joints[begin - 1][j] : 0.0;
        double shift = 0.0;
        std::pair<bool, double> best{true, std::numeric_limits<double>::infinity()};
        const auto [first, last] = turnsInto(lo, hi, j);
        for (double turns = first; turns <= last; ++turns) {
          const double t = 2.0 * kPi * turns;
          const bool cramped =
              lo + t < arm.lower[j] + kLimitMargin || hi + t > arm.upper[j] - kLimitMargin;
          const std::pair<bool, double> key{cramped, std::abs(out.joints[begin][j] + t - from)};
          if (key < best) {
            best = key;
            shift = t;
          }
        }
        for (size_t n = begin; n < end; ++n)
          out.joints[n][j] += shift;
      }
      begin = end;
    }
  };
  realise();

  // The travels: retract, cross clear, approach (travel_moves.h), against the beads printed
  // before each and the cell, in parallel (each on its own).
  Stopwatch travelClock;
  const Material material = buildMaterial(materialRows(toolpaths), width, toolpaths.layerHeight);
  // Off a path nothing is laid at the tip: the whole head counts (PrintHead::tipZone).
  PrintHead whole = head;
  whole.tipZone = 0.0;
  // The box of what is printed so far keeps the arm's links from it cheaply, but further than
  // they need: where it refuses a pose of a travel, the first five links are checked against the
  // beads printed so far and the plate themselves, with the same clearance. A travel over a
  // segment whose printing move cannot keep the tip on it starts and ends close to the part.
  const Eigen::AlignedBox3d noBox;
  auto linksClearOfPart = [&](const JointVector& q, const JointTrig& trig,
                              const Eigen::Isometry3d& part, int32_t before) {
    std::array<Capsule, kUr5CapsuleCount> links = ur5Capsules(trig, out.cell.arm);
    const Eigen::Isometry3d toPart = part.inverse() * out.cell.base;
    for (int i = 0; i < kUr5CapsuleCount - 2; ++i) {
      const Eigen::Vector3d a = toPart * links[size_t(i)].a, b = toPart * links[size_t(i)].b;
      const double reach = links[size_t(i)].radius + out.cell.clearance;
      if (convexDistance(ConvexSegment{a, b}, cellModel.plate, reach, reach) < reach)
        return false;
      if (segmentNearBeads(material, a, b, reach, before))
        return false;
    }
    return true;
  };
  const TravelContext context{
      out.cell,
      out.flangeToPart,
      material,
      whole,
      cellModel,
      [&](const JointVector& q, const Eigen::Isometry3d& part, int32_t before) {
        if (!check.flangeClear(out.cell.base * ur5Forward(q, out.cell.arm), part))
          return false;
        const JointTrig trig = ur5Trig(q);
        if (check.armClear(q, trig, part, &printed[size_t(before)]))
          return true;
        return check.armClear(q, trig, part, &noBox) && linksClearOfPart(q, trig, part, before);
      },
      options.travelClearance,
      2.0 * kPi / 180.0,
      1.0,
      0.05};
  auto endOf = [&](size_t n) {
    const Sample& sample = samples[size_t(reached[n])];
    return TravelEnd{*sample.point, *sample.direction, 2.0 * kPi * out.rotation[n] / p,
                     out.joints[n]};
  };
  // Each travel by the samples it joins, planned again only where an end's configuration changed.
  using TravelKey = std::pair<int64_t, int64_t>;
  struct PlannedTravel {
    JointVector from, to;
    Travel route;
  };
  std::map<TravelKey, PlannedTravel> planned;
  auto keyOf = [&](size_t n) { return TravelKey{n > 0 ? reached[n - 1] : -1, reached[n]}; };
  auto planTravels = [&] {
    std::vector<size_t> todo;
    for (size_t n = 0; n < reached.size(); ++n) {
      if (out.extruding[n])
        continue;
      const auto it = planned.find(keyOf(n));
      if (it == planned.end() || it->second.from != out.joints[n > 0 ? n - 1 : n] ||
          it->second.to != out.joints[n])
        todo.push_back(n);
    }
    std::vector<PlannedTravel> fresh(todo.size());
    tbb::parallel_for(size_t(0), todo.size(), [&](size_t i) {
      const size_t n = todo[i];
      const TravelEnd to = endOf(n);
      const TravelEnd from = n > 0 ? endOf(n - 1) : to;
      // What is laid before the travel starts: a travel back into the sample just reached (a
      // joint winding back) has its bead laid too.
      const int32_t before = int32_t(n > 0 ? std::max(reached[n], reached[n - 1] + 1) : reached[n]);
      fresh[i] = {
          from.q, to.q,
          planTravel(n > 0 ? &from : nullptr, to, before, printed[size_t(before)], context)};
    });
    for (size_t i = 0; i < todo.size(); ++i)
      planned[keyOf(todo[i])] = std::move(fresh[i]);
  };
  planTravels();

  // Where no clear route into a path was found, the configurations at its ends are chosen again:
  // the search weighs a jump by the joints' travel alone, and a long swing between arm branches
  // is what meets the arm itself or the table. The travels are tried here without the
  // joint-space search, which is slow to fail; the arm's configurations are turned to the
  // nearest to the other end's, as the unwrapping turns them.
  TravelContext screening = context;
  screening.search = false;
  // The last joint is not unwrapped: both of its turns are candidates of their own.
  auto nearestTurn = [&](const JointVector& q, const JointVector& to) {
    return nearestTurns(q, to, out.cell.arm, 5);
  };
  auto clearBetween = [&](const TravelEnd& from, const TravelEnd& to, size_t before) {
    return planTravel(&from, to, int32_t(before), printed[before], screening).clear;
  };
  auto travelEnd = [&](size_t s, uint8_t rotation, const JointVector& q) {
    return TravelEnd{*samples[s].point, *samples[s].direction, 2.0 * kPi * rotation / p, q};
  };
  auto pathEnd = [&](size_t first) {
    size_t last = first + 1;
    while (last < samples.size() && !samples[last].pathStart)
      ++last;
    return last;
  };
  // What a path's samples had, put back when no new choice holds.
  struct Saved {
    size_t first;
    std::vector<std::vector<Choice>> choices;
    std::vector<int64_t> picked;
  };
  auto save = [&](size_t first, size_t last) {
    return Saved{first,
                 {choices.begin() + long(first), choices.begin() + long(last)},
                 {picked.begin() + long(first), picked.begin() + long(last)}};
  };
  auto restore = [&](const Saved& saved) {
    std::copy(saved.choices.begin(), saved.choices.end(), choices.begin() + long(saved.first));
    std::copy(saved.picked.begin(), saved.picked.end(), picked.begin() + long(saved.first));
  };
  // The travel from `end` into the path that starts at `next`, as its start is chosen now
  // (clear when there is none).
  auto clearInto = [&](const TravelEnd& end, size_t next) {
    if (next >= samples.size() || picked[next] < 0)
      return true;
    const Choice& c = choices[next][size_t(picked[next])];
    const TravelEnd to = travelEnd(next, c.rotation, nearestTurn(configurationOf(next), end.q));
    return planTravel(&end, to, int32_t(next), printed[next], context).clear;
  };
  // The path [first, last)'s start again: its configurations in order of the joints' travel from
  // `reference`, the first from which the travel from `from` is clear, the whole path follows by
  // smooth steps and, with `intoNext`, the travel into the next path too; the path is searched
  // again from it. Its end, unwrapped along the path and turned into the limits as realise()
  // turns it, in `end`.
  auto chooseStartAgain = [&](const TravelEnd& from, size_t first, size_t last,
                              const JointVector& reference, bool intoNext, TravelEnd& end) {
    std::vector<Candidate> list;
    candidatesOf(samples[first], list);
    const Choice current = choices[first][size_t(picked[first])];
    struct Option {
      double cost;
      size_t index;
    };
    std::vector<Option> order;
    for (size_t i = 0; i < list.size(); ++i) {
      const Candidate& c = list[i];
      if (c.rotation != current.rotation || c.solution != current.solution)
        order.push_back({(nearestTurn(c.q, reference) - reference).cwiseAbs().sum(), i});
    }
    std::sort(order.begin(), order.end(), [](const Option& a, const Option& b) {
      return a.cost < b.cost || (a.cost == b.cost && a.index < b.index);
    });
    const Saved saved = save(first, last);
    for (size_t i = 0; i < order.size() && i < size_t(kRepairTries); ++i) {
      const Candidate& c = list[order[i].index];
      JointVector q = nearestTurn(c.q, from.q);
      if (!clearBetween(from, travelEnd(first, c.rotation, q), first))
        continue;
      if (searchRun(first + 1, last, &c) != 0) {
        restore(saved);
        continue;
      }
      JointVector lo = q, hi = q;
      size_t at = first;
      for (size_t s = first + 1; s < last; ++s)
        if (picked[s] >= 0) {
          const JointVector next = configurationOf(s);
          for (int j = 0; j < 5; ++j)
            q[j] = winds[size_t(j)] ? q[j] + wrapAngle(next[j] - q[j]) : next[j];
          q[5] = next[5];
          lo = lo.cwiseMin(q);
          hi = hi.cwiseMax(q);
          at = s;
        }
      for (int j = 0; j < 5; ++j) {
        const auto [fewest, most] = turnsInto(lo[j], hi[j], j);
        if (winds[size_t(j)] && fewest <= most)
          q[j] += 2.0 * kPi * std::clamp(0.0, fewest, most);
      }
      end = travelEnd(at, choices[at][size_t(picked[at])].rotation, q);
      if (!intoNext || clearInto(end, last))
        return true;
      restore(saved);
    }
    return false;
  };
  // The path [first, last)'s end again, its start kept: the cheapest of its kept configurations
  // from which the travel to `to` is clear.
  auto chooseEndAgain = [&](size_t first, size_t last, const TravelEnd& to, size_t before) {
    const Choice& c = choices[first][size_t(picked[first])];
    const Candidate start{configurationOf(first), c.rotation, c.solution};
    const EndFilter clearTo = [&](const JointVector& q, uint8_t rotation, size_t s) {
      return clearBetween(travelEnd(s, rotation, nearestTurn(q, to.q)), to, before);
    };
    const Saved saved = save(first, last);
    if (searchRun(first + 1, last, &start, &clearTo) == 0)
      return true;
    restore(saved);
    return false;
  };
  // For each blocked travel into a path, in turn: the path's start chosen again near the one it
  // had, so that the paths after it need not change; else the end of the path before it; else
  // the start nearest to where the path before ended, and then the starts of the paths after it
  // as far as the travels into them are blocked (at most kChain paths, all or none). In rounds,
  // as the travels are planned again.
  constexpr int kRepairRounds = 3;
  constexpr int kChain = 8;
  std::vector<uint8_t> retried(samples.size(), 0);
  for (int round = 0; round < kRepairRounds; ++round) {
    std::vector<std::pair<int64_t, int64_t>> chosenAgain; // the paths' samples, this round
    auto within = [&](int64_t s) {
      return std::any_of(chosenAgain.begin(), chosenAgain.end(),
                         [&](const auto& r) { return s >= r.first && s < r.second; });
    };
    for (size_t n = 1; n < reached.size(); ++n) {
      const size_t first = size_t(reached[n]);
      if (out.extruding[n] || reached[n - 1] == reached[n] || !samples[first].pathStart ||
          retried[first] || planned.at(keyOf(n)).route.clear || within(reached[n - 1]) ||
          within(reached[n]))
        continue;
      retried[first] = 1;
      checkCancel(progress);
      const TravelEnd from = endOf(n - 1);
      const size_t last = pathEnd(first);
      TravelEnd end;
      if (chooseStartAgain(from, first, last, out.joints[n], true, end)) {
        ++out.startsChosenAgain;
        chosenAgain.emplace_back(int64_t(first), int64_t(last));
        continue;
      }
      size_t before = size_t(reached[n - 1]);
      while (before > 0 && !samples[before].pathStart)
        --before;
      if (picked[before] >= 0 && !within(int64_t(before)) &&
          chooseEndAgain(before, pathEnd(before), endOf(n), first)) {
        ++out.endsChosenAgain;
        chosenAgain.emplace_back(int64_t(before), int64_t(pathEnd(before)));
        continue;
      }
      std::vector<Saved> chain;
      TravelEnd at = from;
      for (size_t path = first; chain.size() < size_t(kChain);) {
        const size_t next = pathEnd(path);
        const Saved saved = save(path, next);
        if (!chooseStartAgain(at, path, next, at.q, false, end))
          break;
        chain.push_back(saved);
        if (clearInto(end, next)) {
          for (const Saved& c : chain)
            chosenAgain.emplace_back(int64_t(c.first), int64_t(c.first + c.picked.size()));
          out.startsChosenAgain += int64_t(chain.size());
          chain.clear();
          break;
        }
        at = end;
        path = next;
        if (path >= samples.size() || picked[path] < 0)
          break;
      }
      for (auto c = chain.rbegin(); c != chain.rend(); ++c)
        restore(*c);
    }
    if (chosenAgain.empty())
      break;
    realise();
    planTravels();
  }
  out.travel.assign(reached.size(), {});
  // The travel into configuration n, counted.
  auto takeTravel = [&](size_t n, const Travel& t) {
    out.travel[n] = t.waypoints;
    ++out.travels;
    out.travelsLowered += t.lowered;
    out.travelsLifted += t.lifted;
    out.travelsSearched += t.searched;
    out.travelsBlocked += !t.clear;
    if (!t.clear && out.travelBlockedAt.size() < 100)
      out.travelBlockedAt.push_back(t.blockedAt);
  };
  for (size_t n = 0; n < reached.size(); ++n)
    if (!out.extruding[n])
      takeTravel(n, planned.at(keyOf(n)).route);
  out.secondsTravel = travelClock.seconds();
  // Printing moves: the joints move in a straight line between two configurations, which takes
  // the tip off the segment where they turn far (the wrist winding with a spiral); where it
  // would stray by more than kPathTolerance midway, the move goes through pieces along the
  // segment (the tip interpolated, the direction and the rotation about the nozzle turned
  // evenly), as many as make each piece stray no more (at most kMostPieces). The head sweeps on
  // the way, checked as verify checks it: where it would meet a bead laid before or the cell,
  // the pieces double until it keeps clear.
  Stopwatch piecesClock;
  constexpr double kPathTolerance = 0.05; // mm
  constexpr double kOffPathLimit = 0.08;  // mm, inside verify's path tolerance (0.1)
  constexpr int kMostPieces = 64;
  const TravelContext printing{out.cell,
                               out.flangeToPart,
                               material,
                               head,
                               cellModel,
                               context.armClear,
                               0.0,
                               context.jointStepRad,
                               context.stepMm,
                               0.02}; // mm inside the verification's tolerance
  // A move in contact by the planner's margin but not by the verification's tolerance (the
  // travels', 0.05 mm) is printed as it is.
  TravelContext verifying = printing;
  verifying.tolerance = context.tolerance;
  out.along.assign(reached.size(), {});
  std::vector<uint8_t> sweepsInto(reached.size(), 0), lift(reached.size(), 0);
  auto tipAt = [&](const JointVector& q) {
    const Eigen::Isometry3d part = out.cell.base * ur5Forward(q, out.cell.arm) * out.flangeToPart;
    return Eigen::Vector3d(part.inverse() * out.cell.nozzleTip);
  };
  // How far the tip strays from segment pq on the joints' straight move from a to b, at eight
  // points of it (the tip bends away smoothly).
  auto strayAlong = [&](const JointVector& a, const JointVector& b, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& q) {
    double most = 0.0;
    for (int k = 1; k < 8; ++k)
      most = std::max(most, squaredDistanceToSegment(tipAt(a + (k / 8.0) * (b - a)), p, q));
    return std::sqrt(most);
  };
  std::vector<uint8_t> offPath(reached.size(), 0);
  tbb::parallel_for(size_t(1), reached.size(), [&](size_t n) {
    if (!out.extruding[n])
      return;
    const JointVector& a = out.joints[n - 1];
    const JointVector& b = out.joints[n];
    const int32_t before = int32_t(reached[n]);
    // The move through `along`, the head swept from a to b (b itself is its sample's check).
    auto sweepClear = [&](const std::vector<JointVector>& along, const TravelContext& c) {
      const JointVector* from = &a;
      for (const JointVector& q : along) {
        if (!jointMoveClear(*from, q, true, before, c))
          return false;
        from = &q;
      }
      return jointMoveClear(*from, b, false, before, c);
    };
    const Sample& sa = samples[size_t(reached[n - 1])];
    const Sample& sb = samples[size_t(reached[n])];
    const double stray = strayAlong(a, b, *sa.point, *sb.point);
    // The straight move's sweep, swept once and only when asked for.
    std::optional<bool> straightClear;
    auto straightIsClear = [&] {
      if (!straightClear)
        straightClear = sweepClear({}, printing);
      return *straightClear;
    };
    if (!(stray > kPathTolerance) && straightIsClear())
      return;
    const double angleA = 2.0 * kPi * out.rotation[n - 1] / p;
    const double spin = wrapAngle(2.0 * kPi * out.rotation[n] / p - angleA);
    const Eigen::Quaterniond turn =
        Eigen::Quaterniond::FromTwoVectors(*sa.direction, *sb.direction);
    auto pointAt = [&](double s) {
      return Eigen::Vector3d(*sa.point + s * (*sb.point - *sa.point));
    };
    // The pieces for a count; false where one is out of reach or blocked. Near a wrist
    // singularity the joints turn fast along the segment and the stray shrinks slower than the
    // square of the pieces: the count doubles until every piece keeps within the tolerance.
    // The rotation about the nozzle turns evenly along the segment, or in its first or last half
    // (where the flange clears the cell only on one side of the turn: the head near the plate,
    // the rotations the adapter leaves it narrow).
    auto turnedAt = [](double s, int profile) {
      return profile == 0   ? s
             : profile == 1 ? std::min(1.0, 2.0 * s)
                            : std::max(0.0, 2.0 * s - 1.0);
    };
    auto piecesOf = [&](int pieces, int profile, std::vector<JointVector>& along) {
      along.clear();
      JointVector reference = a;
      for (int j = 1; j < pieces; ++j) {
        const double s = double(j) / pieces;
        const Eigen::Vector3d t =
            (Eigen::Quaterniond::Identity().slerp(s, turn) * *sa.direction).normalized();
        const Eigen::Isometry3d part =
            partPose(pointAt(s), t, angleA + turnedAt(s, profile) * spin, out.cell);
        // A piece that turns a joint further than a step may (the wrist turning over by a
        // singularity, or the last joint wrapped at its limit) is no piece of this move.
        JointVector q;
        if (!nearestConfiguration(baseInverse * part * partToFlange, out.cell.arm, reference, q) ||
            (q - reference).cwiseAbs().maxCoeff() > maxStep ||
            !check.flangeClear(part * partToFlange, part) ||
            !check.armClear(q, ur5Trig(q), part, &printed[size_t(reached[n])]))
          return false;
        along.push_back(q);
        reference = q;
      }
      return (b - reference).cwiseAbs().maxCoeff() <= maxStep;
    };
    auto strays = [&](int pieces, const std::vector<JointVector>& along) {
      for (int j = 0; j < pieces; ++j) {
        const JointVector& from = j == 0 ? a : along[size_t(j - 1)];
        const JointVector& to = j + 1 == pieces ? b : along[size_t(j)];
        if ((tipAt(0.5 * (from + to)) - pointAt((j + 0.5) / pieces)).norm() > kPathTolerance)
          return true;
      }
      return false;
    };
    auto offSegment = [&](const std::vector<JointVector>& along) {
      const JointVector* from = &a;
      for (size_t j = 0; j <= along.size(); ++j) {
        const JointVector& to = j < along.size() ? along[j] : b;
        if (strayAlong(*from, to, *sa.point, *sb.point) > kOffPathLimit)
          return true;
        from = &to;
      }
      return false;
    };
    // Without a clear sweep, the pieces that keep the tip on the segment (or the straight move
    // where there are none), and the move counted.
    std::optional<std::vector<JointVector>> kept;
    std::vector<JointVector> along;
    for (int profile = 0; profile < (std::abs(spin) > 1e-9 ? 3 : 1); ++profile)
      for (int pieces = std::max(2, int(std::ceil(std::sqrt(stray / kPathTolerance))));;
           pieces *= 2) {
        pieces = std::min(pieces, kMostPieces);
        if (!piecesOf(pieces, profile, along))
          break;
        // At the most pieces, a tip that strays by less than verify sees is on the segment.
        const bool onSegment =
            !strays(pieces, along) || (pieces == kMostPieces && !offSegment(along));
        if (onSegment && !kept)
          kept = along;
        if (onSegment && sweepClear(along, printing)) {
          out.along[n] = std::move(along);
          return;
        }
        if (pieces == kMostPieces)
          break;
      }
    if (!kept && stray > kOffPathLimit) {
      // No pieces keep the tip on the segment (the wrist through a singularity, a rotation the
      // flange cannot turn through, a joint at its limit): the straight move would lay the bead
      // off it.
      offPath[n] = 1;
      lift[n] = 1;
      return;
    }
    if (!kept && straightIsClear())
      return; // the straight move keeps near enough the segment, and clear
    sweepsInto[n] = 1;
    if (kept && stray > kPathTolerance)
      out.along[n] = std::move(*kept);
    lift[n] = !sweepClear(out.along[n], verifying);
  });
  out.printingMovesInContact = std::count(sweepsInto.begin(), sweepsInto.end(), uint8_t(1));
  out.printingMovesOffPath = std::count(offPath.begin(), offPath.end(), uint8_t(1));
  // A printing move that no pieces sweep clear would put the head into a bead or the cell as it
  // lays its own: where a travel between its two samples (retracted and checked) is clear, that
  // is taken and the segment left unprinted (counted with the beads not printed, and located);
  // where none is, the move prints as it is (verify shows it).
  {
    std::vector<size_t> lifted;
    for (size_t n = 1; n < reached.size(); ++n)
      if (lift[n])
        lifted.push_back(n);
    std::vector<Travel> routes(lifted.size());
    tbb::parallel_for(size_t(0), lifted.size(), [&](size_t i) {
      const size_t n = lifted[i];
      const TravelEnd from = endOf(n - 1), to = endOf(n);
      const int32_t before = int32_t(reached[n]);
      routes[i] = planTravel(&from, to, before, printed[size_t(before)], context);
    });
    for (size_t i = 0; i < lifted.size(); ++i) {
      const size_t n = lifted[i];
      const Travel& t = routes[i];
      if (!t.clear)
        continue;
      out.extruding[n] = 0;
      out.segmentExtrusion[n] = 0.0;
      out.along[n].clear();
      takeTravel(n, t);
      const Eigen::Vector3d& at = *samples[size_t(reached[n])].point;
      ++out.unprintedSegments;
      out.unprintedSegmentLength += (at - *samples[size_t(reached[n - 1])].point).norm();
      if (out.unprintedSegmentsAt.size() < 100)
        out.unprintedSegmentsAt.push_back(at);
    }
  }
  for (const auto& a : out.along)
    out.printingPieces += int64_t(a.size());
  out.secondsPieces = piecesClock.seconds();

  out.headInCell = std::count(intoCell.begin(), intoCell.end(), uint8_t(1));
  // The beads not printed: those into or out of a sample left out, along its path.
  {
    std::vector<uint8_t> left(samples.size(), 1);
    for (int64_t s : reached)
      left[size_t(s)] = 0;
    for (size_t s = 1; s < samples.size(); ++s)
      if (!samples[s].pathStart && (left[s] || left[s - 1]))
        out.unprintedLength += (*samples[s].point - *samples[s - 1].point).norm();
  }
  // The joint steps and lengths, along the paths and through each travel's waypoints.
  for (size_t n = 1; n < reached.size(); ++n) {
    const JointVector& q = out.joints[n];
    const JointVector& before = out.joints[n - 1];
    if (out.extruding[n] && forced[n])
      ++out.discontinuities;
    if (out.extruding[n]) {
      const double step = (q - before).cwiseAbs().maxCoeff();
      out.jointTravel += (q - before).cwiseAbs().sum();
      out.maxJointStepDeg = std::max(out.maxJointStepDeg, step * 180.0 / kPi);
      const double d =
          (*samples[size_t(reached[n])].point - *samples[size_t(reached[n - 1])].point).norm();
      out.segmentLength[n] = d;
      out.printLength += d;
      continue;
    }
    const JointVector* from = &before;
    double d = 0.0;
    for (const JointVector *w = out.travel[n].data(), *e = w + out.travel[n].size();; ++w) {
      const JointVector& next = w == e ? q : *w;
      const double step = (next - *from).cwiseAbs().maxCoeff();
      out.jointTravel += (next - *from).cwiseAbs().sum();
      out.maxTravelJointStepDeg = std::max(out.maxTravelJointStepDeg, step * 180.0 / kPi);
      d += (tipAt(next) - tipAt(*from)).norm();
      from = &next;
      if (w == e)
        break;
    }
    out.segmentLength[n] = d;
    out.travelLength += d;
  }
  double printSeconds = 0.0;
  for (size_t n = 0; n < reached.size(); ++n)
    if (out.extruding[n])
      printSeconds += printingMoveSeconds(out, options, n);
  out.fabricationMinutes = (printSeconds + out.travelLength / options.travelFeed) / 60.0;
  out.seconds = clock.seconds();
  reportProgress(progress, 1.0);
  return out;
}

} // namespace accrete::core
