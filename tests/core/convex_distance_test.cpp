// GJK distances and the print head's distances against brute force on sampled solids.
#include "accrete/core/convex_distance.h"
#include "accrete/core/print_head.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace accrete;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Points filling a solid of revolution about `axis` from `base`: rings every `step` of radius
// radiusAt(z) for z in [0, height], discs included.
template <class Radius>
std::vector<Eigen::Vector3d> revolved(const Eigen::Vector3d& base, const Eigen::Vector3d& axis,
                                      double height, const Radius& radiusAt, double step) {
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  std::vector<Eigen::Vector3d> out;
  for (double z = 0.0; z <= height + 1e-9; z += step) {
    const double R = radiusAt(z);
    for (double r = 0.0; r <= R + 1e-9; r += step) {
      const int around = std::max(1, int(std::ceil(2.0 * kPi * r / step)));
      for (int k = 0; k < around; ++k) {
        const double a = 2.0 * kPi * k / around;
        out.push_back(base + z * axis + r * (std::cos(a) * u + std::sin(a) * v));
      }
    }
  }
  return out;
}

double bruteDistance(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : a)
    for (const Eigen::Vector3d& q : b)
      best = std::min(best, (p - q).norm());
  return best;
}

std::vector<Eigen::Vector3d> segmentPoints(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           int n = 400) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i <= n; ++i)
    out.push_back(a + (b - a) * (double(i) / n));
  return out;
}

} // namespace

TEST(ConvexDistance, PointsAndSegmentsAreExact) {
  const core::ConvexPoint p{{0, 0, 3}};
  const core::ConvexSegment s{{-1, 0, 0}, {1, 0, 0}};
  EXPECT_NEAR(core::convexDistance(p, s), 3.0, 1e-9);
  const core::ConvexSegment crossing{{0, -1, 0.5}, {0, 1, 0.5}};
  EXPECT_NEAR(core::convexDistance(s, crossing), 0.5, 1e-9);
  const core::ConvexSegment through{{0, -1, -1}, {0, 1, 1}};
  EXPECT_NEAR(core::convexDistance(s, through), 0.0, 1e-9);
  // Parallel segments, overlapping along their length.
  const core::ConvexSegment parallel{{0.5, 2, 0}, {3, 2, 0}};
  EXPECT_NEAR(core::convexDistance(s, parallel), 2.0, 1e-9);
}

TEST(ConvexDistance, TwoCylindersApartAreNeverSaidToMeet) {
  // A print head's body tilted down past a plate's adapter, 14.7 mm apart: the search creeps to
  // the nearest points between the two rims and ends on a flat tetrahedron, which once read as
  // the origin inside (distance 0).
  const core::ConvexCylinder body{{12.10134, 6.6143800000000006, 23.294608},
                                  {0.36553, 0.79681, -0.481124},
                                  112.0,
                                  14.142135623730951};
  const core::ConvexCylinder adapter{
      {-10.249999999999995, -1.4159680372660688e-16, -60.0}, {0, 0, 1}, 58.0, 8.7653484438021696};
  const double exact = core::convexDistance(body, adapter);
  EXPECT_NEAR(exact, 14.7466, 1e-3);
  EXPECT_GT(core::convexDistance(body, adapter, 1e-6, 1e-6), 1e-6);
  EXPECT_NEAR(core::convexDistance(adapter, body), exact, 1e-6);
}

