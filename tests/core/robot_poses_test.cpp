#include "accrete/core/geometry.h"
#include "accrete/core/robot_poses.h"
#include "shapes.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace accrete;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Two paths over a 40 x 40 mm plate: a ring at z = 3 printed straight up, then a ring at z = 10
// whose directions lean out by up to 40 degrees (a curved layer's orientations).
core::Toolpaths rings() {
  core::Toolpaths t;
  for (int r = 0; r < 2; ++r) {
    core::Toolpath p;
    p.layer = r + 1;
    p.path = 0;
    const int n = 120;
    for (int i = 0; i <= n; ++i) {
      const double a = 2.0 * kPi * i / n;
      p.points.emplace_back(12.0 * std::cos(a), 12.0 * std::sin(a), r == 0 ? 3.0 : 10.0);
      const double lean = r == 0 ? 0.0 : (40.0 * kPi / 180.0) * std::sin(a / 2.0);
      p.directions.push_back(Eigen::Vector3d(std::sin(lean) * std::cos(a),
                                             std::sin(lean) * std::sin(a), std::cos(lean))
                                 .normalized());
      p.flow.push_back(1.0);
    }
    t.paths.push_back(std::move(p));
  }
  return t;
}

core::Platform plate() {
  core::Platform p;
  p.outline = {{-20, -20}, {20, -20}, {20, 20}, {-20, 20}};
  return p;
}

} // namespace

TEST(RobotPoses, ChosenConfigurationsPutEverySampleAtTheNozzle) {
  const core::Toolpaths paths = rings();
  const core::TriangleMesh model = test::makeBox({-15, -15, 0}, {15, 15, 12});
  const core::RobotPlan plan =
      core::computeRobotPlan(paths, plate(), model, core::NozzleModel{}, core::RobotOptions{});
  EXPECT_EQ(plan.samples, 242);
  EXPECT_EQ(plan.unreachable, 0);
  ASSERT_EQ(plan.joints.size(), 242u);
  const Eigen::Vector3d up = -plan.cell.nozzleAxis.normalized();
  size_t n = 0;
  for (const core::Toolpath& p : paths.paths)
    for (size_t i = 0; i < p.points.size(); ++i, ++n) {
      // base * FK(q) is the flange in the world; the part frame hangs off it.
      const Eigen::Isometry3d part =
          plan.cell.base * core::ur5Forward(plan.joints[n], plan.cell.arm) * plan.flangeToPart;
      EXPECT_LT((part * p.points[i] - plan.cell.nozzleTip).norm(), 0.01);
      const double angle =
          std::acos(std::clamp((part.linear() * p.directions[i]).dot(up), -1.0, 1.0));
      EXPECT_LT(angle * 180.0 / kPi, 0.01);
      EXPECT_EQ(plan.extruding[n], i > 0);
    }
  // Consecutive samples 0.6 mm apart whose orientations turn by under 2 degrees: small steps.
  EXPECT_LT(plan.maxJointStepDeg, 10.0);
  EXPECT_GT(plan.fabricationMinutes, 0.0);
}

TEST(RobotPoses, TheLayeredGraphBeatsTheGreedyChoice) {
  // Greedy: each sample takes the feasible configuration nearest to the one before. The
  // dynamic programme minimises the whole sum, so it never travels further.
  const core::Toolpaths paths = rings();
  const core::TriangleMesh model = test::makeBox({-15, -15, 0}, {15, 15, 12});
  core::RobotOptions options;
  const core::RobotPlan plan = core::computeRobotPlan(paths, plate(), model, {}, options);
  const Eigen::Isometry3d partToFlange = plan.flangeToPart.inverse();
  Eigen::AlignedBox3d box;
  for (const auto& v : model.vertices)
    box.extend(v);
  box.extend(Eigen::Vector3d(-20, -20, -2)).extend(Eigen::Vector3d(20, 20, 0));
  double greedy = 0.0;
  core::JointVector last = core::JointVector::Zero();
  bool first = true;
  for (const core::Toolpath& p : paths.paths)
    for (size_t i = 0; i < p.points.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      core::JointVector pick = core::JointVector::Zero();
      for (int k = 0; k < options.rotations; ++k) {
        const Eigen::Isometry3d part = core::partPose(p.points[i], p.directions[i],
                                                      2.0 * kPi * k / options.rotations, plan.cell);
        for (const core::JointVector& q : core::ur5Inverse(part * partToFlange, plan.cell.arm)) {
          if (!core::feasible(q, plan.cell, {}, box, part))
            continue;
          double d = 0.0;
          for (int j = 0; j < 6; ++j)
            d += first ? 0.0 : std::abs(std::remainder(q[j] - last[j], 2.0 * kPi));
          if (d < best) {
            best = d;
            pick = q;
          }
        }
      }
      ASSERT_TRUE(std::isfinite(best));
      greedy += best;
      last = pick;
      first = false;
    }
  EXPECT_LE(plan.jointTravel, greedy + 1e-9);
}

