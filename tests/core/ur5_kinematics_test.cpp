#include "accrete/core/ur5_kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace accrete;
using core::JointVector;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Round-trip tolerances: 1e-9 relative to the arm's 1000 mm scale, i.e. 1e-6 mm in position,
// and 1e-9 on each rotation matrix entry. Double-precision FK/IK errors are around 1e-12 mm and
// 1e-15 here; the margin is for the clamped asin/acos at singular poses, whose angles are only
// good to about sqrt(machine epsilon) but which leave the pose itself exact to second order.
constexpr double kPositionTolerance = 1e-6;
constexpr double kRotationTolerance = 1e-9;
// How close a returned configuration must be to the one the pose came from (modulo 2 pi).
constexpr double kJointTolerance = 1e-6;

JointVector joints(double q1, double q2, double q3, double q4, double q5, double q6) {
  JointVector q;
  q << q1, q2, q3, q4, q5, q6;
  return q;
}

JointVector randomJoints(std::mt19937& rng, double range = 2.0 * kPi) {
  std::uniform_real_distribution<double> angle(-range, range);
  JointVector q;
  for (int i = 0; i < 6; ++i)
    q[i] = angle(rng);
  q[2] = std::remainder(q[2], 2.0 * kPi); // the elbow within its limits, +-pi
  return q;
}

// Largest joint difference with every difference taken modulo 2 pi.
double jointDistanceMod2Pi(const JointVector& a, const JointVector& b) {
  double worst = 0.0;
  for (int i = 0; i < 6; ++i)
    worst = std::max(worst, std::abs(std::remainder(a[i] - b[i], 2.0 * kPi)));
  return worst;
}

double closestMod2Pi(const std::vector<JointVector>& solutions, const JointVector& q) {
  double best = INFINITY;
  for (const JointVector& s : solutions)
    best = std::min(best, jointDistanceMod2Pi(s, q));
  return best;
}

// Every solution is finite, inside the limits and reproduces the pose.
void expectAllReproduce(const std::vector<JointVector>& solutions, const Eigen::Isometry3d& pose,
                        const core::Ur5Parameters& p = {}) {
  for (const JointVector& s : solutions) {
    ASSERT_TRUE(s.allFinite()) << s.transpose();
    EXPECT_TRUE(core::withinLimits(s, p)) << s.transpose();
    const Eigen::Isometry3d fk = core::ur5Forward(s, p);
    EXPECT_LE((fk.translation() - pose.translation()).norm(), kPositionTolerance) << s.transpose();
    EXPECT_LE((fk.linear() - pose.linear()).cwiseAbs().maxCoeff(), kRotationTolerance)
        << s.transpose();
  }
}

// Horizontal distance of the wrist centre (axes 5/6 intersection) from the base axis.
double wristCentreRadius(const Eigen::Isometry3d& flange, const core::Ur5Parameters& p = {}) {
  const Eigen::Vector3d c = flange.translation() - p.d6 * flange.linear().col(2);
  return std::hypot(c.x(), c.y());
}

} // namespace

