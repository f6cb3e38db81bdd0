#include "accrete/core/errors.h"
#include "accrete/core/voxelization.h"
#include "shapes.h"

#include <tbb/global_control.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace accrete;

namespace {

core::VoxelizeOptions width(double w) {
  core::VoxelizeOptions o;
  o.voxelWidth = w;
  return o;
}

double distanceToSurface(const core::TriangleMesh& m, const Eigen::Vector3d& p) {
  // Dense sampling of every triangle is enough for a bound check at 1e-3 mm.
  double best = 1e300;
  for (const auto& f : m.triangles) {
    const Eigen::Vector3d &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
    constexpr int n = 24;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d q = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        best = std::min(best, (q - p).squaredNorm());
      }
  }
  return std::sqrt(best);
}

} // namespace

TEST(Voxelization, AlignedBoxGivesExactlyItsCells) {
  // 8 x 4 x 2.4 mm at w = 0.8: 10 x 5 x 3 cells; faces on cell boundaries pull in nothing.
  const core::VoxelGrid g = core::computeVoxelization(
      test::placedOnPlatform(test::makeBox({0, 0, 0}, {8, 4, 2.4})), width(0.8));
  EXPECT_EQ(g.dims, Eigen::Vector3i(10, 5, 3));
  EXPECT_EQ(g.size(), 150);
  EXPECT_DOUBLE_EQ(g.origin.z(), 0.0);
  // Voxels come in cell order and cellToVoxel inverts voxels.
  for (int32_t v = 0; v < g.size(); ++v)
    EXPECT_EQ(g.voxelAt(g.voxels[v]), v);
  EXPECT_EQ(g.voxels.front(), Eigen::Vector3i(0, 0, 0));
  EXPECT_EQ(g.voxels.back(), Eigen::Vector3i(9, 4, 2));
}

TEST(Voxelization, DefaultWidthIsEightTenthsOfTheNozzle) {
  core::VoxelizeOptions o;
  o.nozzle = 0.4;
  EXPECT_DOUBLE_EQ(o.width(), 0.32);
  o.voxelWidth = 0.5;
  EXPECT_DOUBLE_EQ(o.width(), 0.5);
}

class Conservative : public ::testing::TestWithParam<int> {
protected:
  static core::TriangleMesh shape(int which) {
    switch (which) {
    case 0:
      return test::placedOnPlatform(test::makeSphere({0, 0, 0}, 6.3, 3));
    case 1:
      return test::placedOnPlatform(test::makeTorus({0, 0, 0}, 7.0, 2.6, 40, 20));
    default:
      return test::placedOnPlatform(test::makeHook());
    }
  }
};

TEST_P(Conservative, RandomInteriorPointsAlwaysFallInAVoxel) {
  const core::TriangleMesh m = shape(GetParam());
  const core::VoxelGrid g = core::computeVoxelization(m, width(0.9));
  const Eigen::AlignedBox3d box = m.bounds();
  std::mt19937 rng(1234);
  int inside = 0;
  for (int n = 0; n < 4000 && inside < 600; ++n) {
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a)
      p[a] = std::uniform_real_distribution<double>(box.min()[a], box.max()[a])(rng);
    if (std::abs(core::windingNumber(m, p)) < 0.5)
      continue;
    ++inside;
    const Eigen::Vector3i cell = ((p - g.origin) / g.width).array().floor().cast<int>();
    EXPECT_GE(g.voxelAt(cell), 0) << "point " << p.transpose() << " is in no voxel";
  }
  EXPECT_GT(inside, 100);
}

TEST_P(Conservative, NoVoxelCentreIsFarOutside) {
  const core::TriangleMesh m = shape(GetParam());
  const core::VoxelGrid g = core::computeVoxelization(m, width(0.9));
  const double halfDiagonal = g.width * std::sqrt(3.0) / 2.0;
  int outside = 0;
  const int32_t stride = std::max<int32_t>(1, int32_t(g.size() / 1500)); // winding is O(F)
  for (int32_t v = 0; v < g.size(); v += stride) {
    const Eigen::Vector3d c = g.center(v);
    const bool in = std::abs(core::windingNumber(m, c)) >= 0.5;
    // The Interior flag is the centre's inside test.
    EXPECT_EQ(in, (g.flags[v] & core::VoxelGrid::Interior) != 0) << c.transpose();
    if (!in) {
      ++outside;
      EXPECT_TRUE(g.flags[v] & core::VoxelGrid::Boundary);
      if (outside % 7 == 0) { // brute-force distances on a sample keep the test quick
        EXPECT_LE(distanceToSurface(m, c), halfDiagonal + 1e-3) << c.transpose();
      }
    }
  }
  EXPECT_GT(outside, 0);
}

INSTANTIATE_TEST_SUITE_P(Shapes, Conservative, ::testing::Values(0, 1, 2));

TEST(Voxelization, SymmetricSolidGivesSymmetricVoxels) {
  const core::VoxelGrid g = core::computeVoxelization(
      test::placedOnPlatform(test::makeBox({-3, -2, 0}, {3, 2, 3.3})), width(0.7));
  for (const Eigen::Vector3i& c : g.voxels) {
    const Eigen::Vector3i mirrored(g.dims.x() - 1 - c.x(), g.dims.y() - 1 - c.y(), c.z());
    EXPECT_GE(g.voxelAt(mirrored), 0);
  }
}

