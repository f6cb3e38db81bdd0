#include "accrete/core/decomposition.h"
#include "accrete/core/geometry.h"
#include "accrete/core/peeling_field.h"
#include "accrete/core/platform.h"
#include "accrete/core/triangle_bins.h"
#include "accrete/core/voxelization.h"
#include "accrete/core/working_surfaces.h"
#include "shapes.h"
#include "trim.h"
#include "voxel_shapes.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace accrete;

namespace {

struct Planned {
  core::TriangleMesh model;
  core::VoxelGrid grid;
  core::Decomposition decomposition;
  core::WorkingSurfaces surfaces;
};

Planned plan(core::TriangleMesh model, core::GrowStrategy strategy,
             core::ContourMethod method = core::ContourMethod::DualContouring,
             core::LayerCalibration calibration = core::LayerCalibration::Measured,
             double maxLayerHeight = -1.0) {
  Planned p;
  p.model = std::move(model);
  core::VoxelizeOptions v;
  v.voxelWidth = 0.8;
  p.grid = core::computeVoxelization(p.model, v);
  const core::Platform platform = core::computePlatform(p.model, 0.8);
  const core::PeelingField peeling = core::computePeelingField(p.grid, platform);
  core::DecomposeOptions d;
  d.grow.strategy = strategy;
  p.decomposition = core::computeDecomposition(p.grid, platform, peeling, d);
  core::SurfaceOptions s;
  s.method = method;
  s.calibration = calibration;
  s.maxLayerHeight = maxLayerHeight;
  p.surfaces =
      core::computeWorkingSurfaces(p.decomposition.grid, p.decomposition.growing, p.model, s);
  return p;
}

// Edges used by one triangle (the boundary) and by more than two.
std::pair<std::vector<int32_t>, int> boundaryAndNonManifold(const core::TriangleMesh& m) {
  std::map<std::pair<int32_t, int32_t>, int> uses;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e)
      ++uses[std::minmax(t[e], t[(e + 1) % 3])];
  std::vector<int32_t> boundary;
  int nonManifold = 0;
  for (const auto& [edge, n] : uses) {
    if (n == 1) {
      boundary.push_back(edge.first);
      boundary.push_back(edge.second);
    }
    nonManifold += n > 2;
  }
  std::sort(boundary.begin(), boundary.end());
  boundary.erase(std::unique(boundary.begin(), boundary.end()), boundary.end());
  return {boundary, nonManifold};
}

double distanceToMesh(const core::TriangleMesh& m, const Eigen::Vector3d& p) {
  double best = 1e300;
  for (const auto& t : m.triangles)
    best = std::min(best, core::squaredDistanceToTriangle(p, m.vertices[t[0]], m.vertices[t[1]],
                                                          m.vertices[t[2]]));
  return std::sqrt(best);
}

} // namespace

class BoxLayers : public ::testing::TestWithParam<core::LayerCalibration> {};

