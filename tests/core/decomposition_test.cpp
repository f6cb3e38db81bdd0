#include "accrete/core/decomposition.h"
#include "accrete/core/growing_field.h"
#include "accrete/core/peeling_field.h"
#include "accrete/core/platform.h"
#include "accrete/core/voxel_neighbors.h"
#include "accrete/core/voxelization.h"
#include "shapes.h"
#include "voxel_shapes.h"

#include <tbb/global_control.h>

#include <gtest/gtest.h>

#include <functional>

using namespace accrete;

namespace {

constexpr double kWidth = 0.8;

struct Shape {
  const char* name;
  std::function<core::VoxelGrid(double)> make;
};

const Shape kShapes[] = {
    {"arch", test::archGrid},
    {"t", test::tGrid},
    {"hook", test::hookGrid},
    {"torus", test::torusGrid},
    {"hollow_sphere", test::hollowSphereGrid},
    {"cavity", test::cavityBoxGrid},
};

struct Strategy {
  const char* name;
  core::GrowStrategy strategy;
  core::ShadowScheme shadow;
};

const Strategy kStrategies[] = {
    {"gcfa", core::GrowStrategy::Gcfa, core::ShadowScheme::Recursive},
    {"sp_recursive", core::GrowStrategy::SpGcfa, core::ShadowScheme::Recursive},
    {"sp_incremental", core::GrowStrategy::SpGcfa, core::ShadowScheme::Incremental},
    {"pg_sp", core::GrowStrategy::PgSpGcfa, core::ShadowScheme::Recursive},
};

core::GrowingField grow(const core::VoxelGrid& grid, const core::Platform& platform,
                        const core::PeelingField& peeling, const Strategy& s, uint64_t seed = 1) {
  core::GrowOptions o;
  o.strategy = s.strategy;
  o.shadow = s.shadow;
  o.seed = seed;
  return core::computeGrowingField(grid, platform, &peeling, o);
}

// The bundled model, as the product voxelizes it.
struct DefaultModel {
  core::VoxelGrid grid;
  core::Platform platform;
  DefaultModel() {
    core::TriangleMesh hook = test::makeHook();
    core::VoxelizeOptions o;
    o.voxelWidth = kWidth;
    grid = core::computeVoxelization(hook, o);
    platform = core::computePlatform(hook, kWidth);
  }
};

class Invariants : public ::testing::TestWithParam<std::tuple<int, int>> {};

} // namespace

TEST_P(Invariants, EveryLayerIsSupportedAndAccessible) {
  const Shape& shape = kShapes[std::get<0>(GetParam())];
  const Strategy& strategy = kStrategies[std::get<1>(GetParam())];
  const core::VoxelGrid grid = shape.make(kWidth);
  const core::Platform platform = test::plateUnder(grid, kWidth);
  const core::PeelingField peeling = core::computePeelingField(grid, platform);
  const core::GrowingField g = grow(grid, platform, peeling, strategy);

  ASSERT_EQ(g.layer.size(), size_t(grid.size()));
  int64_t missed = 0, shadowed = 0;
  for (size_t v = 0; v < g.layer.size(); ++v) {
    missed += g.layer[v] == 0;
    shadowed += g.shadowed[v];
    if (g.shadowed[v]) {
      EXPECT_EQ(g.layer[v], 0); // a shadowed voxel is never printed
    }
  }
  EXPECT_EQ(g.missed, missed); // every voxel has a layer or is counted missed
  EXPECT_EQ(g.shadowedCount, shadowed);
  EXPECT_GT(g.layers, 1);
  EXPECT_EQ(test::supportFreeViolation(grid, g.layer), "");
  EXPECT_EQ(test::accessibilityViolation(grid, platform, g.layer, core::defaultEpsilon(grid)), "");
  RecordProperty("missed", int(g.missed));
}

INSTANTIATE_TEST_SUITE_P(ShapesAndStrategies, Invariants,
                         ::testing::Combine(::testing::Range(0, 6), ::testing::Range(0, 4)),
                         [](const auto& info) {
                           return std::string(kShapes[std::get<0>(info.param)].name) + "_" +
                                  kStrategies[std::get<1>(info.param)].name;
                         });

