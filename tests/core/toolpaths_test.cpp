#include "accrete/core/decomposition.h"
#include "accrete/core/geometry.h"
#include "accrete/core/head_turn.h"
#include "accrete/core/peeling_field.h"
#include "accrete/core/platform.h"
#include "accrete/core/print_head.h"
#include "accrete/core/robot_poses.h"
#include "accrete/core/toolpaths.h"
#include "accrete/core/triangle_bins.h"
#include "accrete/core/voxelization.h"
#include "accrete/core/working_surfaces.h"
#include "shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

using namespace accrete;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The largest and the mean difference between a field and the analytic one at the vertices.
std::pair<double, double> fieldError(const core::TriangleMesh& m, const std::vector<double>& f,
                                     const std::function<double(const Eigen::Vector3d&)>& exact) {
  double largest = 0.0, sum = 0.0;
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    const double e = std::abs(f[v] - exact(m.vertices[v]));
    largest = std::max(largest, e);
    sum += e;
  }
  return {largest, sum / double(m.vertices.size())};
}

// Per sample of a path: the distance to the nearest point of the path more than `skip` mm away
// along it (the neighbouring pass).
std::vector<double> passSpacing(const std::vector<Eigen::Vector3d>& path, double skip) {
  std::vector<double> along(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i)
    along[i] = along[i - 1] + (path[i] - path[i - 1]).norm();
  std::vector<double> out;
  for (size_t i = 0; i < path.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < path.size(); ++j)
      if (std::abs(along[j] - along[i]) > skip)
        best = std::min(best, (path[j] - path[i]).norm());
    if (std::isfinite(best))
      out.push_back(best);
  }
  std::sort(out.begin(), out.end());
  return out;
}

double quantile(const std::vector<double>& sorted, double q) {
  return sorted[std::min(sorted.size() - 1, size_t(q * double(sorted.size())))];
}

} // namespace

TEST(Geodesic, DiskDistancesFromTheRimAreTheRadiusLeft) {
  const core::TriangleMesh disk = test::makeDisk(10.0, 40, 160);
  const auto exact = [](const Eigen::Vector3d& p) { return 10.0 - p.head<2>().norm(); };
  const auto [largest, mean] =
      fieldError(disk, core::distancesFromBoundary(disk, 1.0, core::GeodesicMethod::Exact), exact);
  // The mesh's rim is a 160-gon: its distances differ from the circle's by its sagitta.
  EXPECT_LT(largest, 0.03);
  EXPECT_LT(mean, 0.01);
  const auto [heatLargest, heatMean] =
      fieldError(disk, core::distancesFromBoundary(disk, 1.0, core::GeodesicMethod::Heat), exact);
  RecordProperty("heat_max_error_mm", std::to_string(heatLargest));
  RecordProperty("heat_mean_error_mm", std::to_string(heatMean));
  EXPECT_LT(heatLargest, 0.5); // the heat method's error, measured here (smoothing near the rim)
  EXPECT_LT(heatMean, 0.2);
}

TEST(Geodesic, HemisphereDistancesFromTheEquatorFollowTheMeridians) {
  const double radius = 10.0;
  const core::TriangleMesh cap = test::makeSphericalCap(radius, 0.5 * kPi, 40, 160);
  const auto exact = [&](const Eigen::Vector3d& p) {
    return radius * std::asin(std::clamp(p.z() / radius, -1.0, 1.0)); // latitude x radius
  };
  const auto [largest, mean] =
      fieldError(cap, core::distancesFromBoundary(cap, 1.0, core::GeodesicMethod::Exact), exact);
  // Polyhedral distances are shorter than the sphere's by the chords' deficit.
  EXPECT_LT(largest, 0.01 * radius);
  EXPECT_LT(mean, 0.005 * radius);
  const auto [heatLargest, heatMean] =
      fieldError(cap, core::distancesFromBoundary(cap, 1.0, core::GeodesicMethod::Heat), exact);
  RecordProperty("heat_max_error_mm", std::to_string(heatLargest));
  EXPECT_LT(heatLargest, 0.06 * radius);
  EXPECT_LT(heatMean, 0.03 * radius);
}