TEST_P(BoxLayers, AreFlatAtTheirHeightsAndOneLayerHeightApart) {
  // 8 x 6 x 6.4 mm at w = 0.8: the greedy front grows it face layer by face layer, so
  // G = k + 1 at the centres of slab k and G(z) = z / w + 1/2 between them. G climbs 1.25 per
  // mm, so the measured calibration puts the default 1 mm layers 1.25 steps of G apart; the
  // paper's puts them one step (0.8 mm) apart.
  const bool measured = GetParam() == core::LayerCalibration::Measured;
  const Planned p = plan(test::placedOnPlatform(test::makeBox({0, 0, 0}, {8, 6, 6.4})),
                         core::GrowStrategy::Gcfa, core::ContourMethod::DualContouring, GetParam());
  ASSERT_EQ(p.decomposition.growing.layers, 8);
  EXPECT_NEAR(p.surfaces.rate.perMm, 1.25, 1e-9);
  EXPECT_DOUBLE_EQ(p.surfaces.rate.perVoxel, 1.0);
  EXPECT_NEAR(p.surfaces.isovalueStep, measured ? 1.25 : 1.0, 1e-9);
  ASSERT_EQ(p.surfaces.layers.size(), measured ? 6u : 8u);
  for (const core::WorkingSurface& s : p.surfaces.layers) {
    const double z = (s.isovalue - 0.5) * 0.8;
    for (const Eigen::Vector3d& v : s.mesh.vertices)
      EXPECT_NEAR(v.z(), z, 1e-6) << "layer " << s.index;
    EXPECT_NEAR(s.area, 8.0 * 6.0, 1e-6) << "layer " << s.index; // trimmed exactly to the box
    EXPECT_EQ(s.regions, 1);
  }
  EXPECT_NEAR(p.surfaces.thickness.mean, measured ? 1.0 : 0.8, 1e-3);
  EXPECT_NEAR(p.surfaces.thickness.ratio, measured ? 1.25 : 1.0, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Calibrations, BoxLayers,
                         ::testing::Values(core::LayerCalibration::Measured,
                                           core::LayerCalibration::Paper),
                         [](const auto& info) { return core::toString(info.param); });

class TrimmedLayers : public ::testing::TestWithParam<int> {};

TEST_P(TrimmedLayers, BoundaryOnTheModelInteriorInsideManifoldAndApart) {
  const core::ContourMethod method = GetParam() == 0 ? core::ContourMethod::DualContouring
                                                     : core::ContourMethod::MarchingTetrahedra;
  // A ring lying on the platform, grown without a voxel missed: every layer's boundary is its
  // cut with the model (holes around missed voxels would end layers inside).
  const Planned p = plan(test::placedOnPlatform(test::makeTorus({0, 0, 0}, 9.0, 3.5, 48, 24)),
                         core::GrowStrategy::Gcfa, method);
  ASSERT_EQ(p.decomposition.growing.missed, 0);
  ASSERT_GT(p.surfaces.layers.size(), 6u);
  double area = 0.0;
  for (const core::WorkingSurface& s : p.surfaces.layers)
    area += s.area;
  EXPECT_LT(p.surfaces.supportArea, 0.05 * area);
  const core::SampledField field =
      core::sampleGrowingField(p.decomposition.grid, p.decomposition.growing);
  for (size_t n = 0; n < p.surfaces.layers.size(); ++n) {
    const core::WorkingSurface& s = p.surfaces.layers[n];
    const auto [boundary, nonManifold] = boundaryAndNonManifold(s.mesh);
    EXPECT_EQ(nonManifold, 0) << "layer " << s.index;
    // On the model's surface: a micrometre at most, which mending a sliver of the cut (a cap's
    // corner moved onto its long edge, a chord of the model) can move the boundary by. The
    // parts over the skin voxels that hold the tube's underside up end at their own edge.
    std::vector<uint8_t> onSupport(s.mesh.vertices.size(), 0);
    for (int32_t t = 0; t < int32_t(s.mesh.triangles.size()); ++t)
      if (s.isSupport(t))
        for (int32_t v : s.mesh.triangles[size_t(t)])
          onSupport[size_t(v)] = 1;
    // A gap filler ends where its gap does, inside the model.
    for (int32_t v : boundary) {
      if (onSupport[size_t(v)] || s.gapFiller)
        continue;
      EXPECT_LE(distanceToMesh(p.model, s.mesh.vertices[size_t(v)]), 1e-3)
          << "layer " << s.index << " of " << p.surfaces.layers.size() << " at "
          << s.mesh.vertices[size_t(v)].transpose() << " winding "
          << core::windingNumber(p.model, s.mesh.vertices[size_t(v)]);
    }
    std::vector<uint8_t> onBoundary(s.mesh.vertices.size(), 0);
    for (int32_t v : boundary)
      onBoundary[size_t(v)] = 1;
    for (size_t v = 0; v < s.mesh.vertices.size(); v += 5) {
      if (onBoundary[v] || onSupport[v])
        continue;
      EXPECT_GT(core::windingNumber(p.model, s.mesh.vertices[v]), 0.5) << "layer " << s.index;
      if (s.gapFiller)
        continue;
      // The layer lies where G is within one unit of its isovalue.
      EXPECT_LE(std::abs(field.interpolate(s.mesh.vertices[v]) - s.isovalue), 1.0)
          << "layer " << s.index;
    }
    if (n + 1 < p.surfaces.layers.size()) {
      EXPECT_FALSE(core::surfacesIntersect(s.mesh, p.surfaces.layers[n + 1].mesh))
          << "layers " << s.index << " and " << s.index + 1;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, TrimmedLayers, ::testing::Values(0, 1),
                         [](const auto& info) { return info.param == 0 ? "dual" : "tetra"; });

TEST(WorkingSurfaces, GovernedGrowthLayersStayManifoldAndInside) {
  // The governed growth climbs G sheet by sheet of the peeling field, faster than one step per
  // voxel; the measured calibration still spaces its layers one layer height (1 mm) apart on
  // average (without the bound, which would thin them where G climbs fast).
  const Planned p =
      plan(test::placedOnPlatform(test::makeHook()), core::GrowStrategy::PgSpGcfa,
           core::ContourMethod::DualContouring, core::LayerCalibration::Measured, 0.0);
  EXPECT_GT(p.surfaces.rate.perVoxel, 1.0);
  ASSERT_GT(p.surfaces.layers.size(), 20u);
  for (const core::WorkingSurface& s : p.surfaces.layers) {
    EXPECT_EQ(boundaryAndNonManifold(s.mesh).second, 0) << "layer " << s.index;
    EXPECT_EQ(int64_t(s.region.size()), int64_t(s.mesh.triangles.size()));
  }
  EXPECT_GT(p.surfaces.thickness.samples, 1000);
  EXPECT_NEAR(p.surfaces.thickness.mean, 1.0, 0.2);

  // A surface the nozzle can ride: neighbouring triangles turn smoothly, none folds back.
  const core::SurfaceFairness& f = p.surfaces.fairness;
  EXPECT_GT(f.interiorEdges, 10000);
  EXPECT_LT(f.p90Deg, 30.0);
  EXPECT_LT(f.p99Deg, 45.0);
  EXPECT_EQ(f.folded, 0) << "of " << f.interiorEdges;
  // Nothing corefinement or the geodesics would choke on.
  EXPECT_GT(f.regions, 20);
  EXPECT_EQ(f.selfIntersecting, 0) << "of " << f.regions;
  EXPECT_EQ(f.degenerate, 0);
}

TEST(WorkingSurfaces, FairnessMeasuresTheTurnAcrossEachInteriorEdge) {
  // A unit square folded along its diagonal by 0, 90 and 160 degrees.
  for (const double fold : {0.0, 90.0, 160.0}) {
    const double a = fold * 3.14159265358979323846 / 180.0;
    core::WorkingSurface s;
    s.mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}};
    // The fourth corner turned about the diagonal (1,0,0)-(0,1,0) by `fold`.
    const Eigen::Vector3d mid(0.5, 0.5, 0.0), out(0.5, 0.5, 0.0); // |out| = sqrt(1/2)
    s.mesh.vertices[3] =
        mid + std::cos(a) * out + std::sin(a) * std::sqrt(0.5) * Eigen::Vector3d::UnitZ();
    s.mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
    const core::SurfaceFairness f = core::measureFairness({s}, 0.1);
    EXPECT_EQ(f.interiorEdges, 1);
    EXPECT_NEAR(f.p50Deg, fold, 1e-3);
    EXPECT_EQ(f.folded, fold > 120.0 ? 1 : 0);
    EXPECT_EQ(f.over30, fold > 30.0 ? 1 : 0);
    EXPECT_EQ(f.degenerate, 0);
  }
}

TEST(WorkingSurfaces, SkinVoxelsHoldingUpAWallAreKeptDownToInteriorMaterial) {
  // Column A (i = 0) is skin: its voxels' centres lie outside the model. Column B (i = 1) is
  // a wall grown sideways off it (G 10 all along), with no voxel on the plate of its own.
  core::VoxelGrid grid = test::gridOf({2, 1, 6}, 1.0, [](const Eigen::Vector3d& p) {
    return !(p.x() > 0.0 && p.z() < 1.0); // no B voxel on the plate
  });
  core::GrowingField growing;
  growing.layer.assign(size_t(grid.size()), 0);
  auto voxel = [&](int i, int k) { return grid.voxelAt({i, 0, k}); };
  for (int k = 0; k < 6; ++k) {
    grid.flags[size_t(voxel(0, k))] = core::VoxelGrid::Boundary;
    growing.layer[size_t(voxel(0, k))] = k + 1;
    if (k > 0) {
      grid.flags[size_t(voxel(1, k))] = core::VoxelGrid::Boundary | core::VoxelGrid::Interior;
      growing.layer[size_t(voxel(1, k))] = 10;
    }
  }
  growing.layers = 10;
  // Every B voxel rests on skin alone: the whole column down to the plate is kept.
  std::vector<int32_t> all;
  for (int k = 0; k < 6; ++k)
    all.push_back(voxel(0, k));
  EXPECT_EQ(core::loadBearingSkin(grid, growing), all);
  // With A's third voxel inside the model, B's lower voxels rest on material: the skin kept
  // is what B's upper voxels need, down to the voxel that rests on A's inside one, and what
  // that one rests on (skin only) down to the plate.
  grid.flags[size_t(voxel(0, 2))] |= core::VoxelGrid::Interior;
  EXPECT_EQ(
      core::loadBearingSkin(grid, growing),
      (std::vector<int32_t>{voxel(0, 0), voxel(0, 1), voxel(0, 3), voxel(0, 4), voxel(0, 5)}));
  // A wall with an earlier neighbour inside the model needs no skin.
  for (int k = 0; k < 6; ++k)
    grid.flags[size_t(voxel(0, k))] |= core::VoxelGrid::Interior;
  EXPECT_TRUE(core::loadBearingSkin(grid, growing).empty());
}

TEST(WorkingSurfaces, TheHooksLoadBearingSkinIsKeptAsSupport) {
  // The hook's arch has walls that grow sideways off the skin (see loadBearingSkin): the
  // layers keep their parts over it, outside the model, as support; without, they keep none.
  const auto hook = test::placedOnPlatform(test::makeHook());
  const Planned p = plan(hook, core::GrowStrategy::PgSpGcfa);
  ASSERT_GT(p.surfaces.bearingSkinVoxels, 0);
  EXPECT_GT(p.surfaces.supportArea, 0.0);
  const std::vector<int32_t> skin =
      core::loadBearingSkin(p.decomposition.grid, p.decomposition.growing);
  EXPECT_EQ(int64_t(skin.size()), p.surfaces.bearingSkinVoxels);
  std::vector<Eigen::Vector3i> cells;
  for (int32_t v : skin) {
    EXPECT_FALSE(p.decomposition.grid.flags[size_t(v)] & core::VoxelGrid::Interior);
    cells.push_back(p.decomposition.grid.voxels[size_t(v)]);
  }
  // Every support face lies within the kept voxels' cells (their 1/2 level) or outside the
  // model by less than a hair (the cut along its surface).
  int64_t supportFaces = 0;
  for (const core::WorkingSurface& s : p.surfaces.layers)
    for (int32_t t = 0; t < int32_t(s.mesh.triangles.size()); ++t) {
      if (!s.isSupport(t))
        continue;
      ++supportFaces;
      const auto& f = s.mesh.triangles[size_t(t)];
      const Eigen::Vector3d c =
          (s.mesh.vertices[f[0]] + s.mesh.vertices[f[1]] + s.mesh.vertices[f[2]]) / 3.0;
      const Eigen::Vector3i cell = p.decomposition.grid.cellOf(c);
      EXPECT_TRUE(std::any_of(cells.begin(), cells.end(), [&](const Eigen::Vector3i& k) {
        return (k - cell).cwiseAbs().maxCoeff() <= 1;
      })) << c.transpose();
    }
  EXPECT_GT(supportFaces, 0);
  core::SurfaceOptions off;
  off.bearingSkin = false;
  const core::WorkingSurfaces without =
      core::computeWorkingSurfaces(p.decomposition.grid, p.decomposition.growing, p.model, off);
  EXPECT_EQ(without.bearingSkinVoxels, 0);
  EXPECT_EQ(without.supportArea, 0.0);
}

TEST(WorkingSurfaces, IsovaluesFollowEquationTwoFromTheFirstVoxels) {
  EXPECT_NEAR(core::isovalueOf(1, 1.0), 1.0, 2e-3); // through the first layer's centres
  EXPECT_NEAR(core::isovalueOf(3, 1.0), 3.0, 2e-3);
  EXPECT_DOUBLE_EQ(core::isovalueOf(2, 0.8), 0.5 + 1.5 * 0.8);
  EXPECT_NE(core::isovalueOf(2, 1.0), 2.0); // never exactly on a sample
}

namespace {

// The distance from every vertex of each surface inside the model to the surfaces before it or
// the plate (z = 0), measured on the trimmed surfaces; sorted.
std::vector<double> restingDistances(const Planned& p) {
  std::vector<double> out;
  core::TriangleBins earlier(1.6);
  for (const core::WorkingSurface& s : p.surfaces.layers) {
    for (const Eigen::Vector3d& v : s.mesh.vertices)
      out.push_back(std::min(std::max(0.0, v.z()), earlier.distance(v)));
    earlier.insert(s.mesh);
  }
  std::sort(out.begin(), out.end());
  return out;
}

} // namespace

TEST(BoundedSpacing, SurfacesWhereGClimbsUnevenlyStayWithinTheMaximum) {
  // The hook's arch: the governed growth climbs G three times faster in some places than in
  // others, so one isovalue step leaves layers far apart where it climbs slowly. Bounded, no
  // surface lies farther than 1.25 layer heights from what is below it.
  const auto hook = test::placedOnPlatform(test::makeHook());
  const Planned bounded = plan(hook, core::GrowStrategy::PgSpGcfa);
  const Planned uniform =
      plan(hook, core::GrowStrategy::PgSpGcfa, core::ContourMethod::DualContouring,
           core::LayerCalibration::Measured, 0.0);
  const double h = 1.0; // the default: 1.25 w
  EXPECT_DOUBLE_EQ(bounded.surfaces.maxLayerHeight, 1.25 * h);
  EXPECT_DOUBLE_EQ(uniform.surfaces.maxLayerHeight, 0.0);
  const std::vector<double> a = restingDistances(bounded), b = restingDistances(uniform);
  ASSERT_GT(a.size(), 1000u);
  auto share = [](const std::vector<double>& d, double limit) {
    return double(d.end() - std::upper_bound(d.begin(), d.end(), limit)) / double(d.size());
  };
  // Unbounded, the arch's layers stand far apart (the test would catch a bound that does
  // nothing). Bounded, what passes the bound is where no step can help: a region whose G
  // starts above a jump of the field (counted as unbounded), and vertices on the model's
  // surface where a trimmed layer ends beyond the one below (about 0.5 % together).
  EXPECT_GT(share(b, 1.5 * h), 0.05);
  EXPECT_LT(share(a, 1.25 * h), 0.008);
  EXPECT_LT(share(a, 1.5 * h), 0.006);
  EXPECT_GT(bounded.surfaces.unboundedVertices, 0);
  // The bound costs layers, none of them out of order.
  EXPECT_GT(bounded.surfaces.layers.size(), uniform.surfaces.layers.size());
  EXPECT_GT(bounded.surfaces.layersThinned, 0);
  for (size_t n = 1; n < bounded.surfaces.layers.size(); ++n) {
    const core::WorkingSurface& s = bounded.surfaces.layers[n];
    // A gap filler's isovalues are both the previous one of the layer it leads up to.
    if (s.gapFiller) {
      EXPECT_EQ(s.isovalue, s.previousIsovalue);
      continue;
    }
    EXPECT_GT(s.isovalue, s.previousIsovalue);
    EXPECT_LE(s.isovalue - s.previousIsovalue, bounded.surfaces.isovalueStep + 1e-9);
    if (s.index == bounded.surfaces.layers[n - 1].index + 1) {
      EXPECT_DOUBLE_EQ(s.previousIsovalue, bounded.surfaces.layers[n - 1].isovalue);
    }
  }
  // What the report says of the spacing agrees with the surfaces.
  EXPECT_NEAR(bounded.surfaces.thickness.maxAllowed, 1.25 * h, 1e-12);
  EXPECT_LT(bounded.surfaces.thickness.beyondMax, 0.01);
  EXPECT_LT(bounded.surfaces.thickness.p95, 1.25 * h);
}

TEST(BoundedSpacing, RegularFieldKeepsItsNominalLayers) {
  // G climbing evenly (a box grown face layer by face layer): the bound changes nothing.
  const auto box = test::placedOnPlatform(test::makeBox({0, 0, 0}, {8, 6, 6.4}));
  const Planned bounded = plan(box, core::GrowStrategy::Gcfa);
  const Planned uniform = plan(box, core::GrowStrategy::Gcfa, core::ContourMethod::DualContouring,
                               core::LayerCalibration::Measured, 0.0);
  ASSERT_EQ(bounded.surfaces.layers.size(), uniform.surfaces.layers.size());
  EXPECT_EQ(bounded.surfaces.layersThinned, 0);
  for (size_t n = 0; n < bounded.surfaces.layers.size(); ++n) {
    EXPECT_DOUBLE_EQ(bounded.surfaces.layers[n].isovalue, uniform.surfaces.layers[n].isovalue);
    EXPECT_EQ(bounded.surfaces.layers[n].mesh.triangles.size(),
              uniform.surfaces.layers[n].mesh.triangles.size());
  }
}

TEST(BoundedSpacing, BandedContourIsTheWholeGridsContour) {
  // The spacing contours only the samples near each isovalue; the surfaces must be the ones a
  // scan of the whole grid gives.
  const Planned p =
      plan(test::placedOnPlatform(test::makeHook()), core::GrowStrategy::PgSpGcfa,
           core::ContourMethod::DualContouring, core::LayerCalibration::Measured, 0.0);
  const Planned q = plan(test::placedOnPlatform(test::makeHook()), core::GrowStrategy::PgSpGcfa,
                         core::ContourMethod::DualContouring, core::LayerCalibration::Measured,
                         1e6); // bounded, but never cut: the same isovalues, banded
  ASSERT_EQ(p.surfaces.layers.size(), q.surfaces.layers.size());
  EXPECT_EQ(q.surfaces.layersThinned, 0);
  for (size_t n = 0; n < p.surfaces.layers.size(); ++n) {
    ASSERT_DOUBLE_EQ(p.surfaces.layers[n].isovalue, q.surfaces.layers[n].isovalue);
    EXPECT_EQ(p.surfaces.layers[n].mesh.vertices, q.surfaces.layers[n].mesh.vertices);
    EXPECT_EQ(p.surfaces.layers[n].mesh.triangles, q.surfaces.layers[n].mesh.triangles);
  }
}

namespace {

// A block of voxels grown by a planar front with normal n: G = 1 + floor(n . centre / w), the
// whole layers a growth along n gives, terraced wherever n is not along an axis.
void tiltedFront(const Eigen::Vector3d& n, core::VoxelGrid& grid, core::GrowingField& growing) {
  grid.width = 0.8;
  grid.dims = Eigen::Vector3i(28, 28, 24);
  grid.cellToVoxel.assign(size_t(grid.cellCount()), -1);
  for (int k = 0; k < grid.dims.z(); ++k)
    for (int j = 0; j < grid.dims.y(); ++j)
      for (int i = 0; i < grid.dims.x(); ++i) {
        grid.cellToVoxel[size_t(grid.linearIndex({i, j, k}))] = int32_t(grid.voxels.size());
        grid.voxels.emplace_back(i, j, k);
        grid.flags.push_back(core::VoxelGrid::Interior);
      }
  growing.layer.clear();
  for (size_t v = 0; v < grid.voxels.size(); ++v)
    growing.layer.push_back(1 + int32_t(std::floor(n.dot(grid.center(int32_t(v))) / grid.width)));
  growing.layers = *std::max_element(growing.layer.begin(), growing.layer.end());
}

// The largest distance of the vertices well inside the block from their least-squares plane,
// and that plane's normal.
double offPlane(const core::TriangleMesh& m, const core::VoxelGrid& grid, Eigen::Vector3d& normal) {
  std::vector<Eigen::Vector3d> inner;
  const Eigen::Vector3d lo = grid.cellCenter({5, 5, 5}),
                        hi = grid.cellCenter(grid.dims.array() - 6);
  for (const Eigen::Vector3d& v : m.vertices)
    if ((v.array() > lo.array()).all() && (v.array() < hi.array()).all())
      inner.push_back(v);
  if (inner.size() < 50)
    return 1e300;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : inner)
    mean += v / double(inner.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& v : inner)
    scatter += (v - mean) * (v - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  normal = solver.eigenvectors().col(0);
  double worst = 0.0;
  for (const Eigen::Vector3d& v : inner)
    worst = std::max(worst, std::abs(normal.dot(v - mean)));
  return worst;
}

} // namespace

TEST(WorkingSurfaces, TiltedPlanarFrontGivesAPlane) {
  // G steps by whole layers, so contoured as grown a tilted front gives voxel terraces; relaxed
  // within its layers it gives the plane the front is, and the Hermite normals are its normal.
  for (const Eigen::Vector3d& tilt :
       {Eigen::Vector3d(0.34, 0.0, 0.94), Eigen::Vector3d(0.5, 0.0, 0.87),
        Eigen::Vector3d(0.3, 0.45, 0.84), Eigen::Vector3d(0.7, 0.1, 0.7)}) {
    const Eigen::Vector3d n = tilt.normalized();
    core::VoxelGrid grid;
    core::GrowingField growing;
    tiltedFront(n, grid, growing);
    const double g = 0.5 * (1 + growing.layers) - 0.3;
    const core::TriangleMesh terraced = core::contourIsosurface(
        core::sampleGrowingField(grid, growing, 0), g, core::ContourMethod::DualContouring);
    const core::TriangleMesh relaxed = core::contourIsosurface(
        core::sampleGrowingField(grid, growing), g, core::ContourMethod::DualContouring);
    Eigen::Vector3d normal;
    EXPECT_GT(offPlane(terraced, grid, normal), 0.2) << n.transpose();
    EXPECT_LT(offPlane(relaxed, grid, normal), 0.05) << n.transpose();
    EXPECT_GT(std::abs(normal.dot(n)), std::cos(1.0 * 3.14159265358979323846 / 180.0))
        << n.transpose();
    core::WorkingSurface s;
    s.mesh = relaxed;
    EXPECT_EQ(core::measureFairness({s}, grid.width).folded, 0);
  }
}

TEST(WorkingSurfaces, AOneVoxelStepInGGivesNoFold) {
  // Flat layers with a step of one voxel across the block (the front one layer ahead on one
  // side): the surfaces ramp over the step instead of folding around its edge.
  for (const int relax : {0, core::kRelaxIterations}) {
    core::VoxelGrid grid;
    core::GrowingField growing;
    tiltedFront(Eigen::Vector3d::UnitZ(), grid, growing);
    for (size_t v = 0; v < grid.voxels.size(); ++v)
      growing.layer[v] += grid.voxels[v].x() >= grid.dims.x() / 2 ? 1 : 0;
    growing.layers += 1;
    const core::SampledField field = core::sampleGrowingField(grid, growing, relax);
    core::WorkingSurface s;
    for (const double g : {6.7, 10.2, 14.5}) {
      s.mesh = core::contourIsosurface(field, g, core::ContourMethod::DualContouring);
      const core::SurfaceFairness f = core::measureFairness({s}, grid.width);
      EXPECT_GT(f.interiorEdges, 1000);
      EXPECT_EQ(f.folded, 0) << "g " << g << " relaxed " << relax;
      if (relax > 0) {
        EXPECT_LT(f.p99Deg, 45.0) << "g " << g;
      }
      // Within the layer it belongs to: half a step either side of the isovalue at most.
      for (const Eigen::Vector3d& p : s.mesh.vertices) {
        if (const double at = field.interpolate(p); std::isfinite(at)) {
          EXPECT_NEAR(at, g, 0.5);
        }
      }
    }
  }
}

TEST(WorkingSurfaces, TrianglesCrossingTheirOwnRegionAreDropped) {
  // A strip with a flap on its end folded up and back down through it: one region, since the
  // flap joins the strip along an edge.
  core::TriangleMesh m;
  m.vertices = {{0, 0, 0}, {2, 0, 0}, {4, 0, 0},     {0, 1, 0},
                {2, 1, 0}, {4, 1, 0}, {2, 0.5, 1.0}, {1, 0.5, -1.0}};
  m.triangles = {{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}, {5, 2, 6}};
  std::vector<uint8_t> flags(m.triangles.size(), 0);
  auto noneLeft = [](const core::CrossingRemoval& r) {
    return std::count(r.crossing.begin(), r.crossing.end(), 1) == 0;
  };
  // Folded up only, it crosses nothing: nothing is dropped.
  core::TriangleMesh clean = m;
  const core::CrossingRemoval untouched = core::removeCrossings(clean, flags);
  EXPECT_EQ(untouched.removed, 0);
  EXPECT_TRUE(noneLeft(untouched));
  EXPECT_EQ(untouched.regions, 1);
  EXPECT_EQ(clean.triangles.size(), 5u);

  m.triangles.push_back({2, 7, 6}); // and back down through the strip
  flags.assign(m.triangles.size(), 0);
  core::WorkingSurface before;
  before.mesh = m;
  ASSERT_EQ(core::measureFairness({before}, 0.8).selfIntersecting, 1);
  const core::CrossingRemoval dropped = core::removeCrossings(m, flags);
  EXPECT_GE(dropped.removed, 2);
  EXPECT_TRUE(noneLeft(dropped));
  EXPECT_EQ(flags.size(), m.triangles.size());
  EXPECT_EQ(dropped.region.size(), m.triangles.size());
  ASSERT_FALSE(m.triangles.empty());
  core::WorkingSurface after;
  after.mesh = m;
  EXPECT_EQ(core::measureFairness({after}, 0.8).selfIntersecting, 0);
}

TEST(WorkingSurfaces, ARegionCrossingItselfIsCaught) {
  // Two strips of one region: flat, then with a flap through the first strip. Fans meeting
  // at one point (a pinch split into two copies of the vertex) do not cross.
  core::WorkingSurface s;
  s.mesh.vertices = {{0, 0, 0}, {4, 0, 0},  {4, 1, 0}, {0, 1, 0}, // a flat strip
                     {0, 1, 0}, {-1, 2, 0}, {1, 2, 0}};           // a fan pinched at (0, 1, 0)
  s.mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 6, 5}};
  s.region = {0, 0, 0};
  s.regions = 1;
  core::SurfaceFairness f = core::measureFairness({s}, 0.8);
  EXPECT_EQ(f.regions, 1);
  EXPECT_EQ(f.selfIntersecting, 0);

  // The fan turned down through the strip.
  s.mesh.vertices[5] = {2.0, 0.5, -1.0};
  s.mesh.vertices[6] = {2.0, 0.5, 1.0};
  s.mesh.vertices[4] = {1.0, 0.5, 0.0};
  f = core::measureFairness({s}, 0.8);
  EXPECT_EQ(f.selfIntersecting, 1);
  ASSERT_EQ(f.selfIntersectingAt.size(), 1u);
  EXPECT_EQ(f.selfIntersectingAt[0].first, s.index);

  // In a region of its own, the flap crosses nothing of its own region.
  s.region = {0, 0, 1};
  s.regions = 2;
  f = core::measureFairness({s}, 0.8);
  EXPECT_EQ(f.regions, 2);
  EXPECT_EQ(f.selfIntersecting, 0);
}

