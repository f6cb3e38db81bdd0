#include "accrete/core/errors.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/ply.h"
#include "accrete/core/working_surfaces.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>

using namespace accrete;

TEST(Ply, RoundTripsEveryColumnTypeAndTriangles) {
  test::TempDir dir("ply");
  core::PlyElement v{"vertex", 3, {}, {}};
  v.properties = {{"x", std::vector<float>{1.5f, -2.0f, 3.25f}},
                  {"g", std::vector<double>{0.1, 0.2, 1e300}},
                  {"i", std::vector<int32_t>{-7, 0, 2147483647}},
                  {"flag", std::vector<uint8_t>{0, 1, 255}}};
  core::PlyElement f{"face", 1, {}, {{0, 1, 2}}};
  core::writePly({{"hello world"}, {v, f}}, dir / "t.ply");

  const core::PlyFile read = core::readPly(dir / "t.ply");
  ASSERT_EQ(read.comments, std::vector<std::string>{"hello world"});
  const core::PlyElement* rv = read.find("vertex");
  ASSERT_NE(rv, nullptr);
  EXPECT_EQ(rv->count, 3);
  EXPECT_EQ(core::plyColumnAsDouble(*rv, "x", "t"), (std::vector<double>{1.5, -2.0, 3.25}));
  EXPECT_EQ(std::get<std::vector<double>>(rv->properties[1].values)[2], 1e300);
  EXPECT_EQ(std::get<std::vector<int32_t>>(rv->properties[2].values)[2], 2147483647);
  EXPECT_EQ(std::get<std::vector<uint8_t>>(rv->properties[3].values)[2], 255);
  ASSERT_NE(read.find("face"), nullptr);
  EXPECT_EQ(read.find("face")->triangles[0], (std::array<int32_t, 3>{0, 1, 2}));
  EXPECT_THROW(core::plyColumnAsDouble(*rv, "nope", "t"), core::Error);
}

TEST(Ply, TruncatedFileIsAnError) {
  test::TempDir dir("ply");
  core::PlyElement v{"vertex", 1000, {}, {}};
  v.properties = {{"x", std::vector<double>(1000, 1.0)}};
  core::writePly({{}, {v}}, dir / "t.ply");
  std::ifstream in(dir / "t.ply", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.ply", std::ios::binary) << bytes.substr(0, bytes.size() - 9);
  EXPECT_THROW(core::readPly(dir / "cut.ply"), core::Error);
}

// A header is checked against the file before anything is allocated for it: a 200-byte file
// claiming 10^12 rows is an error, not a terabyte's allocation; rows with no properties (which
// hold nothing) do not make the reader loop over their count.
TEST(Ply, CountsBeyondWhatTheFileHoldsAreRefusedBeforeAllocating) {
  test::TempDir dir("ply");
  std::ofstream(dir / "huge.ply", std::ios::binary)
      << "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
         "end_header\n"
      << std::string(64, '\0');
  try {
    core::readPly(dir / "huge.ply");
    FAIL() << "a count beyond the file was read";
  } catch (const core::Error& e) {
    EXPECT_STREQ(e.what(), "PLY file is truncated");
  }
  std::ofstream(dir / "empty_rows.ply", std::ios::binary)
      << "ply\nformat binary_little_endian 1.0\nelement nothing 9000000000000000000\n"
         "end_header\n";
  const core::PlyFile read = core::readPly(dir / "empty_rows.ply");
  ASSERT_NE(read.find("nothing"), nullptr);
  EXPECT_TRUE(read.find("nothing")->properties.empty());
}

namespace {

// A voxels.ply as the planner writes it, with one voxel at `cell` (its i, j, k as floats, so that
// a test can store what no int holds).
void writeVoxels(const std::filesystem::path& path, const std::string& grid,
                 std::array<float, 3> cell) {
  core::PlyElement v{"vertex", 1, {}, {}};
  v.properties = {{"i", std::vector<float>{cell[0]}},    {"j", std::vector<float>{cell[1]}},
                  {"k", std::vector<float>{cell[2]}},    {"boundary", std::vector<uint8_t>{1}},
                  {"interior", std::vector<uint8_t>{0}}, {"layer", std::vector<int32_t>{1}},
                  {"peel", std::vector<int32_t>{1}},     {"shadowed", std::vector<uint8_t>{0}},
                  {"support", std::vector<uint8_t>{0}}};
  core::writePly({{"voxel_width 1", "origin 0 0 0", "grid " + grid}, {v}}, path);
}

std::string errorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const core::Error& e) {
    return e.what();
  }
  return "";
}

} // namespace

