#include "accrete/core/table_gcode.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <locale>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace accrete;

namespace {

constexpr double kPi = 3.14159265358979323846;

double radians(double degrees) {
  return degrees * kPi / 180.0;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

// The unit direction tilted `tiltDeg` from +z towards the azimuth `azimuthDeg`.
Eigen::Vector3d direction(double tiltDeg, double azimuthDeg) {
  const double t = radians(tiltDeg), a = radians(azimuthDeg);
  return {std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)};
}

core::TableKinematics offsetKinematics(core::TableAxes axes) {
  core::TableKinematics k;
  k.axes = axes;
  k.pivot = Eigen::Vector3d(12.0, -30.0, -80.0);
  k.partOffset = Eigen::Vector3d(3.0, -2.0, 25.0);
  return k;
}

void appendPath(std::vector<core::GcodeSample>& samples, const std::vector<Eigen::Vector3d>& points,
                const std::vector<Eigen::Vector3d>& directions) {
  for (size_t i = 0; i < points.size(); ++i) {
    core::GcodeSample s;
    s.point = points[i];
    s.direction = directions[i];
    s.travelBefore = i == 0;
    s.extrusion = i == 0 ? 0.0 : 0.04 * (points[i] - points[i - 1]).norm();
    samples.push_back(s);
  }
}

// Three paths: a helix whose direction circles the vertical four times while tilting from 20
// to 110 degrees (C past 1080), a spiral whose direction sweeps through the vertical in a plane
// (a sample exactly at it), and a ring whose direction runs round a 15-degree circle through
// the vertical.
std::vector<core::GcodeSample> helixProgram() {
  std::vector<core::GcodeSample> samples;
  {
    std::vector<Eigen::Vector3d> p, d;
    const int n = 400;
    for (int i = 0; i < n; ++i) {
      const double s = double(i) / (n - 1), turn = 4.0 * 360.0 * s;
      p.emplace_back(20.0 * std::cos(radians(turn)), 20.0 * std::sin(radians(turn)),
                     0.2 + 10.0 * s);
      d.push_back(direction(20.0 + 90.0 * s, turn + 15.0));
    }
    appendPath(samples, p, d);
  }
  {
    std::vector<Eigen::Vector3d> p, d;
    for (int i = 0; i <= 90; ++i) {
      const double a = 45.0 - i; // i = 45: vertical
      p.emplace_back(5.0 + 0.1 * i * std::cos(radians(8.0 * i)),
                     -4.0 + 0.1 * i * std::sin(radians(8.0 * i)), 12.0);
      d.push_back(direction(a, 30.0));
    }
    appendPath(samples, p, d);
  }
  {
    std::vector<Eigen::Vector3d> p, d;
    const double rho = radians(15.0);
    const Eigen::Vector3d axis(std::sin(rho), 0.0, std::cos(rho));
    const Eigen::Vector3d e1(std::cos(rho), 0.0, -std::sin(rho)), e2 = Eigen::Vector3d::UnitY();
    for (int i = 0; i <= 72; ++i) { // i = 36: vertical
      const double s = radians(5.0 * i);
      p.emplace_back(-8.0 + 6.0 * std::cos(s), 3.0 + 6.0 * std::sin(s), 14.0 + 0.01 * i);
      d.push_back(std::cos(rho) * axis + std::sin(rho) * (std::cos(s) * e1 + std::sin(s) * e2));
    }
    appendPath(samples, p, d);
  }
  return samples;
}

std::string write(const std::vector<core::GcodeSample>& samples, const core::GcodeOptions& options,
                  core::GcodeStats* stats = nullptr) {
  std::ostringstream out;
  const core::GcodeStats s = core::writeTableGcode(out, samples, options);
  if (stats)
    *stats = s;
  return out.str();
}

// The moves that arrive at the samples: every G1 but the pieces along a move, and the G0
// descending onto a path's first sample (the last rapid before a G1).
std::vector<core::GcodeMove> arrivals(const std::vector<core::GcodeMove>& moves) {
  std::vector<core::GcodeMove> out;
  for (size_t i = 0; i < moves.size(); ++i)
    if ((!moves[i].rapid && !moves[i].along) ||
        (moves[i].rapid && i + 1 < moves.size() && !moves[i + 1].rapid))
      out.push_back(moves[i]);
  return out;
}

// Where the tip is in the part frame at fraction s of the linear machine move a -> b.
Eigen::Vector3d tipAlong(const core::GcodeMove& a, const core::GcodeMove& b, double s,
                         const core::TableKinematics& k) {
  const Eigen::Vector3d m = Eigen::Vector3d(a.x, a.y, a.z) +
                            s * (Eigen::Vector3d(b.x, b.y, b.z) - Eigen::Vector3d(a.x, a.y, a.z));
  return core::machineToTable(m, a.tilt + s * (b.tilt - a.tilt), a.c + s * (b.c - a.c), k);
}

double distanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t =
      ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

void expectRoundTrip(const std::vector<core::GcodeSample>& samples,
                     const core::GcodeOptions& options) {
  core::GcodeStats stats;
  const std::string text = write(samples, options, &stats);
  std::istringstream in(text);
  const std::vector<core::GcodeMove> moves = arrivals(core::readGcode(in, options));
  ASSERT_EQ(moves.size(), samples.size());
  EXPECT_EQ(stats.samples, int64_t(samples.size()));
  EXPECT_EQ(stats.paths, 3);
  EXPECT_EQ(stats.beyondLimits, 0);
  EXPECT_GE(stats.held, 2); // the two samples at the vertical
  double extruded = 0.0, worstPoint = 0.0, worstDirection = 0.0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const core::GcodeSample& s = samples[i];
    const core::GcodeMove& m = moves[i];
    EXPECT_EQ(m.rapid, s.travelBefore) << i;
    const Eigen::Vector3d p =
        core::machineToTable({m.x, m.y, m.z}, m.tilt, m.c, options.kinematics);
    worstPoint = std::max(worstPoint, (p - s.point).norm());
    EXPECT_LT((p - s.point).norm(), 0.01) << i;
    const Eigen::Vector3d d =
        core::directionToTable(Eigen::Vector3d::UnitZ(), m.tilt, m.c, options.kinematics);
    // Held samples are off by at most their own tilt; all here are exactly vertical.
    const double tilt = angleDeg(s.direction, Eigen::Vector3d::UnitZ());
    const double allowed = tilt < options.kinematics.singularTiltDeg ? std::max(tilt, 0.01) : 0.01;
    worstDirection = std::max(worstDirection, angleDeg(d, s.direction));
    EXPECT_LT(angleDeg(d, s.direction), allowed) << i;
    if (!s.travelBefore) {
      extruded += s.extrusion;
      EXPECT_NEAR(m.e, extruded, 1e-4) << i;
      EXPECT_DOUBLE_EQ(m.feed, options.printFeed) << i;
    }
  }
  EXPECT_LT(worstPoint, 1e-3);
  EXPECT_LT(worstDirection, 1e-3);
  // The helix's direction circled the vertical four times: C went past 1080.
  double maxC = 0.0;
  for (const core::GcodeMove& m : moves)
    maxC = std::max(maxC, std::abs(m.c));
  EXPECT_GT(maxC, 1080.0);
  EXPECT_LT(stats.maxCStepDeg, 180.0);
}