TEST(IsoContours, CirclesOnADiskTurnWithTheDeeperSideOnTheirLeft) {
  const core::TriangleMesh disk = test::makeDisk(10.0, 40, 160);
  std::vector<double> f;
  for (const Eigen::Vector3d& p : disk.vertices)
    f.push_back(10.0 - p.head<2>().norm());
  const std::vector<core::Contour> c = core::isoContours(disk, f, 3.0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_TRUE(c[0].closed);
  EXPECT_NEAR(c[0].length(), 2.0 * kPi * 7.0, 0.05);
  // Counter-clockwise seen from above: the centre (deeper) is on the left.
  const Eigen::Vector3d a = c[0].points[0], b = c[0].points[1];
  EXPECT_GT((b - a).cross(-a).z(), 0.0);
}

struct SurfaceCase {
  const char* name;
  core::TriangleMesh mesh;
};

class Spirals : public ::testing::TestWithParam<int> {};

TEST_P(Spirals, OneContinuousPathAWidthBetweenPassesCoveringTheSurface) {
  const double width = 1.0;
  const SurfaceCase cases[] = {
      {"disk", test::makeDisk(10.0, 40, 160)},
      {"annulus", test::makeAnnulus(4.0, 12.0, 32, 200)},
      {"cap", test::makeSphericalCap(15.0, kPi / 3.0, 48, 160)},
  };
  const SurfaceCase& s = cases[GetParam()];
  const std::vector<double> d =
      core::distancesFromBoundary(s.mesh, width, core::GeodesicMethod::Exact);
  const auto paths = core::connectedSpirals(s.mesh, d, width, s.mesh.vertices.back());
  ASSERT_EQ(paths.size(), 1u) << s.name;
  const std::vector<Eigen::Vector3d> path = core::resample(paths[0], 0.25);
  // Consecutive points are close: the path never jumps.
  for (size_t i = 1; i < path.size(); ++i)
    ASSERT_LT((path[i] - path[i - 1]).norm(), 0.3) << s.name << " at " << i;
  // Neighbouring passes are a width apart (bridges between passes are a width long too).
  const std::vector<double> spacing = passSpacing(path, 2.5 * width);
  EXPECT_NEAR(quantile(spacing, 0.5), width, 0.1 * width) << s.name;
  EXPECT_GT(quantile(spacing, 0.03), 0.7 * width) << s.name; // no overlapping passes
  EXPECT_LT(quantile(spacing, 0.97), 1.3 * width) << s.name; // no wide gaps
  int64_t samples = 0;
  const double covered = core::coverage(s.mesh, paths, 0.51 * width, 200000, &samples);
  RecordProperty("coverage", std::to_string(covered));
  EXPECT_GT(samples, 1000);
  EXPECT_GE(covered, 0.95) << s.name;
}

INSTANTIATE_TEST_SUITE_P(Surfaces, Spirals, ::testing::Values(0, 1, 2), [](const auto& info) {
  return std::string(info.param == 0 ? "disk" : info.param == 1 ? "annulus" : "cap");
});

TEST(Spirals, ASliverGetsOnePassAlongItAndNothingGivesNothing) {
  EXPECT_TRUE(core::connectedSpirals({}, {}, 1.0, Eigen::Vector3d::Zero()).empty());
  // A strip one triangle wide, 10 x 0.6 mm: every vertex is on its boundary, so its distance
  // field is zero and it has no contour; it is printed by one pass along its middle.
  core::TriangleMesh strip;
  for (int i = 0; i <= 20; ++i) {
    strip.vertices.emplace_back(0.5 * i, 0.0, 0.0);
    strip.vertices.emplace_back(0.5 * i, 0.6, 0.0);
  }
  for (int32_t i = 0; i < 20; ++i) {
    strip.triangles.push_back({2 * i, 2 * i + 2, 2 * i + 3});
    strip.triangles.push_back({2 * i, 2 * i + 3, 2 * i + 1});
  }
  const std::vector<double> d =
      core::distancesFromBoundary(strip, 1.0, core::GeodesicMethod::Exact);
  for (double x : d)
    EXPECT_NEAR(x, 0.0, 1e-12);
  const auto paths = core::connectedSpirals(strip, d, 1.0, Eigen::Vector3d(10, 0.3, 0));
  ASSERT_EQ(paths.size(), 1u);
  double length = 0.0;
  for (size_t i = 1; i < paths[0].size(); ++i)
    length += (paths[0][i] - paths[0][i - 1]).norm();
  EXPECT_GT(length, 9.0);
  EXPECT_LT(length, 11.0);              // along the strip, not back and forth
  EXPECT_GT(paths[0].front().x(), 9.0); // from the end nearest to the head
  for (const Eigen::Vector3d& p : paths[0])
    EXPECT_NEAR(p.y(), 0.3, 0.15);
  int64_t samples = 0;
  EXPECT_GE(core::coverage(strip, paths, 0.51, 10000, &samples), 0.95);
}

TEST(Spirals, ARegionTooSmallForAPassGetsABeadAsLongAsItsAreaIsWide) {
  // A patch 0.4 x 0.15 mm (0.06 mm^2, under a quarter of a 1 mm bead's square), tilted: no
  // contour, no sliver pass; what is printed over it rests on it, so it gets one short bead
  // through its middle along its length, depositing its own area's worth.
  auto patch = [](double a, double b) {
    core::TriangleMesh m;
    const Eigen::Vector3d along = Eigen::Vector3d(1, 0, 1).normalized(), across(0, 1, 0);
    const Eigen::Vector3d o(5, 2, 3);
    for (int i = 0; i <= 2; ++i)
      for (int j = 0; j <= 1; ++j)
        m.vertices.push_back(o + along * (0.5 * a * i) + across * (b * j));
    for (int32_t i = 0; i < 2; ++i) {
      m.triangles.push_back({2 * i, 2 * i + 2, 2 * i + 3});
      m.triangles.push_back({2 * i, 2 * i + 3, 2 * i + 1});
    }
    return m;
  };
  const core::TriangleMesh small = patch(0.4, 0.15);
  const auto d = core::distancesFromBoundary(small, 1.0, core::GeodesicMethod::Exact);
  const auto paths = core::connectedSpirals(small, d, 1.0, Eigen::Vector3d::Zero());
  ASSERT_EQ(paths.size(), 1u);
  ASSERT_EQ(paths[0].size(), 2u);
  EXPECT_NEAR((paths[0][1] - paths[0][0]).norm(), 0.06, 1e-9); // area / width
  const Eigen::Vector3d middle = 0.5 * (paths[0][0] + paths[0][1]);
  const Eigen::Vector3d centre = Eigen::Vector3d(5, 2, 3) +
                                 Eigen::Vector3d(1, 0, 1).normalized() * 0.2 +
                                 Eigen::Vector3d(0, 0.075, 0);
  EXPECT_LT((middle - centre).norm(), 1e-9);
  // Along the patch's length, not across it.
  EXPECT_NEAR(
      std::abs((paths[0][1] - paths[0][0]).normalized().dot(Eigen::Vector3d(1, 0, 1).normalized())),
      1.0, 1e-9);
  // A speck (0.01 mm^2, a bead a hundredth of a width long) is left as it is.
  const core::TriangleMesh speck = patch(0.1, 0.1);
  EXPECT_TRUE(core::connectedSpirals(
                  speck, core::distancesFromBoundary(speck, 1.0, core::GeodesicMethod::Exact), 1.0,
                  Eigen::Vector3d::Zero())
                  .empty());
}

TEST(Resample, KeepsTheEndsAndEvenSpacing) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {3, 0, 0}, {3, 4, 0}};
  const auto r = core::resample(line, 1.0);
  ASSERT_EQ(r.size(), 8u);
  EXPECT_EQ(r.front(), line.front());
  EXPECT_EQ(r.back(), line.back());
  for (size_t i = 1; i < r.size(); ++i)
    EXPECT_LE((r[i] - r[i - 1]).norm(), 1.0 + 1e-12);
}

