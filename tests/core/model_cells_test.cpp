#include "accrete/core/geometry.h"
#include "accrete/core/mesh.h"
#include "accrete/core/model_cells.h"
#include "accrete/core/triangle_bins.h"
#include "shapes.h"

#include <gtest/gtest.h>

#include <random>

using namespace accrete;

TEST(ModelCells, AFarTriangleLiesWhollyOnTheSideOfItsCells) {
  // A torus: the flood from the border must reach its hole, and what it encloses is inside.
  const core::TriangleMesh torus = test::makeTorus({0, 0, 0}, 10.0, 4.0, 48, 24);
  const double cell = 0.8;
  const core::ModelCells cells(torus, cell);
  EXPECT_EQ(cells.side(Eigen::Vector3d(0, 0, 0)), core::ModelCells::Outside);  // the hole
  EXPECT_EQ(cells.side(Eigen::Vector3d(10, 0, 0)), core::ModelCells::Inside);  // the core
  EXPECT_EQ(cells.side(Eigen::Vector3d(14, 0, 0)), core::ModelCells::Near);    // the surface
  EXPECT_EQ(cells.side(Eigen::Vector3d(40, 0, 0)), core::ModelCells::Outside); // beyond the grid
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-16.0, 16.0), offset(-cell, cell);
  int inside = 0, outside = 0, near = 0;
  for (int n = 0; n < 8000; ++n) {
    const Eigen::Vector3d a(coordinate(random), coordinate(random), 0.35 * coordinate(random));
    const Eigen::Vector3d b = a + Eigen::Vector3d(offset(random), offset(random), offset(random));
    const Eigen::Vector3d c = a + Eigen::Vector3d(offset(random), offset(random), offset(random));
    const core::ModelCells::Side side = cells.side(a, b, c);
    if (side == core::ModelCells::Near) {
      ++near;
      continue;
    }
    (side == core::ModelCells::Inside ? inside : outside)++;
    // Not near: no corner, and no point between them, is on the other side.
    for (const Eigen::Vector3d& p : {a, b, c, Eigen::Vector3d((a + b + c) / 3.0)})
      ASSERT_EQ(core::windingNumber(torus, p) > 0.5, side == core::ModelCells::Inside)
          << "at " << p.transpose();
  }
  EXPECT_GT(inside, 200);
  EXPECT_GT(outside, 200);
  EXPECT_GT(near, 200);
  // A triangle crossing the surface is always near it.
  EXPECT_EQ(cells.side({9, 0, 0}, {15, 0, 0}, {12, 0.5, 0}), core::ModelCells::Near);
}

TEST(TriangleBins, ATagRangeFindsOnlyItsLayers) {
  // Three squares stacked 1 mm apart, tagged 0, 1, 2; the same answers whatever order they
  // arrive in (the search skips by tag only when the tags increase).
  auto square = [](double z) {
    core::TriangleMesh m;
    m.vertices = {{-2, -2, z}, {2, -2, z}, {2, 2, z}, {-2, 2, z}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
  };
  for (const std::array<int, 3>& order : {std::array<int, 3>{0, 1, 2}, {2, 0, 1}}) {
    core::TriangleBins bins(1.6);
    for (int tag : order)
      bins.insert(square(double(tag)), tag);
    const Eigen::Vector3d p(0.3, 0.2, 2.4);
    EXPECT_NEAR(bins.distance(p), 0.4, 1e-12);
    EXPECT_NEAR(bins.distance(p, 2), 1.4, 1e-12);
    EXPECT_NEAR(bins.distance(p, 3, 2), 0.4, 1e-12);
    EXPECT_NEAR(bins.distance(p, 2, 1), 1.4, 1e-12);
    EXPECT_NEAR(bins.distance(p, 1, 0), 2.4, 1e-12);
    EXPECT_FALSE(std::isfinite(bins.distance(p, 1, 1))); // an empty range
    EXPECT_FALSE(std::isfinite(bins.distance(p + Eigen::Vector3d(0, 0, 10))));
  }
}

TEST(TriangleBins, FindsWhatASearchOfEveryTriangleFinds) {
  // Batches of small triangles, each batch farther out in another direction (the cells grow to
  // hold them, below zero too), against the nearest of every triangle within the search's
  // reach (two cells); beyond it, nothing nearer than the nearest.
  const double cell = 1.0;
  core::TriangleBins bins(cell);
  std::vector<std::array<Eigen::Vector3d, 3>> all;
  std::vector<int> tags;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int batch = 0; batch < 6; ++batch) {
    const Eigen::Vector3d centre = 6.0 * batch * Eigen::Vector3d(batch % 2 ? -1 : 1, 0.5, -0.3);
    core::TriangleMesh m;
    for (int n = 0; n < 300; ++n) {
      const Eigen::Vector3d a =
          centre + 8.0 * Eigen::Vector3d(unit(random), unit(random), unit(random));
      const int32_t v = int32_t(m.vertices.size());
      m.vertices.push_back(a);
      m.vertices.push_back(a + 0.7 * Eigen::Vector3d(unit(random), unit(random), unit(random)));
      m.vertices.push_back(a + 0.7 * Eigen::Vector3d(unit(random), unit(random), unit(random)));
      m.triangles.push_back({v, v + 1, v + 2});
      all.push_back({m.vertices[size_t(v)], m.vertices[size_t(v) + 1], m.vertices[size_t(v) + 2]});
      tags.push_back(batch);
    }
    bins.insert(m, batch);
  }
  int found = 0;
  for (int q = 0; q < 3000; ++q) {
    const Eigen::Vector3d p =
        Eigen::Vector3d(15.0 * unit(random), 10.0 * unit(random), 10.0 * unit(random)) +
        Eigen::Vector3d(6.0 * unit(random), 0, 0) * 3.0;
    const int below = q % 7; // 6: every batch
    double best = std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < all.size(); ++t)
      if (tags[t] < below)
        best = std::min(
            best, (core::closestPointOnTriangle(p, all[t][0], all[t][1], all[t][2]) - p).norm());
    const double d = bins.distance(p, below);
    if (best <= 2.0 * cell) {
      ASSERT_NEAR(d, best, 1e-12) << "at " << p.transpose();
      ++found;
    } else {
      ASSERT_GE(d, best) << "at " << p.transpose(); // a farther one, or none
    }
  }
  EXPECT_GT(found, 500);
}