// A numpunct with a decimal comma and digit grouping, as a German locale would have.
struct CommaPunct : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};

} // namespace

TEST(TableGcode, ConventionsOfTheTable) {
  core::TableKinematics k;
  // A = 90 turns the part's +Y up; C = 90 turns its +X to +Y; B = 90 turns +X to -Z.
  EXPECT_LT((core::directionToMachine({0, 1, 0}, 90, 0, k) - Eigen::Vector3d::UnitZ()).norm(),
            1e-12);
  EXPECT_LT((core::directionToMachine({1, 0, 0}, 0, 90, k) - Eigen::Vector3d::UnitY()).norm(),
            1e-12);
  k.axes = core::TableAxes::BC;
  EXPECT_LT((core::directionToMachine({1, 0, 0}, 90, 0, k) + Eigen::Vector3d::UnitZ()).norm(),
            1e-12);
  EXPECT_EQ(core::tiltLetter(core::TableAxes::AC), 'A');
  EXPECT_EQ(core::tiltLetter(core::TableAxes::BC), 'B');
  // The pivot is where the part point -partOffset goes, whatever the angles.
  for (core::TableAxes axes : {core::TableAxes::AC, core::TableAxes::BC}) {
    const core::TableKinematics o = offsetKinematics(axes);
    EXPECT_LT((core::tableToMachine(-o.partOffset, 37, -410, o) - o.pivot).norm(), 1e-12);
    const Eigen::Vector3d p(4, -7, 9);
    const Eigen::Vector3d m = core::tableToMachine(p, -63, 725, o);
    EXPECT_LT((core::machineToTable(m, -63, 725, o) - p).norm(), 1e-12);
    // The rotation is Rtilt * Rz(C).
    const Eigen::Vector3d tiltAxis =
        axes == core::TableAxes::AC ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Matrix3d r = Eigen::AngleAxisd(radians(-63), tiltAxis).toRotationMatrix() *
                              Eigen::AngleAxisd(radians(725), Eigen::Vector3d::UnitZ());
    EXPECT_LT((m - (o.pivot + r * (p + o.partOffset))).norm(), 1e-12);
  }
}