namespace {

// Numbers in [0, 1) from a fixed seed (a 64-bit linear congruential generator): the same points
// on every platform.
struct Uniform {
  explicit Uniform(uint64_t seed) : state(seed) {}
  double operator()() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(uint64_t(1) << 53);
  }
  uint64_t state;
};

} // namespace

TEST(TriangleBins, WithinTellsWhatTheNearestTells) {
  // A torus's triangles in five tags, and points around it at several radii.
  const core::TriangleMesh torus = test::makeTorus({0, 0, 5}, 6.0, 2.0);
  core::TriangleBins bins(1.6);
  for (int32_t tag = 0; tag < 5; ++tag) {
    core::TriangleMesh part;
    part.vertices = torus.vertices;
    for (size_t t = size_t(tag); t < torus.triangles.size(); t += 5)
      part.triangles.push_back(torus.triangles[t]);
    bins.insert(part, tag);
  }
  Uniform uniform(12345);
  int64_t near = 0, far = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d p(-10.0 + 20.0 * uniform(), -10.0 + 20.0 * uniform(),
                            1.0 + 8.0 * uniform());
    for (const double radius : {0.3, 1.25, 3.0})
      for (const auto& [below, from] : {std::pair<int32_t, int32_t>{5, 0}, {3, 1}, {1, 0}}) {
        const double d = bins.nearest(p, below, from, 4).distance;
        const bool within = bins.within(p, radius, below, from);
        ASSERT_EQ(within, d <= radius) << p.transpose() << " radius " << radius << " tags " << from
                                       << " to " << below << ": nearest " << d;
        (within ? near : far) += 1;
      }
  }
  EXPECT_GT(near, 5000);
  EXPECT_GT(far, 5000);
}

TEST(ModelInside, AgreesWithTheWindingNumber) {
  const core::TriangleMesh torus = test::makeTorus({0, 0, 5}, 6.0, 2.0);
  const core::cgal::ModelInside inside(torus);
  core::TriangleBins bins(1.6);
  bins.insert(torus);
  Uniform uniform(99);
  int64_t in = 0, out = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(-9.0 + 18.0 * uniform(), -9.0 + 18.0 * uniform(),
                            2.0 + 6.0 * uniform());
    if (bins.nearest(p, std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min(), 8)
            .distance < 1e-3)
      continue; // on the surface either answer is right
    const bool expected = core::windingNumber(torus, p) > 0.5;
    ASSERT_EQ(inside(p), expected) << p.transpose();
    (expected ? in : out) += 1;
  }
  EXPECT_GT(in, 300);
  EXPECT_GT(out, 300);
}
