#include "accrete/render/scene.h"

#include "synthetic.h"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <set>
#include <stdexcept>

namespace {

using namespace accrete;
using render::VoxelFace;
using render::VoxelLayer;

core::VoxelGrid gridOf(const Eigen::Vector3i& dims, std::initializer_list<Eigen::Vector3i> cells) {
  const std::set<std::array<int, 3>> solid = [&] {
    std::set<std::array<int, 3>> s;
    for (const auto& c : cells)
      s.insert({c.x(), c.y(), c.z()});
    return s;
  }();
  return synthetic::voxelGrid(dims, 1.0, [&](int i, int j, int k) {
    return solid.count({i, j, k}) > 0;
  });
}

size_t faceCount(const core::VoxelGrid& grid) {
  return render::exposedFaces(grid).size();
}

TEST(ExposedFaces, SingleVoxelHasSix) {
  EXPECT_EQ(faceCount(gridOf({1, 1, 1}, {{0, 0, 0}})), 6u);
  EXPECT_EQ(faceCount(gridOf({3, 3, 3}, {{1, 1, 1}})), 6u);
  const auto faces = render::exposedFaces(gridOf({3, 3, 3}, {{1, 1, 1}}));
  for (uint16_t d = 0; d < 6; ++d)
    EXPECT_EQ(faces[d].direction, d);
}

TEST(ExposedFaces, BlockOfEightHasTwentyFour) {
  EXPECT_EQ(faceCount(synthetic::voxelGrid({2, 2, 2}, 1.0, [](int, int, int) { return true; })),
            24u);
  // The same block in a larger grid, away from the grid's border.
  EXPECT_EQ(faceCount(synthetic::voxelGrid({4, 4, 4}, 1.0,
                                           [](int i, int j, int k) {
                                             return i >= 1 && i < 3 && j >= 1 && j < 3 && k >= 1 &&
                                                    k < 3;
                                           })),
            24u);
}

TEST(ExposedFaces, ShapesCountSharedFacesOnce) {
  // L of three voxels in a plane: 3 * 6 faces less 2 shared pairs.
  EXPECT_EQ(faceCount(gridOf({2, 2, 1}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})), 14u);
  // A 3D L (a column with a foot): 4 voxels, 3 shared pairs.
  EXPECT_EQ(faceCount(gridOf({2, 1, 3}, {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 0, 2}})), 18u);
  // Voxels touching along an edge only share no face.
  EXPECT_EQ(faceCount(gridOf({2, 2, 1}, {{0, 0, 0}, {1, 1, 0}})), 12u);
  // A hollow 3x3x3 cube: 54 outer faces and the 6 faces around the cavity.
  EXPECT_EQ(faceCount(synthetic::voxelGrid(
                {3, 3, 3}, 1.0, [](int i, int j, int k) { return !(i == 1 && j == 1 && k == 1); })),
            60u);
  // A row of 5: 5 * 6 - 2 * 4.
  EXPECT_EQ(faceCount(synthetic::voxelGrid({5, 1, 1}, 1.0, [](int, int, int) { return true; })),
            22u);
}

TEST(ExposedFaces, EmptyGrid) {
  EXPECT_EQ(faceCount(synthetic::voxelGrid({3, 3, 3}, 1.0, [](int, int, int) { return false; })),
            0u);
  EXPECT_EQ(faceCount(core::VoxelGrid{}), 0u);
}

TEST(ExposedFaces, MaskedOutNeighboursExposeFaces) {
  const core::VoxelGrid row =
      synthetic::voxelGrid({3, 1, 1}, 1.0, [](int, int, int) { return true; });
  const std::vector<uint8_t> firstOnly = {1, 0, 0};
  EXPECT_EQ(render::exposedFaces(row, firstOnly).size(), 6u);
  const std::vector<uint8_t> ends = {1, 0, 1};
  EXPECT_EQ(render::exposedFaces(row, ends).size(), 12u);
  const std::vector<uint8_t> wrongSize = {1, 0};
  EXPECT_THROW(render::exposedFaces(row, wrongSize), std::invalid_argument);
}