TEST(TableGcode, ChosenRotationTakesTheDirectionToMachineZ) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> tilt(1.0, 120.0), azimuth(-180.0, 180.0),
      c(-2000.0, 2000.0), previousTilt(-120.0, 120.0);
  for (core::TableAxes axes : {core::TableAxes::AC, core::TableAxes::BC}) {
    const core::TableKinematics k = offsetKinematics(axes);
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d t = direction(tilt(rng), azimuth(rng));
      core::TablePose previous;
      previous.tilt = previousTilt(rng);
      previous.c = c(rng);
      const core::TablePose pose = core::tablePose(Eigen::Vector3d(1, 2, 3), 2.5 * t, previous, k);
      EXPECT_FALSE(pose.held);
      EXPECT_LT(
          (core::directionToMachine(t, pose.tilt, pose.c, k) - Eigen::Vector3d::UnitZ()).norm(),
          1e-9);
      EXPECT_LT(pose.errorDeg, 1e-9);
      // Of the two solutions the nearer in C: within a quarter turn of the previous C.
      EXPECT_LE(std::abs(pose.c - previous.c), 90.0 + 1e-9);
      EXPECT_NEAR(std::abs(pose.tilt), angleDeg(t, Eigen::Vector3d::UnitZ()), 1e-9);
      EXPECT_FALSE(pose.beyondLimits);
      // The point is under the nozzle.
      const Eigen::Vector3d m(pose.x, pose.y, pose.z);
      EXPECT_LT((m - core::tableToMachine({1, 2, 3}, pose.tilt, pose.c, k)).norm(), 1e-12);
    }
  }
}

TEST(TableGcode, PrintingMovesKeepTheTipOnTheBeadWhileTheTableTurns) {
  // Far from the pivot, a path whose direction swings across the vertical (C turns half a
  // round there) and one that tilts to 100 deg and back: linear in the machine's axes, the
  // moves would sweep the tip off the bead by millimetres.
  core::GcodeOptions options;
  std::vector<core::GcodeSample> samples;
  for (int i = 0; i <= 40; ++i) {
    core::GcodeSample s;
    s.point = Eigen::Vector3d(30.0 + 0.3 * i, 10.0, 5.0);
    s.direction = i < 20 ? direction(4.0 - 0.2 * i, 0.0) : direction(0.2 * (i - 20), 180.0);
    s.extrusion = i > 0 ? 0.3 : 0.0;
    s.travelBefore = i == 0;
    samples.push_back(s);
  }
  for (int i = 0; i <= 40; ++i) {
    core::GcodeSample s;
    s.point = Eigen::Vector3d(-20.0, 25.0 - 0.4 * i, 8.0);
    s.direction = direction(100.0 * std::sin(3.14159265358979 * i / 40.0), 45.0 + 3.0 * i);
    s.extrusion = i > 0 ? 0.4 : 0.0;
    s.travelBefore = i == 0;
    samples.push_back(s);
  }
  core::GcodeStats stats;
  const std::string text = write(samples, options, &stats);
  EXPECT_GT(stats.movesSplit, 0);
  EXPECT_GE(stats.piecesAdded, stats.movesSplit);
  std::istringstream in(text);
  const std::vector<core::GcodeMove> all = core::readGcode(in, options);
  // Every sample is still reached, in order, with its extrusion.
  const std::vector<core::GcodeMove> reached = arrivals(all);
  ASSERT_EQ(reached.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector3d p =
        core::machineToTable(Eigen::Vector3d(reached[i].x, reached[i].y, reached[i].z),
                             reached[i].tilt, reached[i].c, options.kinematics);
    EXPECT_LT((p - samples[i].point).norm(), 1e-3) << i;
  }
  EXPECT_NEAR(all.back().e, 0.3 * 40 + 0.4 * 40, 1e-3);
  // Along every printing move and its pieces the tip stays within the deviation of the bead.
  double worst = 0.0;
  for (size_t m = 1; m < all.size(); ++m) {
    if (all[m].rapid)
      continue;
    // The bead this move lays: the segment both its ends lie on.
    auto tipAt = [&](const core::GcodeMove& g) {
      return core::machineToTable(Eigen::Vector3d(g.x, g.y, g.z), g.tilt, g.c, options.kinematics);
    };
    size_t from = samples.size();
    for (size_t i = 0; i + 1 < samples.size() && from == samples.size(); ++i)
      if (!samples[i + 1].travelBefore &&
          distanceToSegment(tipAt(all[m - 1]), samples[i].point, samples[i + 1].point) < 1e-3 &&
          distanceToSegment(tipAt(all[m]), samples[i].point, samples[i + 1].point) < 1e-3)
        from = i;
    ASSERT_LT(from, samples.size()) << "move " << m << " lays no bead of the path";
    for (int j = 1; j < 16; ++j)
      worst = std::max(worst,
                       distanceToSegment(tipAlong(all[m - 1], all[m], j / 16.0, options.kinematics),
                                         samples[from].point, samples[from + 1].point));
  }
  EXPECT_LT(worst, options.maxTipDeviation + 1e-3);
  // Without the pieces the same moves would stray far: the check above can fail.
  double direct = 0.0;
  for (size_t i = 1; i < reached.size(); ++i)
    if (!samples[i].travelBefore)
      for (int j = 1; j < 16; ++j)
        direct = std::max(direct, distanceToSegment(tipAlong(reached[i - 1], reached[i], j / 16.0,
                                                             options.kinematics),
                                                    samples[i - 1].point, samples[i].point));
  EXPECT_GT(direct, 1.0);
}