TEST(Decomposition, AutoGrowsUngovernedWhereThatLosesNothingAndGovernedElsewhere) {
  // A column, a beam and a post down from its end to a foot pointing back under the beam: the
  // ungoverned front closes over the foot's far end, and the growth starts again governed.
  const core::VoxelGrid crook = test::gridOf({36, 14, 26}, kWidth, [](const Eigen::Vector3d& p) {
    if (std::abs(p.y()) > 3.0)
      return false;
    return (p.x() > -12.0 && p.x() < -8.0 && p.z() < 18.0) ||
           (p.z() >= 16.0 && p.z() < 19.0 && p.x() > -12.0 && p.x() < 12.0) ||
           (p.x() >= 9.0 && p.x() < 12.0 && p.z() > 6.0 && p.z() < 19.0) ||
           (p.z() >= 6.0 && p.z() < 8.0 && p.x() > 0.0 && p.x() < 12.0);
  });
  const core::VoxelGrid arch = test::archGrid(kWidth);
  for (const core::VoxelGrid* grid : {&arch, &crook}) {
    const core::Platform platform = test::plateUnder(*grid, kWidth);
    const core::PeelingField peeling = core::computePeelingField(*grid, platform);
    core::GrowOptions o;
    ASSERT_EQ(o.strategy, core::GrowStrategy::Auto); // the default
    const core::GrowingField chosen = core::computeGrowingField(*grid, platform, &peeling, o);
    o.strategy = core::GrowStrategy::SpGcfa;
    const core::GrowingField ungoverned = core::computeGrowingField(*grid, platform, &peeling, o);
    o.strategy = core::GrowStrategy::PgSpGcfa;
    const core::GrowingField governed = core::computeGrowingField(*grid, platform, &peeling, o);
    if (ungoverned.missed == 0) {
      EXPECT_EQ(chosen.strategy, core::GrowStrategy::SpGcfa);
      EXPECT_EQ(chosen.layer, ungoverned.layer);
      EXPECT_EQ(chosen.ungovernedLayers, 0);
    } else {
      EXPECT_EQ(chosen.strategy, core::GrowStrategy::PgSpGcfa);
      EXPECT_EQ(chosen.layer, governed.layer);
      EXPECT_EQ(chosen.missed, governed.missed);
      // Given up at its first loss, before it finished.
      EXPECT_GT(chosen.ungovernedLayers, 0);
      EXPECT_LT(chosen.ungovernedLayers, ungoverned.layers);
    }
  }
  // One of each.
  const core::Platform archPlate = test::plateUnder(arch, kWidth);
  const core::PeelingField archPeel = core::computePeelingField(arch, archPlate);
  EXPECT_EQ(core::computeGrowingField(arch, archPlate, &archPeel).strategy,
            core::GrowStrategy::SpGcfa);
  const core::Platform crookPlate = test::plateUnder(crook, kWidth);
  const core::PeelingField crookPeel = core::computePeelingField(crook, crookPlate);
  EXPECT_EQ(core::computeGrowingField(crook, crookPlate, &crookPeel).strategy,
            core::GrowStrategy::PgSpGcfa);
}

TEST(Decomposition, DefaultModelKeepsTheInvariantsWithEveryStrategy) {
  const DefaultModel m;
  const core::PeelingField peeling = core::computePeelingField(m.grid, m.platform);
  for (const Strategy& s : kStrategies) {
    if (s.shadow == core::ShadowScheme::Incremental)
      continue; // the slow reference scheme is covered on the small shapes
    const core::GrowingField g = grow(m.grid, m.platform, peeling, s);
    EXPECT_EQ(test::supportFreeViolation(m.grid, g.layer), "") << s.name;
    EXPECT_EQ(
        test::accessibilityViolation(m.grid, m.platform, g.layer, core::defaultEpsilon(m.grid)), "")
        << s.name;
  }
}

TEST(Decomposition, ShadowPreventionMissesLessThanTheGreedyFront) {
  // The hook's free end hangs beside its column: the greedy front closes over its inner side.
  const DefaultModel m;
  const core::PeelingField peeling = core::computePeelingField(m.grid, m.platform);
  const int64_t greedy = grow(m.grid, m.platform, peeling, kStrategies[0]).missed;
  const int64_t shadowPrevented = grow(m.grid, m.platform, peeling, kStrategies[1]).missed;
  const int64_t governed = grow(m.grid, m.platform, peeling, kStrategies[3]).missed;
  EXPECT_GT(greedy, 100);
  EXPECT_LT(shadowPrevented, greedy);
  EXPECT_LT(governed, greedy);
  EXPECT_EQ(governed, 0);
}