TEST(Resample, KeepsCornersTheChordsWouldCut) {
  // A zigzag 0.4 mm high with corners every 0.75 mm: samples every 1 mm alone would cut them.
  std::vector<Eigen::Vector3d> zigzag;
  std::vector<double> values;
  for (int i = 0; i <= 16; ++i) {
    zigzag.emplace_back(0.75 * i, i % 2 ? 0.4 : 0.0, 0.0);
    values.push_back(double(i));
  }
  auto missed = [&](const std::vector<Eigen::Vector3d>& r) { // the farthest corner from r
    double far = 0.0;
    for (const Eigen::Vector3d& p : zigzag) {
      double d = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i + 1 < r.size(); ++i)
        d = std::min(d, std::sqrt(core::squaredDistanceToSegment(p, r[i], r[i + 1])));
      far = std::max(far, d);
    }
    return far;
  };
  EXPECT_GT(missed(core::resample(zigzag, 1.0)), 0.1);
  std::vector<double> carried = values;
  const auto r = core::resample(zigzag, 1.0, &carried, 0.05);
  EXPECT_LE(missed(r), 0.05 + 1e-12);
  ASSERT_EQ(carried.size(), r.size());
  EXPECT_EQ(r.front(), zigzag.front());
  EXPECT_EQ(r.back(), zigzag.back());
  for (size_t i = 1; i < r.size(); ++i)
    EXPECT_LE((r[i] - r[i - 1]).norm(), 1.0 + 1e-12);
  for (size_t i = 0; i < r.size(); ++i) // a kept corner keeps its value
    for (size_t k = 0; k < zigzag.size(); ++k)
      if ((r[i] - zigzag[k]).norm() < 1e-12) {
        EXPECT_DOUBLE_EQ(carried[i], values[k]);
      }
  // Along a straight line the tolerance adds nothing.
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1.3, 0, 0}, {2.1, 0, 0}, {5, 0, 0}};
  EXPECT_EQ(core::resample(line, 1.0, nullptr, 0.05).size(), core::resample(line, 1.0).size());
}

namespace {

struct Planned {
  core::TriangleMesh model;
  core::Decomposition decomposition;
  core::Platform platform;
  core::WorkingSurfaces surfaces;
  core::Toolpaths toolpaths;
};

Planned plan(core::TriangleMesh model, core::GrowStrategy strategy) {
  Planned p;
  p.model = test::placedOnPlatform(std::move(model));
  core::VoxelizeOptions v;
  v.voxelWidth = 0.8;
  const core::VoxelGrid grid = core::computeVoxelization(p.model, v);
  p.platform = core::computePlatform(p.model, 0.8);
  const core::PeelingField peeling = core::computePeelingField(grid, p.platform);
  core::DecomposeOptions d;
  d.grow.strategy = strategy;
  p.decomposition = core::computeDecomposition(grid, p.platform, peeling, d);
  p.surfaces = core::computeWorkingSurfaces(p.decomposition.grid, p.decomposition.growing, p.model);
  p.toolpaths = core::computeToolpaths(p.surfaces, p.decomposition.grid, p.decomposition.growing,
                                       core::cellModel(p.platform));
  return p;
}

} // namespace