TEST(TableGcode, TiltBeyondTheTravelIsLeftOutAndReported) {
  core::GcodeOptions options;
  // One path: up, 100 deg, 150 deg (beyond), up, up, 150 deg, up (alone), 150 deg, up, up.
  const double tilts[] = {0, 100, 150, 0, 0, 150, 0, 150, 0, 0};
  std::vector<core::GcodeSample> samples;
  for (int i = 0; i < 10; ++i) {
    core::GcodeSample s;
    s.point = Eigen::Vector3d(i, 0.0, 1.0);
    s.direction = direction(tilts[i], 0.0);
    s.extrusion = 0.1 * i;
    s.travelBefore = i == 0;
    samples.push_back(s);
  }
  core::GcodeStats stats;
  const std::string text = write(samples, options, &stats);
  EXPECT_EQ(stats.beyondLimits, 3);
  EXPECT_EQ(stats.firstBeyondLimit, 2);
  EXPECT_EQ(stats.leftOut, 4);
  ASSERT_EQ(stats.leftOutAt.size(), 4u);
  EXPECT_EQ(stats.leftOutAt[3], samples[7].point);
  // The beads into and out of each sample left out: into 2, 3, 5, 6, 7 and 8.
  EXPECT_NEAR(stats.leftOutExtrusion, 0.1 * (2 + 3 + 5 + 6 + 7 + 8), 1e-12);
  // No move tilts beyond the travel; the rest is printed in three paths, each reached by a
  // travel: 0-1, 3-4, 8-9.
  std::istringstream in(text);
  const std::vector<core::GcodeMove> all = core::readGcode(in, options);
  for (const core::GcodeMove& m : all)
    EXPECT_LE(std::abs(m.tilt), options.kinematics.maxTiltDeg);
  const std::vector<core::GcodeMove> moves = arrivals(all);
  ASSERT_EQ(moves.size(), 6u);
  EXPECT_EQ(stats.paths, 3);
  const int kept[] = {0, 1, 3, 4, 8, 9};
  for (size_t m = 0; m < moves.size(); ++m) {
    const Eigen::Vector3d p =
        core::machineToTable(Eigen::Vector3d(moves[m].x, moves[m].y, moves[m].z), moves[m].tilt,
                             moves[m].c, options.kinematics);
    EXPECT_LT((p - samples[size_t(kept[m])].point).norm(), 1e-3) << m;
  }
  EXPECT_NEAR(all.back().e, stats.extrusion, 1e-3);
  EXPECT_NEAR(stats.extrusion, 0.1 * (1 + 4 + 9), 1e-9);
  // With a one-sided travel the solution inside it wins over the nearer C.
  options.kinematics.minTiltDeg = -30.0;
  core::TablePose previous;
  previous.c = -90.0; // nearest: the negative tilt
  const core::TablePose pose =
      core::tablePose(Eigen::Vector3d::Zero(), direction(60.0, 0.0), previous, options.kinematics);
  EXPECT_NEAR(pose.tilt, 60.0, 1e-9);
  EXPECT_NEAR(pose.c, 90.0, 1e-9);
}

// Three samples half a millimetre apart, tilted 40 degrees, towards +x, then +y, then +y again:
// the table turns C by 90 degrees into the second, its nozzle's axis pointing between +x and +y
// on the way.
namespace {
std::vector<core::GcodeSample> turnTowardsY() {
  std::vector<core::GcodeSample> samples;
  const double azimuths[] = {0.0, 90.0, 90.0};
  for (int i = 0; i < 3; ++i) {
    core::GcodeSample s;
    s.point = Eigen::Vector3d(0.5 * i, 0.0, 1.0);
    s.direction = direction(40.0, azimuths[i]);
    s.extrusion = 0.5;
    s.travelBefore = i == 0;
    samples.push_back(s);
  }
  return samples;
}
} // namespace