TEST(RobotPoses, TravelsBetweenFarOrientationsAreClearAndNeverFoldTheElbow) {
  // Short paths over the plate whose directions lean 70 degrees, each the opposite way to the
  // one before: every travel turns the part over, and the arm may change branch to do it.
  core::Toolpaths t;
  for (int k = 0; k < 8; ++k) {
    core::Toolpath p;
    p.layer = 1;
    p.path = k;
    const double a = 2.0 * kPi * k / 8.0, lean = (k % 2 ? 70.0 : -70.0) * kPi / 180.0;
    const Eigen::Vector3d d(std::sin(lean) * std::cos(a), std::sin(lean) * std::sin(a),
                            std::cos(lean));
    for (int i = 0; i < 6; ++i) {
      p.points.emplace_back(10.0 * std::cos(a) + 0.5 * i * std::sin(a),
                            10.0 * std::sin(a) - 0.5 * i * std::cos(a), 25.0);
      p.directions.push_back(d);
      p.flow.push_back(1.0);
    }
    t.paths.push_back(std::move(p));
  }
  const core::RobotPlan plan = core::computeRobotPlan(
      t, plate(), test::makeBox({-15, -15, 0}, {15, 15, 26}), core::NozzleModel{}, {});
  ASSERT_EQ(plan.unreachable, 0);
  EXPECT_EQ(plan.travels, 8);
  EXPECT_EQ(plan.travelsBlocked, 0);
  for (size_t n = 0; n < plan.joints.size(); ++n) {
    EXPECT_LE(std::abs(plan.joints[n][2]), kPi) << n;
    for (const core::JointVector& q : plan.travel[n]) {
      EXPECT_LE(std::abs(q[2]), kPi) << n;
      EXPECT_FALSE(core::ur5SelfCollides(q, plan.cell.arm)) << n << ": " << q.transpose();
    }
  }
}

TEST(RobotPoses, UnreachableSamplesAreCountedWithTheirPlace) {
  core::RobotOptions options;
  options.cell.nozzleTip = Eigen::Vector3d(2000.0, 0.0, 400.0); // beyond the arm's reach
  const core::RobotPlan plan = core::computeRobotPlan(
      rings(), plate(), test::makeBox({-15, -15, 0}, {15, 15, 12}), {}, options);
  EXPECT_EQ(plan.unreachable, 242);
  EXPECT_TRUE(plan.joints.empty());
  ASSERT_EQ(plan.unreachableAt.size(), 100u);
  EXPECT_NEAR(plan.unreachableAt.front().z(), 3.0, 1e-12);
}

TEST(RobotPoses, ConfigurationsThroughTheTableOrTheNozzleAreInfeasible) {
  const core::Toolpaths paths = rings();
  const core::TriangleMesh model = test::makeBox({-15, -15, 0}, {15, 15, 12});
  const core::RobotPlan plan = core::computeRobotPlan(paths, plate(), model, {}, {});
  ASSERT_FALSE(plan.joints.empty());
  const core::JointVector q = plan.joints.front();
  const Eigen::Isometry3d part =
      plan.cell.base * core::ur5Forward(q, plan.cell.arm) * plan.flangeToPart;
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-20, -20, -2), Eigen::Vector3d(20, 20, 12));
  EXPECT_TRUE(core::feasible(q, plan.cell, {}, box, part));
  // The elbow swung down through the table.
  for (double shoulder : {kPi / 2.0, -kPi / 2.0}) {
    core::JointVector down = q;
    down[1] = shoulder;
    down[2] = 0.0;
    if (core::ur5Capsules(down, plan.cell.arm)[3].b.z() < -100.0) {
      EXPECT_FALSE(core::feasible(down, plan.cell, {}, box, part));
    }
  }
  // The nozzle moved onto the elbow.
  core::RobotCell moved = plan.cell;
  moved.nozzleTip = core::ur5Capsules(q, plan.cell.arm)[2].b + Eigen::Vector3d(0, 0, 30);
  EXPECT_FALSE(core::feasible(q, moved, {}, box, part));
  // The part's box reaching down onto the forearm.
  const Eigen::Vector3d forearm = part.inverse() * core::ur5Capsules(q, plan.cell.arm)[3].a;
  Eigen::AlignedBox3d big = box;
  big.extend(forearm);
  EXPECT_FALSE(core::feasible(q, plan.cell, {}, big, part));
}