TEST(Decomposition, SameFieldEveryRunAndWithAnyThreadCount) {
  const DefaultModel m;
  core::GrowingField first, second;
  core::PeelingField peeling1, peeling2;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    peeling1 = core::computePeelingField(m.grid, m.platform);
    first = grow(m.grid, m.platform, peeling1, kStrategies[3]);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    peeling2 = core::computePeelingField(m.grid, m.platform);
    second = grow(m.grid, m.platform, peeling2, kStrategies[3]);
  }
  EXPECT_EQ(peeling1.peel, peeling2.peel);
  EXPECT_EQ(first.layer, second.layer);
  // The incremental scheme draws random sources: the same seed gives the same field.
  const core::VoxelGrid grid = test::hookGrid(kWidth);
  const core::Platform platform = test::plateUnder(grid, kWidth);
  const core::PeelingField p = core::computePeelingField(grid, platform);
  EXPECT_EQ(grow(grid, platform, p, kStrategies[2], 7).layer,
            grow(grid, platform, p, kStrategies[2], 7).layer);
}

TEST(PeelingField, SheetsComeOffTheHullOfWhatRemains) {
  const core::VoxelGrid grid = test::tGrid(kWidth);
  const core::Platform platform = test::plateUnder(grid, kWidth);
  const core::PeelingField f = core::computePeelingField(grid, platform);
  ASSERT_GT(f.sheets, 3);
  for (size_t v = 0; v < f.peel.size(); ++v) {
    ASSERT_GE(f.peel[v], 1);
    EXPECT_EQ(f.inverse[v], 1 + f.sheets - f.peel[v]); // eq. 1
  }
  // The plate shields what stands on it: the bottom voxels inside the footprint go last
  // among their neighbours, the top plate's rim goes first.
  const int32_t centreBottom = grid.voxelAt({grid.dims.x() / 2, grid.dims.y() / 2, 0});
  const int32_t topCorner = grid.voxelAt({0, 0, int(18.0 / kWidth)}); // the plate's rim
  ASSERT_GE(centreBottom, 0);
  ASSERT_GE(topCorner, 0);
  EXPECT_EQ(f.peel[size_t(topCorner)], 1);
  EXPECT_GT(f.peel[size_t(centreBottom)], 1);
}

// The first f for which some voxel with F~ <= f is not connected through such voxels (by
// AM-stable neighbours) to one on the platform; 0 when there is none.
int32_t firstFloatingRegion(const core::VoxelGrid& grid, const core::PeelingField& f) {
  for (int32_t threshold = 1; threshold <= f.sheets; ++threshold) {
    std::vector<uint8_t> reached(size_t(grid.size()), 0);
    std::vector<int32_t> stack;
    for (int32_t v = 0; v < int32_t(grid.size()); ++v)
      if (grid.voxels[v].z() == 0 && f.inverse[size_t(v)] <= threshold) {
        reached[size_t(v)] = 1;
        stack.push_back(v);
      }
    while (!stack.empty()) {
      const int32_t v = stack.back();
      stack.pop_back();
      core::forEachStableNeighbor(grid, v, [&](int32_t n) {
        if (!reached[size_t(n)] && f.inverse[size_t(n)] <= threshold) {
          reached[size_t(n)] = 1;
          stack.push_back(n);
        }
      });
    }
    for (int32_t v = 0; v < int32_t(grid.size()); ++v)
      if (f.inverse[size_t(v)] <= threshold && !reached[size_t(v)])
        return threshold;
  }
  return 0;
}

TEST(PeelingField, WhatRemainsAlwaysRestsOnThePlatform) {
  // A ball held up by a thin leg under its side: the leg lies along the hull of the ball and
  // the plate, so the first sheets take it with the ball's skin and would leave the ball's core
  // floating (Fig. 6(a)); the governed growth would then reach the core only through the leg,
  // long after its threshold. The peel keeps back the leg voxels that hold the core.
  const core::VoxelGrid ball = test::gridOf({24, 24, 26}, kWidth, [](const Eigen::Vector3d& p) {
    const bool leg = (p.head<2>() - Eigen::Vector2d(6.0, 0.0)).norm() <= 1.6 && p.z() <= 12.0;
    return leg || (p - Eigen::Vector3d(0, 0, 12)).norm() <= 7.0;
  });
  const core::Platform platform = test::plateUnder(ball, kWidth);
  core::PeelingOptions loose;
  loose.keepGrounded = false;
  const core::PeelingField cut = core::computePeelingField(ball, platform, loose);
  EXPECT_GT(firstFloatingRegion(ball, cut), 0) << "the stem is peeled before the ball's core";
  const core::PeelingField held = core::computePeelingField(ball, platform);
  EXPECT_GT(held.keptGrounded, 0);
  EXPECT_EQ(firstFloatingRegion(ball, held), 0);
  for (const Shape& shape : kShapes) {
    const core::VoxelGrid grid = shape.make(kWidth);
    const core::PeelingField f = core::computePeelingField(grid, test::plateUnder(grid, kWidth));
    EXPECT_EQ(firstFloatingRegion(grid, f), 0) << shape.name;
  }
}