TEST(Toolpaths, FlatLayersOfABoxArePrintedStraightUp) {
  const Planned p = plan(test::makeBox({0, 0, 0}, {12, 10, 5}), core::GrowStrategy::Gcfa);
  ASSERT_FALSE(p.toolpaths.paths.empty());
  const auto spirals =
      std::count_if(p.toolpaths.paths.begin(), p.toolpaths.paths.end(),
                    [](const core::Toolpath& t) { return t.kind == core::PassKind::Spiral; });
  EXPECT_EQ(size_t(spirals), p.surfaces.layers.size()); // one spiral per layer
  // and at most one gap fill along the middle of each (the ridge of the 12 x 10 rectangle)
  EXPECT_LE(p.toolpaths.paths.size(), 2 * p.surfaces.layers.size());
  for (const core::Toolpath& path : p.toolpaths.paths)
    for (const Eigen::Vector3d& t : path.directions)
      EXPECT_NEAR(t.z(), 1.0, 1e-9);
  // Square corners and the joins between passes stay bare on so small a box (12 x 10 mm).
  EXPECT_GE(p.toolpaths.coverage, 0.95);
  EXPECT_EQ(p.toolpaths.gougingViolations, 0);
  EXPECT_EQ(p.toolpaths.jumps, int64_t(p.toolpaths.paths.size()) - 1);
  // Each bead fills its layer: the first half a layer over the plate (its surface is the
  // layer's middle), the rest one layer height (1 mm) over the beads before (a hair more where
  // a corner of the layer below is bare).
  EXPECT_DOUBLE_EQ(p.toolpaths.layerHeight, 1.0);
  for (const core::Toolpath& path : p.toolpaths.paths) {
    ASSERT_EQ(path.thickness.size(), path.points.size());
    ASSERT_EQ(path.flow.size(), path.points.size());
    const double expected = path.layer == p.surfaces.layers.front().index ? 0.5 : 1.0;
    for (size_t i = 0; i < path.points.size(); ++i) {
      EXPECT_NEAR(path.thickness[i], expected, 1e-3) << path.points[i].transpose();
      if (i > 0) {
        EXPECT_NEAR(path.extrusionInto(i, 1.0),
                    (path.points[i] - path.points[i - 1]).norm() * path.flow[i] * expected, 2e-3);
      }
    }
  }
}

TEST(Toolpaths, TheHeadKeepsOffThePlateUnderAnOverhangThatFacesIt) {
  // A thin crook whose end hangs down beside its foot, 13 mm across from the plate's rim: the end
  // is printed downwards, and the heater block (14 mm from the axis) of a head pointing straight
  // down from it would enter the plate.
  const core::TriangleMesh crook = test::makeCrook(
      30.0, 10.0, 20.0, [](double) { return 3.0; }, 120, 24);
  const Planned p = plan(crook, core::GrowStrategy::PgSpGcfa);
  const core::CellModel cell = core::cellModel(p.platform, core::AdapterOptions{});
  const core::Toolpaths t =
      core::computeToolpaths(p.surfaces, p.decomposition.grid, p.decomposition.growing, cell);
  const core::PrintHead head = core::PrintHead::of(core::NozzleModel{}, t.pathWidth);
  int64_t into = 0, pointingDown = 0;
  for (const core::Toolpath& path : t.paths)
    for (size_t i = 0; i < path.points.size(); ++i) {
      into += cell.headInto(head, path.points[i], path.directions[i]) != nullptr;
      pointingDown += path.directions[i].z() < -0.25;
    }
  // The hanging end is printed from below (within the 120 degrees the directions may tilt).
  EXPECT_GT(pointingDown, 0);
  EXPECT_GT(t.cellCorrected, 0);
  EXPECT_EQ(t.cellContacts, into);
  EXPECT_EQ(into, 0);
  EXPECT_EQ(t.beyondTilt, 0); // nor does the head turn past the tilt limit between samples
  // Where the end is printed from below, a head pointing straight down would meet the plate.
  int64_t straightDown = 0;
  for (const core::Toolpath& path : t.paths)
    for (size_t i = 0; i < path.points.size(); ++i)
      straightDown += path.directions[i].z() < -0.25 &&
                      cell.headInto(head, path.points[i], -Eigen::Vector3d::UnitZ()) != nullptr;
  EXPECT_GT(straightDown, 0);
}

TEST(Toolpaths, ASampleNoDirectionFreesOfThePlateIsLeftOutAndCounted) {
  // The crook's hanging end beside the plate, on a machine that tilts 60 degrees at most: it
  // cannot be printed from below, and pointing down the heater block enters the plate. Such
  // samples are left out of their paths (which end and resume around them), counted and located.
  const core::TriangleMesh crook = test::makeCrook(
      30.0, 10.0, 20.0, [](double) { return 3.0; }, 120, 24);
  const Planned p = plan(crook, core::GrowStrategy::PgSpGcfa);
  const core::CellModel cell = core::cellModel(p.platform, core::AdapterOptions{});
  core::ToolpathOptions options;
  options.maxTiltDeg = 60.0;
  const core::Toolpaths t = core::computeToolpaths(p.surfaces, p.decomposition.grid,
                                                   p.decomposition.growing, cell, options);
  const core::PrintHead head = core::PrintHead::of(core::NozzleModel{}, t.pathWidth);
  EXPECT_GT(t.cellContacts, 0);
  EXPECT_EQ(int64_t(t.cellContactsAt.size()), std::min<int64_t>(t.cellContacts, 100));
  for (const Eigen::Vector3d& at : t.cellContactsAt)
    EXPECT_GT(at.z(), 5.0) << "on the hanging end, not the column's foot";
  int64_t samples = 0;
  std::map<int32_t, int32_t> next;
  for (const core::Toolpath& path : t.paths) {
    EXPECT_GE(path.points.size(), 2u);
    EXPECT_EQ(path.path, next[path.layer]++) << "paths numbered in order within their layer";
    for (size_t i = 0; i < path.points.size(); ++i)
      EXPECT_EQ(cell.headInto(head, path.points[i], path.directions[i]), nullptr)
          << "layer " << path.layer << " at " << path.points[i].transpose();
    samples += int64_t(path.points.size());
  }
  EXPECT_EQ(t.samples, samples);
}