TEST(TableGcode, AMoveWhoseHeadWouldMeetThePlateIsNotPrinted) {
  // turnTowardsY, with the plate standing where the nozzle's axis points between +x and +y:
  // the head meets something there. Both ends are clear.
  core::GcodeOptions options;
  const std::vector<core::GcodeSample> samples = turnTowardsY();
  std::atomic<int> checked = 0; // the checks run in parallel
  // Clear by half a millimetre elsewhere.
  options.headWithin = [&](const Eigen::Vector3d&, const Eigen::Vector3d& axis, double margin) {
    ++checked;
    return (axis.x() > 0.2 && axis.y() > 0.2) || margin >= 0.5;
  };
  for (const Eigen::Vector3d& d : {samples[0].direction, samples[1].direction})
    ASSERT_FALSE(options.headWithin(Eigen::Vector3d::Zero(), d, 0.0));
  checked = 0;
  core::GcodeStats stats;
  const std::string text = write(samples, options, &stats);
  EXPECT_GT(checked.load(), 10);
  EXPECT_EQ(stats.headBreaks, 1);
  ASSERT_EQ(stats.headBreaksAt.size(), 1u);
  EXPECT_EQ(stats.headBreaksAt[0], samples[1].point);
  EXPECT_NEAR(stats.leftOutExtrusion, 0.5, 1e-12);
  EXPECT_EQ(stats.paths, 2); // a travel leads to the second sample instead
  EXPECT_EQ(stats.leftOut, 0);
  std::istringstream in(text);
  const std::vector<core::GcodeMove> all = core::readGcode(in, options);
  EXPECT_NEAR(all.back().e, 0.5, 1e-9); // the bead out of it only
  for (const core::GcodeMove& m : all) {
    // No move the machine makes puts the axis where the head meets something.
    const Eigen::Vector3d axis =
        core::directionToTable(Eigen::Vector3d::UnitZ(), m.tilt, m.c, options.kinematics);
    EXPECT_FALSE(axis.x() > 0.2 && axis.y() > 0.2) << m.tilt << " " << m.c;
  }
  // Far from anything, a move is not stepped: the start of each piece of it tells.
  checked = 0;
  options.headWithin = [&](const Eigen::Vector3d&, const Eigen::Vector3d&, double margin) {
    ++checked;
    return margin >= 1e3;
  };
  write(samples, options, &stats);
  EXPECT_EQ(checked.load(), stats.piecesAdded + 2);
  EXPECT_EQ(stats.headBreaks, 0);
  // Unchecked, the move is printed.
  options.headWithin = nullptr;
  write(samples, options, &stats);
  EXPECT_EQ(stats.headBreaks, 0);
  EXPECT_EQ(stats.paths, 1);
  EXPECT_NEAR(stats.leftOutExtrusion, 0.0, 1e-12);
}

TEST(TableGcode, AMoveWhoseHeadWouldMeetThePrintedPartIsNotPrinted) {
  // turnTowardsY, with the printed part (the beads laid before the sample moved into) where the
  // nozzle's axis points between +x and +y: the move into the second sample is left out.
  core::GcodeOptions options;
  const std::vector<core::GcodeSample> samples = turnTowardsY();
  std::vector<int64_t> asked;
  std::mutex guard; // the checks run in parallel
  options.headIntoPart = [&](const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& run,
                             int64_t before) {
    const std::lock_guard<std::mutex> lock(guard);
    EXPECT_LE(run.size(), 4u);
    bool meets = false;
    for (const auto& [tip, axis] : run) {
      asked.push_back(before);
      meets |= axis.x() > 0.2 && axis.y() > 0.2;
    }
    return meets;
  };
  core::GcodeStats stats;
  const std::string text = write(samples, options, &stats);
  // Stepped at a degree of the axis' turn, up to the first pose that meets the part; the move out
  // of the second sample does not turn the table and is as short as a step.
  EXPECT_GE(asked.size(), 5u);
  EXPECT_TRUE(std::all_of(asked.begin(), asked.end(), [](int64_t b) { return b == 1; }));
  EXPECT_EQ(stats.partBreaks, 1);
  EXPECT_EQ(stats.headBreaks, 0);
  ASSERT_EQ(stats.partBreaksAt.size(), 1u);
  EXPECT_EQ(stats.partBreaksAt[0], samples[1].point);
  EXPECT_NEAR(stats.leftOutExtrusion, 0.5, 1e-12);
  EXPECT_EQ(stats.paths, 2);
  std::istringstream in(text);
  const std::vector<core::GcodeMove> all = core::readGcode(in, options);
  EXPECT_NEAR(all.back().e, 0.5, 1e-9);
  for (const core::GcodeMove& m : all) {
    const Eigen::Vector3d axis =
        core::directionToTable(Eigen::Vector3d::UnitZ(), m.tilt, m.c, options.kinematics);
    EXPECT_FALSE(axis.x() > 0.2 && axis.y() > 0.2) << m.tilt << " " << m.c;
  }
  // Nothing printed in the way: the move is printed.
  options.headIntoPart = [](const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>&,
                            int64_t) { return false; };
  write(samples, options, &stats);
  EXPECT_EQ(stats.partBreaks, 0);
  EXPECT_EQ(stats.paths, 1);
}

namespace {

// The helix program written for a table and read back; only that table's tilt letter is used.
void expectTableRoundTrip(core::TableAxes axes, const char* used, const char* unused) {
  core::GcodeOptions options;
  options.kinematics = offsetKinematics(axes);
  const std::vector<core::GcodeSample> samples = helixProgram();
  expectRoundTrip(samples, options);
  const std::string text = write(samples, options);
  EXPECT_NE(text.find(used), std::string::npos);
  EXPECT_EQ(text.find(unused), std::string::npos);
}

} // namespace

TEST(TableGcode, WriteReadRoundTripAC) {
  expectTableRoundTrip(core::TableAxes::AC, " A", " B");
}

TEST(TableGcode, WriteReadRoundTripBC) {
  expectTableRoundTrip(core::TableAxes::BC, " B", " A");
}