TEST(Decomposition, SupportsReachWhatTheGreedyFrontMisses) {
  const DefaultModel m;
  const core::PeelingField peeling = core::computePeelingField(m.grid, m.platform);
  core::DecomposeOptions o;
  o.grow.strategy = core::GrowStrategy::Gcfa;
  const core::Decomposition without = core::computeDecomposition(m.grid, m.platform, peeling, o);
  ASSERT_GT(without.growing.missed, 0);
  EXPECT_EQ(without.supportVoxels, 0);
  o.supportMissed = true;
  const core::Decomposition with = core::computeDecomposition(m.grid, m.platform, peeling, o);
  EXPECT_GT(with.supportVoxels, 0);
  EXPECT_EQ(with.missedBeforeSupport, without.growing.missed);
  EXPECT_LT(with.growing.missed, without.growing.missed);
  EXPECT_EQ(with.grid.size(), m.grid.size() + with.supportVoxels);
  int64_t flagged = 0;
  for (uint8_t f : with.grid.flags)
    flagged += (f & core::VoxelGrid::Support) ? 1 : 0;
  EXPECT_EQ(flagged, with.supportVoxels);
  EXPECT_EQ(test::supportFreeViolation(with.grid, with.growing.layer), "");

  // Columns that reach the floor beside the first layer's footprint widen the plate under
  // them: no support voxel stands off the plate, and the plate still holds the old one.
  int64_t besideOld = 0, besideNew = 0;
  for (int32_t v = 0; v < int32_t(with.grid.size()); ++v) {
    if (!(with.grid.flags[size_t(v)] & core::VoxelGrid::Support) || with.grid.voxels[v].z() != 0)
      continue;
    const Eigen::Vector2d c = with.grid.center(v).head<2>();
    besideOld += !m.platform.contains(c);
    for (double dx : {-0.5, 0.5})
      for (double dy : {-0.5, 0.5})
        besideNew += !with.platform.contains(c + with.grid.width * Eigen::Vector2d(dx, dy));
  }
  EXPECT_GT(besideOld, 0) << "the default model's supports reach beside its first layer";
  EXPECT_EQ(besideNew, 0);
  for (const Eigen::Vector2d& p : m.platform.outline)
    EXPECT_TRUE(with.platform.contains(p + 1e-9 * (with.platform.outline[0] - p)));
  EXPECT_GT(with.platform.area(), m.platform.area());

  // A fixed plate does not grow: a column that would stand off it is left out and counted.
  core::Platform fixed = m.platform;
  fixed.automatic = false;
  const core::Decomposition onFixed = core::computeDecomposition(m.grid, fixed, peeling, o);
  EXPECT_GT(onFixed.supportColumnsOffPlate, 0);
  EXPECT_EQ(onFixed.platform.outline, fixed.outline);
  for (int32_t v = 0; v < int32_t(onFixed.grid.size()); ++v) {
    if ((onFixed.grid.flags[size_t(v)] & core::VoxelGrid::Support) &&
        onFixed.grid.voxels[v].z() == 0) {
      EXPECT_TRUE(fixed.contains(onFixed.grid.center(v).head<2>()));
    }
  }
  EXPECT_GT(onFixed.growing.missed, with.growing.missed);
}

TEST(Decomposition, ShadowPreventionReachesWhatTheGreedyFrontMissesOnEveryShape) {
  // Arches, hooks, rings and shells close the greedy front over voxels not yet printed
  // (Fig. 4, Fig. 5); shadow prevention, governed or not, leaves none of them out here.
  for (const Shape& shape : kShapes) {
    const core::VoxelGrid grid = shape.make(kWidth);
    const core::Platform platform = test::plateUnder(grid, kWidth);
    const core::PeelingField peeling = core::computePeelingField(grid, platform);
    const int64_t greedy = grow(grid, platform, peeling, kStrategies[0]).missed;
    for (int s = 1; s < 4; ++s)
      EXPECT_EQ(grow(grid, platform, peeling, kStrategies[s]).missed, 0)
          << shape.name << " " << kStrategies[s].name;
    const bool closes = std::string(shape.name) == "arch" || std::string(shape.name) == "hook" ||
                        std::string(shape.name) == "torus" ||
                        std::string(shape.name) == "hollow_sphere";
    if (closes) {
      EXPECT_GT(greedy, 0) << shape.name;
    }
  }
}