TEST(Voxelization, CountApproachesVolume) {
  const core::TriangleMesh sphere = test::placedOnPlatform(test::makeSphere({0, 0, 0}, 20.0, 4));
  const core::VoxelGrid g = core::computeVoxelization(sphere, width(0.5));
  const double voxelVolume = double(g.size()) * std::pow(g.width, 3);
  const double volume = sphere.signedVolume();
  EXPECT_GT(voxelVolume, volume);                                 // H ⊂ H~
  EXPECT_LT(voxelVolume, volume + sphere.area() * g.width * 1.8); // at most a thin skin
}

TEST(Voxelization, HollowKeepsAShellOfTheGivenThickness) {
  const core::TriangleMesh sphere = test::placedOnPlatform(test::makeSphere({0, 0, 0}, 10.0, 3));
  core::VoxelizeOptions o = width(0.8);
  const core::VoxelGrid solid = core::computeVoxelization(sphere, o);
  o.hollow = 2.0;
  const core::VoxelGrid shell = core::computeVoxelization(sphere, o);
  EXPECT_LT(shell.size(), solid.size());
  int64_t expected = 0;
  for (int32_t v = 0; v < solid.size(); ++v) {
    const bool boundary = solid.flags[v] & core::VoxelGrid::Boundary;
    // The sphere's centre is at height 10; its triangles lie within 0.07 mm of radius 10.
    const double depth = 10.0 - (solid.center(v) - Eigen::Vector3d(0, 0, 10)).norm();
    const bool kept = shell.voxelAt(solid.voxels[v]) >= 0;
    if (depth > 2.1) {
      EXPECT_FALSE(kept || boundary);
    }
    if (boundary || depth < 1.9) {
      EXPECT_TRUE(kept);
    }
    expected += kept;
  }
  EXPECT_EQ(expected, shell.size());
}

TEST(Voxelization, RefusesMoreThanTheLimitAndSuggestsANozzle) {
  core::VoxelizeOptions o;
  o.nozzle = 1.0;
  o.maxVoxels = 10000;
  try {
    core::computeVoxelization(test::placedOnPlatform(test::makeBox({0, 0, 0}, {20, 20, 20})), o);
    FAIL();
  } catch (const core::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("15,625 voxels exceed the limit of 10,000 (--max-voxels)"), std::string::npos)
        << m;
    EXPECT_NE(m.find("--nozzle"), std::string::npos) << m;
  }
  // Hopelessly large grids are refused from an estimate before any memory is taken.
  o.maxVoxels = 20'000'000;
  o.nozzle = 0.001;
  EXPECT_THROW(core::computeVoxelization(
                   test::placedOnPlatform(test::makeBox({0, 0, 0}, {200, 200, 200})), o),
               core::Error);
}

TEST(Voxelization, SameResultWithAnyThreadCount) {
  const core::TriangleMesh hook = test::placedOnPlatform(test::makeHook());
  core::VoxelizeOptions o = width(0.6);
  o.hollow = 1.5;
  core::VoxelGrid one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = core::computeVoxelization(hook, o);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = core::computeVoxelization(hook, o);
  }
  EXPECT_EQ(one.voxels, two.voxels);
  EXPECT_EQ(one.flags, two.flags);
}

TEST(Voxelization, RejectsBadOptions) {
  const core::TriangleMesh box = test::placedOnPlatform(test::makeBox({0, 0, 0}, {1, 1, 1}));
  core::VoxelizeOptions o;
  o.nozzle = -1;
  EXPECT_THROW(core::computeVoxelization(box, o), core::Error);
  o = {};
  o.hollow = 0.0;
  EXPECT_THROW(core::computeVoxelization(box, o), core::Error);
}

TEST(Voxelization, PadsFillTheGapsUnderLowUndersidesOverThePlate) {
  // A slab whose underside is 1.6 mm up at x < 0 and 4 mm up at x > 0, on a stem.
  const core::TriangleMesh m = test::merge(
      test::merge(test::makeBox({-2, -2, 0}, {2, 2, 4}), test::makeBox({-10, -10, 2}, {0, 10, 6})),
      test::makeBox({0, -10, 4}, {10, 10, 6}));
  core::VoxelizeOptions options;
  options.voxelWidth = 1.0;
  const core::VoxelGrid g = core::computeVoxelization(m, options);
  auto lowest = [&](int i, int j) {
    int k = 0;
    while (k < g.dims.z() && g.voxelAt(Eigen::Vector3i(i, j, k)) < 0)
      ++k;
    return k;
  };
  const std::vector<Eigen::Vector3i> cells = core::padCells(g, 2.5);
  ASSERT_FALSE(cells.empty());
  for (const Eigen::Vector3i& c : cells) {
    const Eigen::Vector3d p = g.cellCenter(c);
    EXPECT_LT(p.x(), 0.0);                  // only under the low part
    EXPECT_LT(c.z(), lowest(c.x(), c.y())); // below the column's lowest voxel
    EXPECT_LE(lowest(c.x(), c.y()) * g.width, 2.5 + 1e-9);
  }
  // Every column of the low part that stands off the plate is filled to it.
  int64_t columns = 0;
  for (int j = 0; j < g.dims.y(); ++j)
    for (int i = 0; i < g.dims.x(); ++i) {
      const int k = lowest(i, j);
      if (k > 0 && k < g.dims.z() && k * g.width <= 2.5)
        ++columns;
    }
  EXPECT_EQ(int64_t(cells.size()), 2 * columns);
  // Over a fixed plate only.
  for (const Eigen::Vector3i& c : core::padCells(g, 2.5, Eigen::Vector2d(8.0, 8.0))) {
    const Eigen::Vector3d p = g.cellCenter(c);
    EXPECT_LE(std::abs(p.x()), 4.0);
    EXPECT_LE(std::abs(p.y()), 4.0);
  }
  EXPECT_TRUE(core::padCells(g, 0.0).empty());
}
