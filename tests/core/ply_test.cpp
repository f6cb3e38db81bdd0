#include "accrete/core/errors.h"
#include "accrete/core/ply.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <fstream>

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