TEST(TableGcode, TravelsRetractTurnAboveWhatIsPrintedAndComeBackDown) {
  core::GcodeOptions options;
  options.safeZ = 7.0;
  options.clearance = 4.0;
  options.keepClear = {{30.0, 30.0, -2.0}}; // a plate corner, beyond every sample
  const std::vector<core::GcodeSample> samples = helixProgram();
  std::istringstream in(write(samples, options));
  const std::vector<core::GcodeMove> moves = core::readGcode(in, options);
  // The part turns about the pivot within the ball holding the plate and what is printed: the
  // table turns only with the nozzle above it.
  const double ball = std::hypot(30.0, 30.0, -2.0);
  int travels = 0;
  for (size_t i = 1; i + 4 < moves.size(); ++i) {
    if (!(moves[i].rapid && !moves[i - 1].rapid))
      continue;
    ++travels;
    const core::GcodeMove &retract = moves[i], &rise = moves[i + 1], &cross = moves[i + 2],
                          &above = moves[i + 3], &onto = moves[i + 4];
    for (const core::GcodeMove* m : {&retract, &rise, &cross, &above})
      EXPECT_TRUE(m->rapid && m->travel) << m->line;
    EXPECT_TRUE(onto.rapid && !onto.travel);
    EXPECT_FALSE(moves[i + 5].rapid);
    // Back along the nozzle's axis (the printing direction), the table as it was.
    EXPECT_NEAR(retract.z, moves[i - 1].z + 4.0, 1e-4);
    EXPECT_DOUBLE_EQ(retract.tilt, moves[i - 1].tilt);
    EXPECT_DOUBLE_EQ(retract.c, moves[i - 1].c);
    // Up clear of the ball, the table still; across and round up there.
    EXPECT_GE(rise.z, ball + 7.0 - 1e-4);
    EXPECT_DOUBLE_EQ(rise.tilt, moves[i - 1].tilt);
    EXPECT_DOUBLE_EQ(cross.z, rise.z);
    // Down to above the next sample, the table turned to it, and onto it along the axis.
    EXPECT_NEAR(above.z, onto.z + 4.0, 1e-4);
    EXPECT_DOUBLE_EQ(above.tilt, onto.tilt);
    EXPECT_DOUBLE_EQ(above.x, onto.x);
    EXPECT_DOUBLE_EQ(above.y, onto.y);
    EXPECT_DOUBLE_EQ(cross.tilt, onto.tilt);
    EXPECT_DOUBLE_EQ(retract.feed, options.travelFeed);
    for (const core::GcodeMove* m : {&retract, &rise, &cross, &above, &onto})
      EXPECT_DOUBLE_EQ(m->e, moves[i - 1].e); // no extrusion while travelling
  }
  EXPECT_EQ(travels, 2);
}

TEST(TableGcode, CIsUnwrappedAroundTheVertical) {
  for (double sense : {1.0, -1.0}) {
    std::vector<core::GcodeSample> samples;
    std::vector<Eigen::Vector3d> p, d;
    for (int i = 0; i <= 5 * 72; ++i) { // five turns, 5 degrees apart
      const double a = sense * 5.0 * i;
      p.emplace_back(10.0 * std::cos(radians(a)), 10.0 * std::sin(radians(a)), 1.0);
      d.push_back(direction(35.0, a));
    }
    appendPath(samples, p, d);
    core::GcodeOptions options;
    core::GcodeStats stats;
    std::istringstream in(write(samples, options, &stats));
    const std::vector<core::GcodeMove> moves = arrivals(core::readGcode(in, options));
    ASSERT_EQ(moves.size(), samples.size());
    double largest = 0.0;
    for (size_t i = 1; i < moves.size(); ++i)
      largest = std::max(largest, std::abs(moves[i].c - moves[i - 1].c));
    EXPECT_LT(largest, 5.0 + 1e-3);
    EXPECT_LT(stats.maxCStepDeg, 5.0 + 1e-9);
    EXPECT_LT(stats.maxTiltStepDeg, 1e-9);
    // Five full turns, all in the one sense, never wrapped back.
    EXPECT_NEAR(moves.back().c - moves.front().c, -sense * 1800.0, 1e-3);
  }
}