TEST(RobotPoses, PrintingMovesKeepTheTipOnTheirSegmentAndTheWristOnItsSide) {
  // One path round a ring whose directions lean further and further out, up to 100 degrees, as
  // their azimuth turns round once, printed with one rotation about the nozzle: the part turns
  // over under the nozzle with no freedom left to keep the wrist from its singularity.
  core::Toolpaths t;
  core::Toolpath p;
  p.layer = 1;
  const int n = 480;
  for (int i = 0; i <= n; ++i) {
    const double a = 3.0 * kPi * i / n, lean = (100.0 * kPi / 180.0) * i / n,
                 az = 2.0 * kPi * i / n;
    p.points.emplace_back(12.0 * std::cos(a), 12.0 * std::sin(a), 25.0);
    p.directions.push_back(Eigen::Vector3d(std::sin(lean) * std::cos(az),
                                           std::sin(lean) * std::sin(az), std::cos(lean)));
    p.flow.push_back(1.0);
  }
  t.paths.push_back(std::move(p));
  core::RobotOptions options;
  options.rotations = 1;
  const core::RobotPlan plan = core::computeRobotPlan(
      t, plate(), test::makeBox({-15, -15, 0}, {15, 15, 25}), core::NozzleModel{}, options);
  EXPECT_LE(plan.unreachable, 2);
  const std::vector<Eigen::Vector3d>& points = t.paths[0].points;
  auto tipAt = [&](const core::JointVector& q) {
    const Eigen::Isometry3d part =
        plan.cell.base * core::ur5Forward(q, plan.cell.arm) * plan.flangeToPart;
    return Eigen::Vector3d(part.inverse() * plan.cell.nozzleTip);
  };
  int64_t extruding = 0, jumps = 0;
  for (size_t k = 1; k < plan.joints.size(); ++k) {
    if (!plan.extruding[k])
      continue;
    ++extruding;
    // A step no smooth way makes is a discontinuity, counted as one (verify finds its joints
    // turning past the step).
    if ((plan.joints[k] - plan.joints[k - 1]).cwiseAbs().maxCoeff() >
        options.maxJointStepDeg * kPi / 180.0) {
      ++jumps;
      continue;
    }
    const Eigen::Vector3d& a = points[size_t(plan.sample[k - 1])];
    const Eigen::Vector3d& b = points[size_t(plan.sample[k])];
    std::vector<core::JointVector> way{plan.joints[k - 1]};
    way.insert(way.end(), plan.along[k].begin(), plan.along[k].end());
    way.push_back(plan.joints[k]);
    double most = 0.0;
    for (size_t j = 0; j + 1 < way.size(); ++j) {
      EXPECT_GT(std::sin(way[j][4]) * std::sin(way[j + 1][4]), 0.0) << "move " << k;
      for (int s = 1; s < 16; ++s)
        most = std::max(most, core::squaredDistanceToSegment(
                                  tipAt(way[j] + (s / 16.0) * (way[j + 1] - way[j])), a, b));
    }
    EXPECT_LT(std::sqrt(most), 0.1) << "move " << k;
  }
  EXPECT_EQ(jumps, plan.discontinuities);
  // Nearly all of it printed, what is not counted.
  EXPECT_GE(extruding, int64_t(n) - 8);
  EXPECT_LE(plan.unprintedSegments, plan.printingMovesOffPath + plan.printingMovesInContact);
}