TEST(ExposedFaces, MatchesBruteForceOnRandomGrids) {
  std::mt19937 random(12345);
  for (int round = 0; round < 20; ++round) {
    const Eigen::Vector3i dims(1 + int(random() % 9), 1 + int(random() % 9), 1 + int(random() % 9));
    const double fill = 0.2 + 0.6 * (random() % 100) / 100.0;
    std::vector<uint8_t> occupied(size_t(dims.prod()));
    for (auto& o : occupied)
      o = (random() % 1000) < fill * 1000;
    const core::VoxelGrid grid = synthetic::voxelGrid(dims, 0.5, [&](int i, int j, int k) {
      return occupied[size_t(i + dims.x() * (j + dims.y() * k))] != 0;
    });
    std::vector<int32_t> faceVoxels;
    const auto faces = render::exposedFaces(grid, {}, &faceVoxels);
    ASSERT_EQ(faces.size(), faceVoxels.size());

    const Eigen::Vector3i steps[6] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                      {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
    size_t expected = 0;
    std::set<std::array<int, 4>> expectedFaces;
    for (int32_t v = 0; v < int32_t(grid.size()); ++v)
      for (int d = 0; d < 6; ++d)
        if (grid.voxelAt(grid.voxels[size_t(v)] + steps[d]) < 0) {
          ++expected;
          const auto& c = grid.voxels[size_t(v)];
          expectedFaces.insert({c.x(), c.y(), c.z(), d});
        }
    EXPECT_EQ(faces.size(), expected);
    for (size_t f = 0; f < faces.size(); ++f) {
      const VoxelFace& face = faces[f];
      EXPECT_TRUE(expectedFaces.count({face.i, face.j, face.k, face.direction}));
      EXPECT_EQ(grid.voxels[size_t(faceVoxels[f])], Eigen::Vector3i(face.i, face.j, face.k));
    }
  }
}

TEST(VoxelLayer, ScalarsAreSeparateFromGeometry) {
  const core::VoxelGrid grid = synthetic::pyramidGrid();
  VoxelLayer layer = VoxelLayer::buildByHeight(grid);
  EXPECT_EQ(layer.voxelCount(), grid.size());
  EXPECT_EQ(layer.faces().size(), layer.faceScalars().size());
  EXPECT_FLOAT_EQ(layer.range.min, 1.0f); // centre of the bottom layer, w = 2
  EXPECT_GT(layer.range.max, layer.range.min);
  for (size_t f = 0; f < layer.faces().size(); ++f)
    EXPECT_FLOAT_EQ(layer.faceScalars()[f], float(grid.width * (layer.faces()[f].k + 0.5)));

  const uint64_t geometry = layer.geometryGeneration(), scalars = layer.scalarGeneration();
  std::vector<float> index(size_t(grid.size()));
  for (size_t v = 0; v < index.size(); ++v)
    index[v] = float(v);
  layer.setScalars(index);
  EXPECT_EQ(layer.geometryGeneration(), geometry);
  EXPECT_NE(layer.scalarGeneration(), scalars);
  for (size_t f = 0; f < layer.faces().size(); ++f)
    EXPECT_EQ(layer.faceScalars()[f], float(layer.faceVoxels()[f]));

  EXPECT_THROW(layer.setScalars(std::vector<float>(3)), std::invalid_argument);
  EXPECT_THROW(VoxelLayer::build(grid, std::vector<float>(3), {}), std::invalid_argument);
}

TEST(VoxelLayer, BoundsCoverTheDrawnVoxels) {
  const core::VoxelGrid grid = gridOf({4, 4, 4}, {{1, 2, 0}, {2, 2, 3}});
  const VoxelLayer layer = VoxelLayer::buildByHeight(grid);
  const Eigen::Vector3f origin = grid.origin.cast<float>();
  EXPECT_TRUE(layer.bounds().min().isApprox(origin + Eigen::Vector3f(1, 2, 0)));
  EXPECT_TRUE(layer.bounds().max().isApprox(origin + Eigen::Vector3f(3, 3, 4)));
}

TEST(VoxelLayer, RejectsGridsTooLargeToDraw) {
  core::VoxelGrid grid;
  grid.dims = {70000, 1, 1};
  grid.width = 1.0;
  grid.cellToVoxel.assign(70000, -1);
  EXPECT_THROW(render::exposedFaces(grid), std::invalid_argument);
}

TEST(FiniteRange, IgnoresNonFiniteValues) {
  const std::vector<float> values = {3.0f, std::nanf(""), -2.0f, INFINITY, 7.5f};
  const auto range = render::finiteRange(values);
  EXPECT_EQ(range.min, -2.0f);
  EXPECT_EQ(range.max, 7.5f);
  const auto fallback = render::finiteRange(std::vector<float>{std::nanf("")});
  EXPECT_EQ(fallback.min, 0.0f);
  EXPECT_EQ(fallback.max, 1.0f);
}

TEST(MeshLayer, FlatAndSmoothGeometry) {
  const core::TriangleMesh box = synthetic::box({0, 0, 0}, {1, 2, 3});
  const render::MeshLayer flat(box, render::Shading::Flat);
  EXPECT_EQ(flat.geometry().vertexCount(), 36);
  EXPECT_EQ(flat.geometry().indices.size(), 36u);
  const render::MeshLayer smooth(box, render::Shading::Smooth);
  EXPECT_EQ(smooth.geometry().vertexCount(), 8);
  EXPECT_EQ(smooth.geometry().indices.size(), 36u);
  EXPECT_TRUE(flat.geometry().bounds.max().isApprox(Eigen::Vector3f(1, 2, 3)));
  EXPECT_NE(flat.geometry().generation, smooth.geometry().generation);

  // Flat normals are the faces' unit normals; smooth ones point away from the centre.
  const auto& v = flat.geometry().vertices;
  for (size_t i = 0; i < v.size(); i += 6)
    EXPECT_NEAR(Eigen::Vector3f(v[i + 3], v[i + 4], v[i + 5]).norm(), 1.0f, 1e-5f);
  const auto& s = smooth.geometry().vertices;
  const Eigen::Vector3f centre(0.5f, 1.0f, 1.5f);
  for (size_t i = 0; i < s.size(); i += 6)
    EXPECT_GT(Eigen::Vector3f(s[i + 3], s[i + 4], s[i + 5])
                  .dot(Eigen::Vector3f(s[i], s[i + 1], s[i + 2]) - centre),
              0.0f);

  core::TriangleMesh broken = box;
  broken.triangles.push_back({0, 1, 99});
  EXPECT_THROW(render::MeshLayer{broken}, std::invalid_argument);
}

TEST(PlatformLayer, ExtrudedOutline) {
  const render::PlatformLayer platform(synthetic::rectanglePlatform(10, 5, 2.5));
  // Top and bottom: 2 triangles each; 4 sides of 2 triangles.
  EXPECT_EQ(platform.geometry().indices.size(), 3u * 12u);
  EXPECT_TRUE(platform.geometry().bounds.min().isApprox(Eigen::Vector3f(-10, -5, -2.5f)));
  EXPECT_TRUE(platform.geometry().bounds.max().isApprox(Eigen::Vector3f(10, 5, 0)));
  // Every triangle winds counter-clockwise around its stored (outward) normal.
  const auto& v = platform.geometry().vertices;
  const auto& idx = platform.geometry().indices;
  auto position = [&](uint32_t i) { return Eigen::Vector3f(v[6 * i], v[6 * i + 1], v[6 * i + 2]); };
  for (size_t t = 0; t < idx.size(); t += 3) {
    const Eigen::Vector3f n(v[6 * idx[t] + 3], v[6 * idx[t] + 4], v[6 * idx[t] + 5]);
    const Eigen::Vector3f a = position(idx[t]), b = position(idx[t + 1]), c = position(idx[t + 2]);
    EXPECT_GT((b - a).cross(c - a).dot(n), 0.0f) << "triangle " << t / 3;
  }
  EXPECT_TRUE(render::PlatformLayer(core::Platform{}).geometry().indices.empty());
}

TEST(Scene, BoundsOfVisibleLayers) {
  render::Scene scene;
  EXPECT_TRUE(scene.bounds().isEmpty());
  scene.platform = render::PlatformLayer(synthetic::rectanglePlatform(50, 50));
  scene.meshes.emplace_back(synthetic::box({0, 0, 0}, {10, 10, 80}));
  EXPECT_FLOAT_EQ(scene.bounds().max().z(), 80.0f);
  EXPECT_FLOAT_EQ(scene.bounds().min().x(), -50.0f);
  scene.meshes[0].visible = false;
  EXPECT_FLOAT_EQ(scene.bounds().max().z(), 0.0f);
}

TEST(Generation, IdsAreUnique) {
  const uint64_t a = render::newGeneration(), b = render::newGeneration();
  EXPECT_NE(a, b);
  EXPECT_GT(a, 0u);
}

} // namespace