TEST(TableGcode, CIsHeldThroughTheVertical) {
  core::TableKinematics k;
  core::TablePose previous;
  previous.tilt = 0.2;
  previous.c = 123.4;
  // Exactly vertical: C stays and the direction is exact.
  core::TablePose pose = core::tablePose({1, 2, 3}, Eigen::Vector3d::UnitZ(), previous, k);
  EXPECT_TRUE(pose.held);
  EXPECT_DOUBLE_EQ(pose.c, 123.4);
  EXPECT_NEAR(pose.tilt, 0.0, 1e-12);
  EXPECT_LT(pose.errorDeg, 1e-12);
  // Within the singular cone: C stays, the error is below the direction's tilt.
  pose = core::tablePose({1, 2, 3}, direction(0.3, 70.0), previous, k);
  EXPECT_TRUE(pose.held);
  EXPECT_DOUBLE_EQ(pose.c, 123.4);
  EXPECT_LE(pose.errorDeg, 0.3 + 1e-12);
  EXPECT_GT(pose.errorDeg, 0.0);

  // A direction sweeping through the vertical in a plane: C never moves, the tilt changes sign
  // instead (a degree a sample).
  for (double azimuth : {0.0, 30.0, 135.0, -100.0}) {
    std::vector<core::GcodeSample> samples;
    std::vector<Eigen::Vector3d> p, d;
    for (int i = 0; i <= 80; ++i) {
      p.emplace_back(0.5 * i, 0.0, 2.0);
      d.push_back(direction(40.0 - i, azimuth));
    }
    appendPath(samples, p, d);
    core::GcodeOptions options;
    core::GcodeStats stats;
    write(samples, options, &stats);
    EXPECT_EQ(stats.held, 1);
    EXPECT_LT(stats.maxCStepDeg, 1e-9) << azimuth;
    EXPECT_NEAR(stats.maxTiltStepDeg, 1.0, 1e-9) << azimuth;
  }
  // A direction round a small circle through the vertical: its azimuth turns half as fast as
  // the circle is run, and C no faster across the vertical.
  {
    std::vector<core::GcodeSample> samples;
    std::vector<Eigen::Vector3d> p, d;
    const double rho = radians(10.0);
    const Eigen::Vector3d axis(std::sin(rho), 0.0, std::cos(rho));
    const Eigen::Vector3d e1(std::cos(rho), 0.0, -std::sin(rho)), e2 = Eigen::Vector3d::UnitY();
    // 5 degrees apart, i = 36 at the vertical, its neighbours 0.87 degrees from it.
    for (int i = 0; i <= 72; ++i) {
      const double s = radians(5.0 * i);
      p.emplace_back(std::cos(s), std::sin(s), 1.0);
      d.push_back(std::cos(rho) * axis + std::sin(rho) * (std::cos(s) * e1 + std::sin(s) * e2));
    }
    appendPath(samples, p, d);
    core::GcodeOptions options;
    core::GcodeStats stats;
    write(samples, options, &stats);
    EXPECT_EQ(stats.held, 1);
    EXPECT_LT(stats.maxHeldErrorDeg, 1e-9);
    // About 2.5 a sample, twice that across the held sample.
    EXPECT_LT(stats.maxCStepDeg, 5.0 + 0.1);
    EXPECT_LT(stats.maxTiltStepDeg, 1.0);
  }
}

TEST(TableGcode, ReaderFollowsModalWordsAndComments) {
  const std::string program = "; a printer program\n"
                              "%\n"
                              "N1 G21 G90 (mm, absolute) M82\n"
                              "G92 E0\n"
                              "G0 X10 Y20 Z5 F6000 ; travel\n"
                              "G1 Z0.2 E0.5 F1200\n"
                              "G1 X11 (Y and Z stay) E1.0\n"
                              "x12e1.5*57\n"
                              "G91\n"
                              "G1 X1 Y-1 A5 C-10 E0.5\n"
                              "G90\n"
                              "M83\n"
                              "G1 X0 E.25\n"
                              "M104 S200\n"
                              "G28 X0\n"
                              "M117 Hello, 1.2.3 (world\n"
                              "G92 X100\n"
                              "G1 X101 B7\n"
                              "G20\n"
                              "G1 Y1 F10\n"
                              "G2 X5 Y5 I1 J0\n"
                              "X6\n"
                              "G1 Z +1.5\n";
  core::GcodeOptions options;
  std::istringstream in(program);
  const std::vector<core::GcodeMove> m = core::readGcode(in, options);
  ASSERT_EQ(m.size(), 9u);
  EXPECT_EQ(m[0].line, 5);
  EXPECT_TRUE(m[0].rapid);
  EXPECT_DOUBLE_EQ(m[0].x, 10.0);
  EXPECT_DOUBLE_EQ(m[0].y, 20.0);
  EXPECT_DOUBLE_EQ(m[0].z, 5.0);
  EXPECT_DOUBLE_EQ(m[0].feed, 6000.0);
  EXPECT_FALSE(m[1].rapid);
  EXPECT_DOUBLE_EQ(m[1].z, 0.2);
  EXPECT_DOUBLE_EQ(m[1].e, 0.5);
  EXPECT_DOUBLE_EQ(m[1].feed, 1200.0);
  EXPECT_DOUBLE_EQ(m[2].x, 11.0);
  EXPECT_DOUBLE_EQ(m[2].y, 20.0);
  EXPECT_DOUBLE_EQ(m[2].z, 0.2);
  EXPECT_DOUBLE_EQ(m[2].e, 1.0);
  EXPECT_EQ(m[3].line, 8); // modal G1, lower case, checksum
  EXPECT_FALSE(m[3].rapid);
  EXPECT_DOUBLE_EQ(m[3].x, 12.0);
  EXPECT_DOUBLE_EQ(m[3].e, 1.5);
  // G91: every axis relative, E too.
  EXPECT_DOUBLE_EQ(m[4].x, 13.0);
  EXPECT_DOUBLE_EQ(m[4].y, 19.0);
  EXPECT_DOUBLE_EQ(m[4].tilt, 5.0);
  EXPECT_DOUBLE_EQ(m[4].c, -10.0);
  EXPECT_DOUBLE_EQ(m[4].e, 2.0);
  // G90 then M83: axes absolute, E relative.
  EXPECT_DOUBLE_EQ(m[5].x, 0.0);
  EXPECT_DOUBLE_EQ(m[5].e, 2.25);
  EXPECT_DOUBLE_EQ(m[5].tilt, 5.0);
  // M104, G28 and the message moved nothing; G92 X100 shifted X; B is not an axis of A-C.
  EXPECT_EQ(m[6].line, 18);
  EXPECT_DOUBLE_EQ(m[6].x, 1.0);
  EXPECT_DOUBLE_EQ(m[6].tilt, 5.0);
  // Inches; the arc and the modal arc move are not followed.
  EXPECT_EQ(m[7].line, 20);
  EXPECT_DOUBLE_EQ(m[7].y, 25.4);
  EXPECT_DOUBLE_EQ(m[7].feed, 254.0);
  EXPECT_DOUBLE_EQ(m[7].x, 1.0);
  EXPECT_EQ(m[8].line, 23); // a space between the letter and its number
  EXPECT_DOUBLE_EQ(m[8].x, 1.0);
  EXPECT_DOUBLE_EQ(m[8].y, 25.4);
  EXPECT_DOUBLE_EQ(m[8].z, 38.1);

  // B-C reads B as the tilt; another extrusion letter.
  options.kinematics.axes = core::TableAxes::BC;
  options.extrusionLetter = 'U';
  std::istringstream bc("G1 A3 B4 C5 E6 U7\n");
  const std::vector<core::GcodeMove> b = core::readGcode(bc, options);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_DOUBLE_EQ(b[0].tilt, 4.0);
  EXPECT_DOUBLE_EQ(b[0].c, 5.0);
  EXPECT_DOUBLE_EQ(b[0].e, 7.0);
}