TEST(Toolpaths, DirectionsLeaveTheArmAWayToHoldThePlate) {
  // The crook's hanging end, printed from below: a head that only keeps off the plate and the
  // adapter may still come down beside them onto the arm's last link, which turns with the
  // plate; the robot's cell keeps the head its clearance from both.
  const core::TriangleMesh crook = test::makeCrook(
      30.0, 10.0, 20.0, [](double) { return 3.0; }, 120, 24);
  const Planned p = plan(crook, core::GrowStrategy::PgSpGcfa);
  const core::CellModel robot = core::robotCellModel(p.platform, core::RobotCell{});
  const core::PrintHead head = core::PrintHead::of(core::NozzleModel{}, 1.0);
  auto nearCarrier = [&](const core::Toolpaths& t) {
    int64_t near = 0;
    for (const core::Toolpath& path : t.paths)
      for (size_t i = 0; i < path.points.size(); ++i)
        near += robot.headNearCarrier(head, path.points[i], path.directions[i]);
    return near;
  };
  const core::Toolpaths plate =
      core::computeToolpaths(p.surfaces, p.decomposition.grid, p.decomposition.growing,
                             core::cellModel(p.platform, core::AdapterOptions{}));
  EXPECT_GT(nearCarrier(plate), 0);
  const core::Toolpaths t =
      core::computeToolpaths(p.surfaces, p.decomposition.grid, p.decomposition.growing, robot);
  EXPECT_EQ(nearCarrier(t), 0);
  EXPECT_EQ(t.cellContacts, 0);
  // And the arm reaches every sample; on the plate's cell alone some are out of its reach.
  const core::NozzleModel nozzle;
  EXPECT_EQ(core::computeRobotPlan(t, p.platform, p.model, nozzle).unreachable, 0);
  EXPECT_GT(core::computeRobotPlan(plate, p.platform, p.model, nozzle).unreachable, 0);
}

TEST(HeadTurn, GoesRoundWhatTheShortWayMeets) {
  // The two ends of a bead under an overhang lean out to opposite sides (+y, -y) and down; the
  // short way between them points the head down past the tilt limit, and -x is a wall.
  const Eigen::Vector3d a = Eigen::Vector3d(-0.12, 0.87, -0.48).normalized();
  const Eigen::Vector3d b = Eigen::Vector3d(-0.12, -0.87, -0.48).normalized();
  const Eigen::Vector3d p0(0, 0.3, 0), p1(0, -0.3, 0);
  const double maxStep = 10.0 * kPi / 180.0;
  auto accept = [](const Eigen::Vector3d&, const Eigen::Vector3d& t) {
    return t.z() >= -0.5 && t.x() > -0.5;
  };
  EXPECT_FALSE(accept(p0, core::slerp(a, b, 0.5)));
  std::vector<core::TurnStep> steps;
  core::turnBetween(a, b, p0, p1, maxStep, accept, steps);
  ASSERT_GE(steps.size(), 2u);
  EXPECT_EQ(steps.back().at, 1.0);
  EXPECT_EQ(steps.back().direction, b);
  Eigen::Vector3d previous = a;
  double at = 0.0, turned = 0.0;
  for (const core::TurnStep& s : steps) {
    EXPECT_GT(s.at, at);
    EXPECT_LE(s.at, 1.0);
    EXPECT_NEAR(s.direction.norm(), 1.0, 1e-12);
    EXPECT_TRUE(accept(p0 + s.at * (p1 - p0), s.direction));
    EXPECT_LE(core::angleBetween(previous, s.direction), maxStep + 1e-12);
    turned += core::angleBetween(previous, s.direction);
    previous = s.direction;
    at = s.at;
  }
  // Round by +x: longer than the short way, and not round the back (more than 3/4 of a turn).
  EXPECT_GT(turned, core::angleBetween(a, b) + 1e-6);
  EXPECT_LT(turned, 1.5 * kPi);
}