TEST(ConvexDistance, BoxesPrismsConesAndCylindersAgreeWithSampling) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const core::ConvexPrism prism{{{-4, -3}, {5, -3}, {6, 2}, {-4, 4}}, -2.0, 0.0};
  // The exact distance from a point to the (right) prism: across to its outline, along to its
  // faces.
  auto toPrism = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q = p.head<2>();
    bool inside = true;
    double edge = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < prism.outline.size(); ++i) {
      const Eigen::Vector2d& a = prism.outline[i];
      const Eigen::Vector2d& b = prism.outline[(i + 1) % prism.outline.size()];
      inside &= (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x() >= 0.0;
      const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      edge = std::min(edge, (a + t * (b - a) - q).norm());
    }
    const double dz = std::max({0.0, prism.zMin - p.z(), p.z() - prism.zMax});
    return inside ? dz : std::hypot(edge, dz);
  };
  auto bruteToPrism = [&](const std::vector<Eigen::Vector3d>& points) {
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : points)
      best = std::min(best, toPrism(p));
    return best;
  };
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(random), u(random), u(random)).normalized();
    const Eigen::Vector3d base(6.0 * u(random), 6.0 * u(random), 2.0 + 3.0 * std::abs(u(random)));
    const core::ConvexCone cone{base, axis, 5.0, 0.5, 2.0};
    const core::ConvexCylinder cylinder{base, axis, 4.0, 1.5};
    const auto conePoints = revolved(
        base, axis, 5.0, [](double z) { return 0.5 + 1.5 * z / 5.0; }, 0.1);
    const auto cylinderPoints = revolved(
        base, axis, 4.0, [](double) { return 1.5; }, 0.1);
    // Sampling is off the true distance by at most about the sample spacing.
    const double coneDistance = core::convexDistance(cone, prism);
    const double cylinderDistance = core::convexDistance(cylinder, prism);
    EXPECT_NEAR(coneDistance, bruteToPrism(conePoints), 0.06) << trial;
    EXPECT_NEAR(cylinderDistance, bruteToPrism(cylinderPoints), 0.06) << trial;
    // With thresholds the answer stays on the right side of them.
    EXPECT_EQ(core::convexDistance(cone, prism, coneDistance - 0.01, coneDistance - 0.01) <
                  coneDistance - 0.01,
              false);
    EXPECT_LT(core::convexDistance(cone, prism, coneDistance + 0.01, coneDistance + 0.01),
              coneDistance + 0.01);
  }
  // Overlapping solids are 0 apart.
  const core::ConvexCylinder into{{0, 0, -1}, {0, 0, 1}, 3.0, 1.0};
  EXPECT_EQ(core::convexDistance(into, prism), 0.0);
}

TEST(PrintHead, DistanceIsTheDistanceToItsSampledSolid) {
  core::NozzleModel nozzle;
  const core::PrintHead head = core::PrintHead::of(nozzle, 1.0);
  EXPECT_NEAR(head.coneHalfAngleDeg(), 30.0, 1e-9);
  EXPECT_NEAR(head.blockRadius, 10.0 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(head.tipZone, 1.0);
  const Eigen::Vector3d tip(1, 2, 3), axis = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  for (double from : {0.0, head.tipZone}) {
    const core::PrintHead::Pose pose{tip, axis, from};
    const double L = head.coneLength;
    auto points = revolved(
        tip + from * axis, axis, L - from, [&](double z) { return (z + from) * head.coneSlope; },
        0.05);
    // Only the lower 10 mm of the body: the points below are all near it.
    const auto body = revolved(
        tip + L * axis, axis, 10.0, [&](double) { return head.blockRadius; }, 0.25);
    points.insert(points.end(), body.begin(), body.end());
    std::mt19937 random(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 60; ++trial) {
      const Eigen::Vector3d p =
          tip + Eigen::Vector3d(12 * u(random), 12 * u(random), 4 * u(random));
      const double brute = bruteDistance({p}, points);
      EXPECT_NEAR(head.distance(p, pose), brute, 0.2) << trial << " from " << from;
      // A box around p: its bound never exceeds the distance of the points in it.
      const Eigen::Vector3d half(0.3, 0.2, 0.4);
      EXPECT_LE(head.distance(p, half, half.norm(), pose), head.distance(p, pose) + 1e-9);
      for (const Eigen::Vector3d& corner :
           {Eigen::Vector3d(p + half), Eigen::Vector3d(p - half),
            Eigen::Vector3d(p.x() + half.x(), p.y() - half.y(), p.z() + half.z())})
        EXPECT_LE(head.distance(p, half, half.norm(), pose), head.distance(corner, pose) + 1e-9);
      // A segment's distance is its nearest point's.
      const Eigen::Vector3d q = p + Eigen::Vector3d(u(random), u(random), u(random));
      double nearest = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& s : segmentPoints(p, q))
        nearest = std::min(nearest, head.distance(s, pose));
      EXPECT_NEAR(head.distance(core::ConvexSegment{p, q}, pose), nearest, 0.01) << trial;
    }
  }
  // The tip zone: a point just above the tip is in the head, but not in its part above the zone.
  const core::PrintHead::Pose whole{tip, axis, 0.0}, above{tip, axis, head.tipZone};
  EXPECT_EQ(head.distance(tip + 0.5 * axis, whole), 0.0);
  EXPECT_NEAR(head.distance(tip + 0.5 * axis, above), 0.5, 1e-9);
}