TEST(Ur5Kinematics, ZeroPoseFlangeMatchesTheDhTable) {
  const core::Ur5Parameters p;
  const Eigen::Isometry3d t = core::ur5Forward(JointVector::Zero(), p);
  // (a2 + a3, -(d4 + d6), d1 - d5): the arm stretched along -x, the flange facing -y.
  EXPECT_NEAR(t.translation().x(), -817.25, 1e-9);
  EXPECT_NEAR(t.translation().y(), -191.45, 1e-9);
  EXPECT_NEAR(t.translation().z(), -5.491, 1e-9);
  Eigen::Matrix3d r;
  r << 1, 0, 0, //
      0, 0, -1, //
      0, 1, 0;
  EXPECT_LE((t.linear() - r).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Ur5Kinematics, ClosedFormForwardMatchesDhFrames) {
  const core::Ur5Parameters p;
  const auto zero = core::ur5Frames(JointVector::Zero(), p);
  EXPECT_TRUE(zero[0].isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_LE((zero[1].translation() - Eigen::Vector3d(0, 0, p.d1)).norm(), 1e-12);
  EXPECT_LE((zero[3].translation() - Eigen::Vector3d(p.a2 + p.a3, 0, p.d1)).norm(), 1e-12);
  std::mt19937 rng(11);
  for (int k = 0; k < 500; ++k) {
    const JointVector q = randomJoints(rng);
    const Eigen::Isometry3d closed = core::ur5Forward(q, p);
    const Eigen::Isometry3d chain = core::ur5Frames(q, p)[6];
    EXPECT_LE((closed.translation() - chain.translation()).norm(), 1e-9);
    EXPECT_LE((closed.linear() - chain.linear()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Ur5Kinematics, InverseRoundTripsRandomJoints) {
  const core::Ur5Parameters p;
  std::mt19937 rng(20240607);
  for (int k = 0; k < 2500; ++k) {
    const JointVector q = randomJoints(rng);
    const Eigen::Isometry3d pose = core::ur5Forward(q, p);
    const std::vector<JointVector> solutions = core::ur5Inverse(pose, p);
    ASSERT_GE(solutions.size(), 1u) << q.transpose();
    EXPECT_LE(solutions.size(), 8u);
    EXPECT_LE(closestMod2Pi(solutions, q), kJointTolerance) << q.transpose();
    expectAllReproduce(solutions, pose, p);
    if (HasFailure())
      break;
  }
}

TEST(Ur5Kinematics, ReferenceSelectsTheSameTurnAndComesFirst) {
  const core::Ur5Parameters p;
  std::mt19937 rng(5);
  for (int k = 0; k < 500; ++k) {
    const JointVector q = randomJoints(rng);
    const std::vector<JointVector> solutions = core::ur5Inverse(core::ur5Forward(q, p), p, &q);
    ASSERT_FALSE(solutions.empty());
    // Not just modulo 2 pi: the reference's own turn of every joint.
    EXPECT_LE((solutions.front() - q).cwiseAbs().maxCoeff(), kJointTolerance) << q.transpose();
  }
}

TEST(Ur5Kinematics, TheElbowStaysOnItsSideOfTheFold) {
  // At +-pi the forearm folds onto the upper arm: the elbow's values lie within +-pi, so that
  // a move from one side to the other goes through the stretched arm. A reference a turn away
  // does not pull the elbow past the fold, as it pulls the other joints.
  const core::Ur5Parameters p;
  EXPECT_DOUBLE_EQ(p.lower[2], -kPi);
  EXPECT_DOUBLE_EQ(p.upper[2], kPi);
  std::mt19937 rng(11);
  for (int k = 0; k < 500; ++k) {
    const JointVector q = randomJoints(rng);
    JointVector reference = q;
    reference[2] += q[2] > 0.0 ? -2.0 * kPi : 2.0 * kPi;
    reference[0] += q[0] > 0.0 ? -2.0 * kPi : 2.0 * kPi;
    const std::vector<JointVector> solutions =
        core::ur5Inverse(core::ur5Forward(q, p), p, &reference);
    ASSERT_FALSE(solutions.empty());
    for (const JointVector& s : solutions)
      EXPECT_LE(std::abs(s[2]), kPi) << s.transpose();
    // Among them q's own configuration, the base a turn round and the elbow where it was.
    bool found = false;
    for (const JointVector& s : solutions)
      found |= jointDistanceMod2Pi(s, q) <= kJointTolerance &&
               std::abs(s[0] - reference[0]) <= kJointTolerance &&
               std::abs(s[2] - q[2]) <= kJointTolerance;
    EXPECT_TRUE(found) << q.transpose();
    if (HasFailure())
      break;
  }
  // What the old limits allowed, a turn of the elbow past the fold, meets the arm itself.
  EXPECT_TRUE(core::ur5SelfCollides(joints(0, -kPi / 2, kPi, -kPi / 2, -kPi / 2, 0), p));
}

TEST(Ur5Kinematics, GenericPoseHasEightSolutions) {
  const core::Ur5Parameters p;
  const JointVector q = joints(0.3, -1.2, 1.4, -0.9, 1.1, 0.5);
  const Eigen::Isometry3d pose = core::ur5Forward(q, p);
  const std::vector<JointVector> solutions = core::ur5Inverse(pose, p);
  ASSERT_EQ(solutions.size(), 8u);
  expectAllReproduce(solutions, pose, p);
  for (size_t i = 0; i < solutions.size(); ++i)
    for (size_t j = i + 1; j < solutions.size(); ++j)
      EXPECT_GT(jointDistanceMod2Pi(solutions[i], solutions[j]), 1e-3);
  // Without a reference the solutions are ordered by distance to 0.
  for (size_t i = 1; i < solutions.size(); ++i)
    EXPECT_LE(solutions[i - 1].norm(), solutions[i].norm());

  // Across the joint space: two shoulder, two wrist and two elbow branches, unless the elbow
  // of some branch cannot reach (about a quarter of uniformly drawn poses).
  std::mt19937 rng(3);
  int eight = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const size_t count = core::ur5Inverse(core::ur5Forward(randomJoints(rng), p), p).size();
    EXPECT_EQ(count % 2, 0u);
    eight += count == 8;
  }
  EXPECT_GT(eight, 0.7 * n);
}

TEST(Ur5Kinematics, BranchesAskedForAreThoseOfTheWholeSet) {
  // The pose search asks only for the branches it follows; each must be the one the whole set
  // holds, bit for bit, and its branch label must distinguish it from the others.
  const core::Ur5Parameters p;
  std::mt19937 rng(5);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Isometry3d pose = core::ur5Forward(randomJoints(rng), p);
    const core::Ur5Solutions all = core::ur5InverseSolutions(pose, p);
    uint8_t labels = 0;
    for (const core::Ur5Solution& s : all) {
      EXPECT_FALSE(labels & (1u << s.branch)) << "two solutions share branch " << int(s.branch);
      labels |= uint8_t(1u << s.branch);
      const core::Ur5Solutions one =
          core::ur5InverseSolutions(pose, p, nullptr, uint8_t(1u << s.branch));
      ASSERT_EQ(one.size(), 1u);
      EXPECT_EQ(one[0].branch, s.branch);
      EXPECT_TRUE(one[0].q == s.q);
    }
    // Asked for every branch but one, it is the only one missing.
    for (const core::Ur5Solution& s : all) {
      const core::Ur5Solutions rest =
          core::ur5InverseSolutions(pose, p, nullptr, uint8_t(~(1u << s.branch)));
      EXPECT_EQ(rest.size() + 1, all.size());
      for (const core::Ur5Solution& r : rest)
        EXPECT_NE(r.branch, s.branch);
    }
  }
}

TEST(Ur5Kinematics, WristSingularPosesGiveFiniteSolutions) {
  const core::Ur5Parameters p;
  for (const JointVector& q :
       {joints(0.4, -1.0, 1.2, -0.5, 0.0, 0.7), joints(-2.1, -2.3, 0.8, 1.9, kPi, -1.3)}) {
    const Eigen::Isometry3d pose = core::ur5Forward(q, p);
    const std::vector<JointVector> free = core::ur5Inverse(pose, p);
    ASSERT_FALSE(free.empty());
    expectAllReproduce(free, pose, p);
    // On the singular branches only q4 + q6 is fixed; without a reference q6 = 0.
    int singular = 0;
    for (const JointVector& s : free) {
      if (std::abs(std::sin(s[4])) < 1e-9) {
        ++singular;
        EXPECT_EQ(s[5], 0.0);
      }
    }
    EXPECT_GT(singular, 0);
    // With the configuration itself as reference, its q6 is kept and it is found exactly.
    const std::vector<JointVector> kept = core::ur5Inverse(pose, p, &q);
    ASSERT_FALSE(kept.empty());
    expectAllReproduce(kept, pose, p);
    EXPECT_LE((kept.front() - q).cwiseAbs().maxCoeff(), kJointTolerance);
  }
}

TEST(Ur5Kinematics, WristSingularPoseMovesQ6WhenZeroDoesNotReach) {
  // Here q6 = 0 would swing the end of the forearm out of the elbow's reach; the solution
  // keeps the nearest q6 that reaches, with the elbow stretched.
  const core::Ur5Parameters p;
  const JointVector q = joints(-2.4, 0.2, 0.35, -1.8, kPi, -2.5);
  const Eigen::Isometry3d pose = core::ur5Forward(q, p);
  const std::vector<JointVector> solutions = core::ur5Inverse(pose, p);
  ASSERT_FALSE(solutions.empty());
  expectAllReproduce(solutions, pose, p);
  for (const JointVector& s : solutions) {
    EXPECT_NE(s[5], 0.0);
    EXPECT_NEAR(std::cos(s[2]), 1.0, 1e-12);
  }
  const std::vector<JointVector> kept = core::ur5Inverse(pose, p, &q);
  ASSERT_FALSE(kept.empty());
  EXPECT_LE((kept.front() - q).cwiseAbs().maxCoeff(), kJointTolerance);
}

TEST(Ur5Kinematics, NearSingularPosesStillSolve) {
  // Within 1e-15..1e-3 rad of the wrist and elbow singularities, and of both at once.
  const core::Ur5Parameters p;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> exponent(-15.0, -3.0);
  std::bernoulli_distribution coin;
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    JointVector q = randomJoints(rng);
    const double eps = std::pow(10.0, exponent(rng)) * (coin(rng) ? 1.0 : -1.0);
    if (k % 3 != 1)
      q[4] = (coin(rng) ? 0.0 : kPi) + eps;
    if (k % 3 != 0)
      q[2] = (coin(rng) ? 0.0 : kPi) + eps;
    const Eigen::Isometry3d pose = core::ur5Forward(q, p);
    const std::vector<JointVector> solutions = core::ur5Inverse(pose, p, &q);
    ASSERT_FALSE(solutions.empty()) << q.transpose();
    expectAllReproduce(solutions, pose, p);
    worst = std::max(worst, (solutions.front() - q).cwiseAbs().maxCoeff());
  }
  // Near a singularity the pose pins the joints down loosely (near the wrist one, a 1e-2 trade
  // of q4 against q6 turns the flange by |sin q5| 1e-2), so only closeness is asked for.
  EXPECT_LE(worst, 0.05);
}

TEST(Ur5Kinematics, ShoulderSingularPoseGivesFiniteSolutions) {
  const core::Ur5Parameters p;
  // Put the wrist centre, projected along the shoulder axis into the arm plane, on the base
  // axis: its radial coordinate a2 cos q2 + a3 cos(q2 + q3) + d5 sin(q2 + q3 + q4) is zero.
  // (The wrist centre itself sits d4 off that plane, so it can never be on the base axis.)
  const double q2 = -1.9, q234 = 0.5;
  const double q23 = std::acos(-(p.a2 * std::cos(q2) + p.d5 * std::sin(q234)) / p.a3);
  const JointVector q = joints(0.8, q2, q23 - q2, q234 - q23, 1.3, -0.6);
  const Eigen::Isometry3d pose = core::ur5Forward(q, p);
  ASSERT_NEAR(wristCentreRadius(pose, p), p.d4, 1e-9); // the premise: the q1 branches meet
  const std::vector<JointVector> solutions = core::ur5Inverse(pose, p);
  ASSERT_FALSE(solutions.empty());
  expectAllReproduce(solutions, pose, p);
  EXPECT_LE(closestMod2Pi(solutions, q), kJointTolerance);
  EXPECT_LE(solutions.size(), 4u); // the two q1 branches are one
  const std::vector<JointVector> kept = core::ur5Inverse(pose, p, &q);
  ASSERT_FALSE(kept.empty());
  EXPECT_LE((kept.front() - q).cwiseAbs().maxCoeff(), kJointTolerance);
}

TEST(Ur5Kinematics, StretchedElbowGivesFiniteSolutions) {
  const core::Ur5Parameters p;
  for (const JointVector& q :
       {joints(0.2, -0.7, 0.0, 0.3, 1.0, -0.4), joints(1.5, -kPi / 2, 0.0, -kPi / 2, 0.0, 0.0)}) {
    const Eigen::Isometry3d pose = core::ur5Forward(q, p);
    const std::vector<JointVector> solutions = core::ur5Inverse(pose, p);
    ASSERT_FALSE(solutions.empty());
    expectAllReproduce(solutions, pose, p);
    EXPECT_LE(closestMod2Pi(solutions, q), kJointTolerance);
    // The two elbow branches coincide and come out once, not as +-1e-8 twins.
    for (size_t i = 0; i < solutions.size(); ++i)
      for (size_t j = i + 1; j < solutions.size(); ++j)
        EXPECT_GT(jointDistanceMod2Pi(solutions[i], solutions[j]), 1e-6);
  }
  // The zero pose is singular at the elbow and the wrist at once; it is the nearest to 0.
  const Eigen::Isometry3d zero = core::ur5Forward(JointVector::Zero(), p);
  const std::vector<JointVector> solutions = core::ur5Inverse(zero, p);
  ASSERT_FALSE(solutions.empty());
  expectAllReproduce(solutions, zero, p);
  EXPECT_LE(solutions.front().cwiseAbs().maxCoeff(), kJointTolerance);
}

TEST(Ur5Kinematics, UnreachablePosesHaveNoSolution) {
  const core::Ur5Parameters p;
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 2000.0, 0.0, 0.0;
  EXPECT_TRUE(core::ur5Inverse(far, p).empty());
  far.translation() << 0.0, -1200.0, 900.0;
  EXPECT_TRUE(core::ur5Inverse(far, p).empty());

  // Flange pointing down with the wrist centre on the base axis, and then 1 mm inside the
  // radius-d4 cylinder around it: the wrist centre keeps d4 from the base axis.
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();
  down.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  down.translation() << 0.0, 0.0, 400.0;
  EXPECT_TRUE(core::ur5Inverse(down, p).empty());
  down.translation() << p.d4 - 1.0, 0.0, 400.0;
  EXPECT_TRUE(core::ur5Inverse(down, p).empty());
  down.translation() << p.d4 + 1.0, 0.0, 400.0;
  EXPECT_FALSE(core::ur5Inverse(down, p).empty());

  Eigen::Isometry3d broken = core::ur5Forward(JointVector::Zero(), p);
  broken.translation().x() = NAN;
  EXPECT_TRUE(core::ur5Inverse(broken, p).empty());
}

TEST(Ur5Kinematics, JointLimitsKeepOnlyTheTurnsInside) {
  core::Ur5Parameters narrow;
  narrow.lower = JointVector::Constant(-kPi);
  narrow.upper = JointVector::Constant(kPi);
  narrow.lower[1] = -kPi; // shoulder lifted: upper arm above the shoulder
  narrow.upper[1] = 0.0;
  const core::Ur5Parameters wide;
  std::mt19937 rng(8);
  for (int k = 0; k < 300; ++k) {
    const JointVector q = randomJoints(rng, kPi);
    const Eigen::Isometry3d pose = core::ur5Forward(q, wide);
    const std::vector<JointVector> all = core::ur5Inverse(pose, wide);
    const std::vector<JointVector> inside = core::ur5Inverse(pose, narrow);
    expectAllReproduce(inside, pose, narrow);
    // Exactly the wide solutions with a 2 pi turn of every joint inside the narrow limits.
    size_t expected = 0;
    for (const JointVector& s : all) {
      JointVector w;
      for (int i = 0; i < 6; ++i)
        w[i] = std::remainder(s[i], 2.0 * kPi);
      if (core::withinLimits(w, narrow)) {
        ++expected;
        EXPECT_LE(closestMod2Pi(inside, w), 1e-9);
      }
    }
    EXPECT_EQ(inside.size(), expected);
  }
  JointVector edge = JointVector::Constant(2.0 * kPi);
  edge[2] = kPi; // the elbow's limit
  EXPECT_TRUE(core::withinLimits(edge, wide));
  EXPECT_FALSE(core::withinLimits(edge + JointVector::Constant(1e-9), wide));
  edge[2] = kPi + 1e-9;
  edge[0] = 0.0;
  EXPECT_FALSE(core::withinLimits(edge, wide));
  EXPECT_FALSE(core::withinLimits(joints(0, 0.5, 0, 0, 0, 0), narrow));
}

TEST(Ur5Kinematics, CapsulesFollowTheFrames) {
  const core::Ur5Parameters p;
  const JointVector q = joints(0.3, -1.2, 1.4, -0.9, 1.1, 0.5);
  const auto frames = core::ur5Frames(q, p);
  const auto caps = core::ur5Capsules(q, p);
  EXPECT_LE(caps[0].a.norm(), 1e-12);
  EXPECT_LE((caps[0].b - frames[1].translation()).norm(), 1e-9);
  EXPECT_LE((caps[6].b - core::ur5Forward(q, p).translation()).norm(), 1e-9);
  // Consecutive capsules meet, except where the forearm steps in from the upper arm's offset.
  for (int i = 0; i + 1 < core::kUr5CapsuleCount; ++i) {
    if (i != 2) {
      EXPECT_LE((caps[i].b - caps[i + 1].a).norm(), 1e-9) << i;
    }
  }
  EXPECT_NEAR((caps[2].b - caps[3].a).norm(), p.shoulderOffset - p.forearmOffset, 1e-9);
  EXPECT_NEAR((caps[2].b - caps[2].a).norm(), std::abs(p.a2), 1e-9);
  EXPECT_NEAR((caps[3].b - caps[3].a).norm(), std::abs(p.a3), 1e-9);
}

TEST(Ur5Kinematics, ClosedFormCapsulesAndSolutionTrigMatchTheDhChain) {
  const core::Ur5Parameters p;
  std::mt19937 rng(11);
  for (int n = 0; n < 500; ++n) {
    const JointVector q = randomJoints(rng);
    const auto dh = core::ur5Capsules(q, p);
    const auto closed = core::ur5Capsules(core::ur5Trig(q), p);
    for (int i = 0; i < core::kUr5CapsuleCount; ++i) {
      ASSERT_LE((dh[i].a - closed[i].a).norm(), 1e-9) << n << " " << i;
      ASSERT_LE((dh[i].b - closed[i].b).norm(), 1e-9) << n << " " << i;
      ASSERT_EQ(dh[i].radius, closed[i].radius);
    }
    // Each solution's sines and cosines are those of its joints.
    const auto solutions = core::ur5InverseSolutions(core::ur5Forward(q, p), p);
    const auto plain = core::ur5Inverse(core::ur5Forward(q, p), p);
    ASSERT_EQ(solutions.size(), plain.size());
    for (size_t k = 0; k < solutions.size(); ++k) {
      ASSERT_EQ(solutions[k].q, plain[k]);
      const core::JointTrig t = core::ur5Trig(solutions[k].q), &u = solutions[k].trig;
      const double pairs[][2] = {{t.c1, u.c1},   {t.s1, u.s1},     {t.c5, u.c5},
                                 {t.s5, u.s5},   {t.c6, u.c6},     {t.s6, u.s6},
                                 {t.c2, u.c2},   {t.s2, u.s2},     {t.c23, u.c23},
                                 {t.s23, u.s23}, {t.c234, u.c234}, {t.s234, u.s234}};
      for (const auto& pair : pairs)
        ASSERT_NEAR(pair[0], pair[1], 1e-12);
    }
  }
}

TEST(Ur5Kinematics, SelfCollisionSparesWorkingPosesAndCatchesFolds) {
  const core::Ur5Parameters p;
  EXPECT_FALSE(core::ur5SelfCollides(JointVector::Zero(), p));
  // Elbow up: upper arm raised, forearm level, tool pointing down; and two variations.
  EXPECT_FALSE(core::ur5SelfCollides(joints(0, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0), p));
  EXPECT_FALSE(core::ur5SelfCollides(joints(0.5, -1.2, 1.6, -1.9, -1.57, 0.3), p));
  EXPECT_FALSE(core::ur5SelfCollides(joints(0, -2.0, 2.0, -1.57, -1.57, 0), p));
  EXPECT_FALSE(core::ur5SelfCollides(joints(0, -kPi / 2, 0, -kPi / 2, 0, 0), p)); // upright

  // Forearm folded back down onto the shoulder and base, either way round.
  EXPECT_TRUE(core::ur5SelfCollides(joints(0, -kPi / 2, 3.0, 0, 0, 0), p));
  EXPECT_TRUE(core::ur5SelfCollides(joints(0, -kPi / 2, -3.0, 0, 0, 0), p));
  // Wrist 2 turned back along the forearm (a3 < 0, so the elbow lies along +x3 and
  // q2 + q3 + q4 = q2 + q3 + pi/2 aims z4 there) and the flange folded onto it (q5 = pi).
  EXPECT_TRUE(core::ur5SelfCollides(joints(0, -kPi / 2, kPi / 2, kPi / 2, kPi, 0), p));
}

TEST(Ur5Kinematics, MechanicallySeparatedPairsNeverFire) {
  // The header's claim: base/upper arm, forearm/wrist 2 and wrist 1/wrist 3 are kept apart by
  // fixed offsets larger than their radii, whatever the joints.
  const core::Ur5Parameters p;
  std::mt19937 rng(13);
  for (int k = 0; k < 2000; ++k) {
    const auto caps = core::ur5Capsules(randomJoints(rng), p);
    for (const auto& [i, j] : {std::pair{0, 2}, std::pair{3, 5}, std::pair{4, 6}}) {
      const double d = core::segmentSegmentDistance(caps[i].a, caps[i].b, caps[j].a, caps[j].b);
      EXPECT_GT(d, caps[i].radius + caps[j].radius) << i << ' ' << j;
    }
  }
}

TEST(Ur5Kinematics, SegmentSegmentDistance) {
  using V = Eigen::Vector3d;
  const auto dist = [](V p0, V p1, V q0, V q1) {
    const double d = core::segmentSegmentDistance(p0, p1, q0, q1);
    // Symmetric in the segments and in each segment's direction.
    EXPECT_NEAR(core::segmentSegmentDistance(q0, q1, p0, p1), d, 1e-12);
    EXPECT_NEAR(core::segmentSegmentDistance(p1, p0, q1, q0), d, 1e-12);
    return d;
  };
  // Parallel, overlapping in x: the line distance 3.
  EXPECT_NEAR(dist(V(0, 0, 0), V(10, 0, 0), V(2, 3, 0), V(8, 3, 0)), 3.0, 1e-12);
  // Parallel, not overlapping: end (10, 0, 0) to end (13, 4, 0) is 5.
  EXPECT_NEAR(dist(V(0, 0, 0), V(10, 0, 0), V(13, 4, 0), V(20, 4, 0)), 5.0, 1e-12);
  // Collinear and antiparallel, overlapping: 0; collinear with a gap of 2.
  EXPECT_NEAR(dist(V(0, 0, 0), V(10, 0, 0), V(12, 0, 0), V(5, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(dist(V(0, 0, 0), V(10, 0, 0), V(12, 0, 0), V(15, 0, 0)), 2.0, 1e-12);
  // Crossing at the origin.
  EXPECT_NEAR(dist(V(-1, 0, 0), V(1, 0, 0), V(0, -1, 0), V(0, 1, 0)), 0.0, 1e-12);
  // Skew, closest points inside both: the common perpendicular, length 2.
  EXPECT_NEAR(dist(V(-1, 0, 0), V(1, 0, 0), V(0, -1, 2), V(0, 1, 2)), 2.0, 1e-12);
  // Skew, clamped at an end of the first: (1, 0, 0) to (2, 0, 1) is sqrt 2.
  EXPECT_NEAR(dist(V(0, 0, 0), V(1, 0, 0), V(2, -1, 1), V(2, 1, 1)), std::sqrt(2.0), 1e-12);
  // Skew, clamped at ends of both: (1, 0, 0) to (2, 1, 1) is sqrt 3.
  EXPECT_NEAR(dist(V(0, 0, 0), V(1, 0, 0), V(2, 1, 1), V(2, 5, 1)), std::sqrt(3.0), 1e-12);
  // Skew, general: x axis segment and the segment (0, 1, 1)-(1, 2, 1) along (1, 1, 0) at
  // height 1; the lines' common perpendicular hits outside, the ends give (0,0,0)-(0,1,1).
  EXPECT_NEAR(dist(V(0, 0, 0), V(4, 0, 0), V(0, 1, 1), V(1, 2, 1)), std::sqrt(2.0), 1e-12);
  // Point to segment and point to point.
  EXPECT_NEAR(dist(V(5, 2, 0), V(5, 2, 0), V(0, 0, 0), V(10, 0, 0)), 2.0, 1e-12);
  EXPECT_NEAR(dist(V(1, 2, 3), V(1, 2, 3), V(4, 6, 3), V(4, 6, 3)), 5.0, 1e-12);
}