TEST(HeadTurn, TakesTheShortWayWhereItIsClearAndWhereNothingIs) {
  const Eigen::Vector3d a = Eigen::Vector3d::UnitZ(), b = Eigen::Vector3d(1, 0, 1).normalized();
  const double maxStep = 10.0 * kPi / 180.0;
  for (const bool anyWay : {true, false}) {
    std::vector<core::TurnStep> steps;
    core::turnBetween(
        a, b, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), maxStep,
        [&](const Eigen::Vector3d&, const Eigen::Vector3d&) { return anyWay; }, steps);
    ASSERT_EQ(steps.size(), 5u); // 45 degrees in steps of at most 10
    for (size_t k = 0; k < steps.size(); ++k) {
      EXPECT_NEAR(steps[k].at, double(k + 1) / 5.0, 1e-12);
      EXPECT_NEAR((steps[k].direction - core::slerp(a, b, steps[k].at)).norm(), 0.0, 1e-12);
    }
  }
}

TEST(Toolpaths, AThinSpotGetsAThinBead) {
  // Bounded spacing thins the hook's layers where G climbs fast: each sample's thickness is its
  // distance down to what was laid before its layer (the tops of the earlier layers' beads,
  // ribbons along their paths as wide as their flow, or the plate), and the extrusion follows
  // it. Checked by brute force against the earlier paths: the distance to a ribbon lies between
  // the distance to its centre line and that less its half-width.
  const Planned p = plan(test::makeHook(), core::GrowStrategy::PgSpGcfa);
  const double h = p.toolpaths.layerHeight, w = p.toolpaths.pathWidth;
  ASSERT_DOUBLE_EQ(h, 1.0);
  int64_t checked = 0, thin = 0, samples = 0, narrowed = 0;
  for (size_t n = 0; n < p.toolpaths.paths.size(); ++n) {
    const core::Toolpath& path = p.toolpaths.paths[n];
    ASSERT_EQ(path.thickness.size(), path.points.size());
    for (size_t i = 0; i < path.points.size(); ++i) {
      ASSERT_GE(path.thickness[i], 0.02 * h);
      ASSERT_LE(path.thickness[i], 2.0 * h);
      if (i > 0) {
        const double length = (path.points[i] - path.points[i - 1]).norm();
        const double mean = 0.5 * (path.thickness[i - 1] + path.thickness[i]);
        EXPECT_NEAR(path.extrusionInto(i, h), length * path.flow[i] * mean / h, 1e-9);
        thin += mean < 0.5 * h;
        narrowed += path.kind == core::PassKind::Spiral && path.flow[i] < 0.99;
      }
      if (++samples % 37 != 0)
        continue;
      const Eigen::Vector3d& q = path.points[i];
      double line = std::max(0.0, q.z());
      for (size_t e = 0; e < n && p.toolpaths.paths[e].layer < path.layer; ++e) {
        const auto& points = p.toolpaths.paths[e].points;
        for (size_t k = 1; k < points.size(); ++k) {
          const Eigen::Vector3d ab = points[k] - points[k - 1];
          const double t = std::clamp(
              (q - points[k - 1]).dot(ab) / std::max(1e-300, ab.squaredNorm()), 0.0, 1.0);
          line = std::min(line, (points[k - 1] + t * ab - q).norm());
        }
      }
      ++checked;
      const double expected = std::clamp(line, 0.02 * h, 2.0 * h);
      EXPECT_LE(path.thickness[i], expected + 1e-9) << q.transpose();
      EXPECT_GE(path.thickness[i], std::min(expected, 2.0 * h) - 0.5 * w - 1e-9) << q.transpose();
    }
  }
  ASSERT_GT(checked, 200);
  EXPECT_GT(thin, 100);    // thin spots, thin beads
  EXPECT_GT(narrowed, 10); // spiral rings closer than a width narrow their beads
}

TEST(Toolpaths, OrientationsAreUnitPointAwayFromEarlierLayersAndChangeSmoothly) {
  const Planned p = plan(test::makeHook(), core::GrowStrategy::PgSpGcfa);
  ASSERT_GT(p.toolpaths.paths.size(), 10u);
  core::TriangleBins earlier(1.6);
  std::map<int32_t, size_t> position;
  for (size_t l = 0; l < p.surfaces.layers.size(); ++l) {
    earlier.insert(p.surfaces.layers[l].mesh, int32_t(l));
    position[p.surfaces.layers[l].index] = l;
  }
  int64_t checked = 0, away = 0;
  double largestStep = 0.0;
  for (const core::Toolpath& path : p.toolpaths.paths) {
    ASSERT_EQ(path.points.size(), path.directions.size());
    const int32_t l = int32_t(position.at(path.layer));
    for (size_t i = 0; i < path.points.size(); ++i) {
      const Eigen::Vector3d& t = path.directions[i];
      ASSERT_NEAR(t.norm(), 1.0, 1e-9);
      if (i + 1 < path.points.size())
        largestStep = std::max(largestStep, std::atan2(t.cross(path.directions[i + 1]).norm(),
                                                       t.dot(path.directions[i + 1])));
      if (l == 0)
        continue;
      const double here = earlier.distance(path.points[i], l);
      if (!std::isfinite(here))
        continue;
      ++checked;
      away += earlier.distance(path.points[i] + 0.2 * t, l) > here;
    }
  }
  ASSERT_GT(checked, 1000);
  EXPECT_GE(double(away) / double(checked), 0.97); // filtering and gouging tilts bend a few
  EXPECT_LE(largestStep * 180.0 / kPi, 10.0 + 1e-9);
  EXPECT_NEAR(p.toolpaths.maxOrientationStepDeg, largestStep * 180.0 / kPi, 1e-9);
  EXPECT_GE(p.toolpaths.coverage, 0.8); // many small regions on the default model
}