TEST(RobotPoses, ASampleWithNoFeasiblePoseSplitsItsPathAndIsReported) {
  // The first ring's sample 60 asks for the nozzle to point down through the plate: no pose holds
  // it, so the ring is printed up to sample 59, a travel leads to sample 61 and the ring resumes
  // there; the sample and the two beads it ends and starts are counted and located.
  core::Toolpaths t = rings();
  const Eigen::Vector3d at = t.paths[0].points[60];
  t.paths[0].directions[60] = -Eigen::Vector3d::UnitZ();
  const core::RobotPlan plan = core::computeRobotPlan(
      t, plate(), test::makeBox({-15, -15, 0}, {15, 15, 12}), core::NozzleModel{}, {});
  EXPECT_EQ(plan.headInCell, 1);
  ASSERT_EQ(plan.unreachable, 1);
  ASSERT_EQ(plan.unreachableAt.size(), 1u);
  EXPECT_LT((plan.unreachableAt[0] - at).norm(), 1e-12);
  ASSERT_EQ(plan.sample.size(), 241u);
  ASSERT_EQ(plan.sample[59], 59);
  ASSERT_EQ(plan.sample[60], 61);
  EXPECT_TRUE(plan.extruding[59]);
  EXPECT_FALSE(plan.extruding[60]); // the travel round the sample
  EXPECT_TRUE(plan.extruding[61]);
  EXPECT_EQ(plan.travelsBlocked, 0);
  const std::vector<Eigen::Vector3d>& ring = t.paths[0].points;
  EXPECT_NEAR(plan.unprintedLength, (ring[60] - ring[59]).norm() + (ring[61] - ring[60]).norm(),
              1e-9);
  // The travel lifts off the ring: its waypoints keep the tip above the bead it leaves.
  double highest = 0.0;
  for (const core::JointVector& q : plan.travel[60]) {
    const Eigen::Isometry3d part =
        plan.cell.base * core::ur5Forward(q, plan.cell.arm) * plan.flangeToPart;
    highest = std::max(highest, (part.inverse() * plan.cell.nozzleTip).z());
  }
  EXPECT_GT(highest, 3.0 + 2.0);
}

TEST(RobotPoses, TheAdapterRimAtThePlatesEdgeStaysUnderThePlate) {
  // A plate 21.6 mm deep: the adapter is as wide as that, its rim touching the plate's long
  // edges. A sample 1.36 mm above the plate and 1.2 mm in from an edge, printed sideways out of
  // the part (its direction exactly in the y-z plane): no rotation about the nozzle may be
  // refused for the rim's points on the edge, which rounding would otherwise put a hair outside
  // the plate. The rotations held are those held with the direction a micro-radian off.
  core::Platform plate;
  plate.outline = {{-15.8, -10.8}, {15.8, -10.8}, {15.8, 10.8}, {-15.8, 10.8}};
  core::RobotCell cell;
  cell.adapter.radius = core::adapterRadiusUnder(plate, cell.adapter.radius);
  ASSERT_NEAR(cell.adapter.radius, 10.8, 1e-12);
  const Eigen::Isometry3d toPart = core::flangeToPart(plate, cell).inverse();
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-15.8, -10.8, -2.0),
                                Eigen::Vector3d(15.8, 10.8, 12));
  const Eigen::Vector3d point(-4.5, -9.6, 1.36);
  auto held = [&](const Eigen::Vector3d& direction, std::string& pattern) {
    int rotations = 0;
    for (int r = 0; r < 30; ++r) {
      const Eigen::Isometry3d part =
          core::partPose(point, direction.normalized(), 2.0 * kPi * r / 30, cell);
      int clear = 0;
      for (const core::Ur5Solution& s :
           core::ur5InverseSolutions(cell.base.inverse() * part * toPart, cell.arm))
        clear += core::feasible(s.q, cell, core::NozzleModel{}, box, part);
      pattern += char('0' + clear);
      rotations += clear > 0;
    }
    return rotations;
  };
  std::string exact, off;
  const int rotations = held(Eigen::Vector3d(0.0, -0.999, -0.041), exact);
  held(Eigen::Vector3d(1e-6, -0.999, -0.041), off);
  EXPECT_EQ(exact, off);
  EXPECT_EQ(rotations, 30) << exact;
}