TEST(TableGcode, ReaderNamesTheLineOfAMalformedNumber) {
  const core::GcodeOptions options;
  for (const char* bad : {"G1 X1.2.3", "G1 Y", "G1 X--1", "G1 X1-2", "G1 X.", "G1 Z1e5e",
                          "G1 X[1+2]", "G1 X1 (unclosed"}) {
    std::istringstream in(std::string("G21\n; fine\n") + bad + "\nG1 X1\n");
    try {
      core::readGcode(in, options);
      ADD_FAILURE() << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
    }
  }
  std::istringstream in("G1 X1.2.3\n");
  try {
    core::readGcode(in, options);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "line 1: malformed number 'X1.2.3'");
  }
}

TEST(TableGcode, OutputIsDeterministicAndLocaleFree) {
  core::GcodeOptions options;
  options.kinematics = offsetKinematics(core::TableAxes::AC);
  options.header = "accrete test\n\nthree paths";
  const std::vector<core::GcodeSample> samples = helixProgram();
  const std::string first = write(samples, options);
  EXPECT_EQ(first, write(samples, options));
  EXPECT_EQ(first.rfind("; accrete test\n;\n; three paths\n", 0), 0u);
  EXPECT_NE(first.find("\nG21 G90\nM82\nG92 E0.0000\n"), std::string::npos);
  EXPECT_EQ(first.substr(first.size() - 3), "M2\n");
  // A tiny negative number is written as zero, without a sign.
  std::vector<core::GcodeSample> tiny(1);
  tiny[0].point = Eigen::Vector3d(-1e-9, 0.0, 0.0);
  EXPECT_NE(write(tiny, core::GcodeOptions{}).find("G0 X0.0000 Y0.0000 A0.0000 C0.0000 ; travel\n"),
            std::string::npos);

  // A decimal comma in the stream and the global locale changes nothing.
  const std::locale comma(std::locale::classic(), new CommaPunct);
  const std::locale old = std::locale::global(comma);
  std::ostringstream out;
  out.imbue(comma);
  core::writeTableGcode(out, samples, options);
  std::locale::global(old);
  EXPECT_EQ(out.str(), first);

  std::istringstream in(first);
  in.imbue(comma);
  // Each travel retracts (not the first), rises, crosses and comes down before its sample.
  EXPECT_EQ(core::readGcode(in, options).size(), samples.size() + 3 + 4 * 2);
}

TEST(TableGcode, InvalidOptionsAreRejected) {
  const std::vector<core::GcodeSample> samples(2);
  core::GcodeOptions options;
  options.extrusionLetter = 'A'; // the tilt's
  EXPECT_THROW(write(samples, options), std::runtime_error);
  options = {};
  options.decimals = 20;
  EXPECT_THROW(write(samples, options), std::runtime_error);
  options = {};
  options.printFeed = 0.0;
  EXPECT_THROW(write(samples, options), std::runtime_error);
  std::vector<core::GcodeSample> bad(1);
  bad[0].direction = Eigen::Vector3d::Zero();
  EXPECT_THROW(write(bad, core::GcodeOptions{}), std::runtime_error);
  bad[0].direction = Eigen::Vector3d::UnitZ();
  bad[0].point.x() = std::nan("");
  EXPECT_THROW(write(bad, core::GcodeOptions{}), std::runtime_error);
}