namespace {

// A flat grid over (x, y) = map(s, t), s and t in [0, 1], nx x ny cells.
core::TriangleMesh mappedGrid(int nx, int ny,
                              const std::function<Eigen::Vector3d(double, double)>& map) {
  core::TriangleMesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.vertices.push_back(map(double(i) / nx, double(j) / ny));
  auto at = [&](int i, int j) { return int32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

std::vector<std::vector<double>> fullFlow(const std::vector<std::vector<Eigen::Vector3d>>& p) {
  std::vector<std::vector<double>> f;
  for (const auto& line : p)
    f.emplace_back(line.size(), 1.0);
  return f;
}

} // namespace

TEST(GapFill, ReachesIntoASharpCornerWithANarrowingBead) {
  // A wedge of 20 degrees, 20 mm long: the first contour half a width in ends 2.9 mm from the
  // apex, and the corners of the contours inside it leave the bisector bare between them.
  const double halfAngle = 10.0 * kPi / 180.0, length = 20.0;
  const core::TriangleMesh wedge = mappedGrid(160, 24, [&](double s, double t) {
    const double x = length * (0.01 + 0.99 * s);
    return Eigen::Vector3d(x, (2.0 * t - 1.0) * x * std::tan(halfAngle), 0.0);
  });
  const std::vector<double> d =
      core::distancesFromBoundary(wedge, 1.0, core::GeodesicMethod::Exact);
  std::vector<std::vector<Eigen::Vector3d>> paths =
      core::connectedSpirals(wedge, d, 1.0, Eigen::Vector3d(length, 0, 0));
  ASSERT_FALSE(paths.empty());
  const double before = core::coverage(wedge, paths, 0.51, 100000);
  const std::vector<core::GapPass> gaps = core::gapFillPasses(wedge, d, paths, 1.0);
  ASSERT_FALSE(gaps.empty());
  std::vector<std::vector<double>> flows = fullFlow(paths);
  double nearestToApex = length;
  for (const core::GapPass& g : gaps) {
    ASSERT_EQ(g.points.size(), g.flow.size());
    for (size_t i = 0; i < g.points.size(); ++i) {
      const Eigen::Vector3d& q = g.points[i];
      EXPECT_LE(std::abs(q.y()), q.x() * std::tan(halfAngle) + 1e-9); // inside the wedge
      EXPECT_GE(g.flow[i], 0.25);
      EXPECT_LE(g.flow[i], 1.0);
      // Where the wedge is narrower than a bead, the bead narrows with it.
      const double across = 2.0 * q.x() * std::tan(halfAngle);
      if (across < 0.9) {
        EXPECT_LE(g.flow[i], std::max(0.25, across) + 0.15) << q.transpose();
      }
      nearestToApex = std::min(nearestToApex, q.x());
    }
    paths.push_back(g.points);
    flows.push_back(g.flow);
  }
  EXPECT_LT(nearestToApex, 2.0); // well into the corner the contours cannot reach
  const double after = core::coverage(wedge, paths, 0.51, 100000, nullptr, &flows);
  EXPECT_GT(after, before + 0.02);
  EXPECT_GE(after, 0.97);
}

TEST(GapFill, FollowsARibbonOneTriangleWide) {
  // A 10 x 10 mm square with a ribbon 0.6 mm wide and 8 mm long off one side: no contour enters
  // the ribbon, a gap fill runs along its middle.
  core::TriangleMesh m =
      mappedGrid(20, 20, [](double s, double t) { return Eigen::Vector3d(10 * s, 10 * t, 0); });
  // The square's vertices at x = 10, y = 4.5 and 5 (indices on row j, column 20) carry it.
  const int32_t a = 9 * 21 + 20, b = 10 * 21 + 20;
  int32_t lo = a, hi = b;
  for (int k = 1; k <= 16; ++k) {
    m.vertices.emplace_back(10.0 + 0.5 * k, 4.5 + (k % 2 ? 0.05 : 0.0), 0.0);
    m.vertices.emplace_back(10.0 + 0.5 * k, 5.1 - (k % 2 ? 0.05 : 0.0), 0.0);
    const int32_t nlo = int32_t(m.vertices.size()) - 2, nhi = nlo + 1;
    m.triangles.push_back({lo, nlo, nhi});
    m.triangles.push_back({lo, nhi, hi});
    lo = nlo;
    hi = nhi;
  }
  const std::vector<double> d = core::distancesFromBoundary(m, 1.0, core::GeodesicMethod::Exact);
  std::vector<std::vector<Eigen::Vector3d>> paths =
      core::connectedSpirals(m, d, 1.0, Eigen::Vector3d(0, 0, 0));
  const std::vector<core::GapPass> gaps = core::gapFillPasses(m, d, paths, 1.0);
  double along = 0.0;
  for (const core::GapPass& g : gaps)
    for (size_t i = 1; i < g.points.size(); ++i)
      if (g.points[i].x() > 10.5 && g.points[i - 1].x() > 10.5) {
        along += (g.points[i] - g.points[i - 1]).norm();
        EXPECT_NEAR(g.points[i].y(), 4.8, 0.15); // the ribbon's middle
      }
  EXPECT_GT(along, 6.0);
}

namespace {

// The boundary edges of a mesh (used by one triangle), counted.
size_t boundaryEdges(const core::TriangleMesh& m) {
  std::map<std::pair<int32_t, int32_t>, int> uses;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e)
      ++uses[{std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3])}];
  return size_t(
      std::count_if(uses.begin(), uses.end(), [](const auto& u) { return u.second == 1; }));
}