// voxels.ply read back: a grid far larger than its voxels is refused before its cells are
// allocated, and a cell index no int holds (NaN, 1e20) is an error, not a conversion.
TEST(PlanFiles, VoxelsPlyOutsideWhatThePlannerWritesIsRefused) {
  test::TempDir dir("ply");
  core::VoxelGrid grid;
  writeVoxels(dir / "ok.ply", "2 2 2", {1, 1, 1});
  core::readVoxelsPly(dir / "ok.ply", grid);
  EXPECT_EQ(grid.voxels.size(), 1u);
  EXPECT_EQ(grid.voxelAt({1, 1, 1}), 0);

  writeVoxels(dir / "vast.ply", "100000 100000 100000", {1, 1, 1});
  EXPECT_EQ(errorOf([&] { core::readVoxelsPly(dir / "vast.ply", grid); }),
            "voxels.ply's grid is far larger than its voxels");
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), 1e20f, -1.0f}) {
    writeVoxels(dir / "bad.ply", "2 2 2", {1, bad, 1});
    EXPECT_EQ(errorOf([&] { core::readVoxelsPly(dir / "bad.ply", grid); }),
              "voxel 0 lies outside the grid or repeats a cell")
        << bad;
  }
  // Rows without properties may claim any count (the PLY reader reads nothing for them): the
  // grid's bound is no product of it (the fuzzer found 4096 x 8e16 overflowing).
  std::ofstream(dir / "claims.ply", std::ios::binary)
      << "ply\nformat binary_little_endian 1.0\ncomment voxel_width 1\ncomment origin 0 0 0\n"
         "comment grid 2 2 2\nelement vertex 9000000000000000000\nend_header\n";
  EXPECT_EQ(errorOf([&] { core::readVoxelsPly(dir / "claims.ply", grid); }),
            "PLY element 'vertex' has no property 'i'");
}

// layers.ply read back: a vertex that faces of two layers share (the planner writes a vertex per
// layer) is copied into each, so that every layer's triangles index its own vertices; a layer or
// region no int holds is an error.
TEST(PlanFiles, LayersPlySharingAVertexBetweenLayersGivesEachLayerItsOwn) {
  test::TempDir dir("ply");
  auto write = [&](std::vector<double> layer, std::vector<double> region) {
    core::PlyElement v{"vertex", 4, {}, {}};
    v.properties = {{"x", std::vector<float>{0, 1, 0, 1}},
                    {"y", std::vector<float>{0, 0, 1, 1}},
                    {"z", std::vector<float>{0, 0, 0, 0}}};
    core::PlyElement f{"face", 2, {}, {{0, 1, 2}, {1, 3, 2}}};
    f.properties = {{"layer", std::move(layer)}, {"region", std::move(region)}};
    core::writePly({{}, {v, f}}, dir / "layers.ply");
  };
  write({1, 2}, {0, 0});
  const std::vector<core::WorkingSurface> layers = core::readLayersPly(dir / "layers.ply");
  ASSERT_EQ(layers.size(), 2u);
  for (const core::WorkingSurface& s : layers) {
    EXPECT_EQ(s.mesh.vertices.size(), 3u);
    for (const auto& t : s.mesh.triangles)
      for (int32_t c : t)
        EXPECT_LT(size_t(c), s.mesh.vertices.size());
  }
  EXPECT_EQ(core::boundaryEdges(layers).size(), 6u);

  write({1, std::nan("")}, {0, 0});
  EXPECT_EQ(errorOf([&] { core::readLayersPly(dir / "layers.ply"); }),
            "a face's layer is out of range");
  write({1, 1}, {0, 7});
  EXPECT_EQ(errorOf([&] { core::readLayersPly(dir / "layers.ply"); }),
            "a face's region is not one of its layer's");
}