// A 10 x 10 mm grid of 0.5 mm cells without the cells in [i0, i1) x [j0, j1).
core::TriangleMesh squareWithHoles(const std::vector<std::array<int, 4>>& holes) {
  core::TriangleMesh full =
      mappedGrid(20, 20, [](double s, double t) { return Eigen::Vector3d(10 * s, 10 * t, 0); });
  core::TriangleMesh m;
  m.vertices = full.vertices;
  for (size_t f = 0; f < full.triangles.size(); ++f) {
    const int cell = int(f / 2), i = cell % 20, j = cell / 20;
    bool hole = false;
    for (const auto& h : holes)
      hole |= i >= h[0] && i < h[1] && j >= h[2] && j < h[3];
    if (!hole)
      m.triangles.push_back(full.triangles[f]);
  }
  return m;
}

} // namespace

TEST(BridgeHoles, ClosesPinholesAndKeepsTheOutlineAndLargeHoles) {
  // A pinhole of one cell (2 mm around) and a hole of 4 x 4 cells (8 mm around).
  core::TriangleMesh m = squareWithHoles({{4, 5, 4, 5}, {12, 16, 12, 16}});
  const double area = m.area();
  ASSERT_EQ(boundaryEdges(m), 80u + 4u + 16u);
  EXPECT_EQ(core::bridgeSmallHoles(m, 2.0 * kPi), 1);
  EXPECT_EQ(boundaryEdges(m), 80u + 16u); // the outline and the large hole stay
  EXPECT_NEAR(m.area(), area + 0.25, 1e-9);
  EXPECT_EQ(core::bridgeSmallHoles(m, 2.0 * kPi), 0);
  EXPECT_EQ(core::bridgeSmallHoles(m, 100.0), 1); // the outline never
  EXPECT_EQ(boundaryEdges(m), 80u);
  // The contours of a bridged square go round it whole: one spiral, and the pinhole's
  // surroundings are covered.
  core::TriangleMesh pinholed = squareWithHoles({{9, 10, 9, 10}});
  const core::TriangleMesh before = pinholed;
  core::bridgeSmallHoles(pinholed, 2.0 * kPi);
  const std::vector<double> d =
      core::distancesFromBoundary(pinholed, 1.0, core::GeodesicMethod::Exact);
  const auto paths = core::connectedSpirals(pinholed, d, 1.0, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(paths.size(), 1u);
  EXPECT_GE(core::coverage(before, paths, 0.51, 100000), 0.95);
}

TEST(BareSpots, APassAlongWhatThePassesLeaveAndNoneWhereTheyCoverIt) {
  // A strip 10 x 2 mm with one pass along y = 0.5: the band from y = 1 to 2 is bare.
  const core::TriangleMesh strip =
      mappedGrid(40, 8, [](double s, double t) { return Eigen::Vector3d(10 * s, 2 * t, 0); });
  std::vector<std::vector<Eigen::Vector3d>> passes = {{{0.5, 0.5, 0}, {9.5, 0.5, 0}}};
  std::vector<std::vector<double>> flows = fullFlow(passes);
  const double before = core::coverage(strip, passes, 0.51, 100000, nullptr, &flows);
  EXPECT_LT(before, 0.6);
  const std::vector<core::GapPass> spots = core::bareSpotPasses(strip, passes, flows, 1.0);
  ASSERT_EQ(spots.size(), 1u);
  const core::GapPass& band = spots.front();
  ASSERT_EQ(band.points.size(), band.flow.size());
  EXPECT_GT((band.points.back() - band.points.front()).norm(), 8.0); // along the band
  for (size_t i = 0; i < band.points.size(); ++i) {
    EXPECT_NEAR(band.points[i].y(), 1.5, 0.2);
    EXPECT_GE(band.flow[i], 0.9); // the band is a bead wide
  }
  passes.push_back(band.points);
  flows.push_back(band.flow);
  EXPECT_GE(core::coverage(strip, passes, 0.51, 100000, nullptr, &flows), 0.97);
  // Covered: nothing more to do.
  EXPECT_TRUE(core::bareSpotPasses(strip, passes, flows, 1.0).empty());
  // A bare spot smaller than half a bead's area is left.
  const std::vector<std::vector<Eigen::Vector3d>> most = {{{0.5, 0.5, 0}, {9.5, 0.5, 0}},
                                                          {{0.5, 1.5, 0}, {9.2, 1.5, 0}}};
  EXPECT_TRUE(core::bareSpotPasses(strip, most, fullFlow(most), 1.0).empty());
}
