#include "accrete/core/errors.h"
#include "accrete/core/mesh_io.h"
#include "shapes.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace accrete;
using test::TempDir;

namespace {

std::string errorOf(const std::filesystem::path& path) {
  try {
    core::readMeshFile(path);
  } catch (const core::Error& e) {
    return e.describe();
  }
  return "";
}

struct Format {
  const char* name;
  void (*write)(const core::TriangleMesh&, const std::filesystem::path&);
};

class EveryFormat : public ::testing::TestWithParam<Format> {};

} // namespace

TEST_P(EveryFormat, ReadsAndWeldsASphere) {
  TempDir dir("io");
  const core::TriangleMesh sphere = test::makeSphere({1, 2, 3}, 10.0, 2);
  const std::filesystem::path file = dir / GetParam().name;
  GetParam().write(sphere, file);

  core::MeshFileStats stats;
  const core::TriangleMesh read = core::readMeshFile(file, &stats);
  EXPECT_EQ(read.vertices.size(), sphere.vertices.size());
  EXPECT_EQ(read.triangles.size(), sphere.triangles.size());
  EXPECT_EQ(stats.droppedTriangles, 0);
  EXPECT_NEAR(read.signedVolume(), sphere.signedVolume(), 1e-4 * sphere.signedVolume());
  EXPECT_NEAR(read.area(), sphere.area(), 1e-4 * sphere.area());
}

INSTANTIATE_TEST_SUITE_P(Formats, EveryFormat,
                         ::testing::Values(Format{"part.stl", test::writeStlBinary},
                                           Format{"ascii.stl", test::writeStlAscii},
                                           Format{"part.obj", test::writeObj},
                                           Format{"part.off", test::writeOff},
                                           Format{"part.ply", test::writePlyAscii},
                                           Format{"part.3mf", test::write3mf}),
                         [](const auto& info) {
                           std::string n = info.param.name;
                           for (char& c : n)
                             if (c == '.')
                               c = '_';
                           return n;
                         });

TEST(MeshIo, BinaryStlCornersAreWeldedDespitePerFaceNormals) {
  TempDir dir("io");
  const core::TriangleMesh box = test::makeBox({0, 0, 0}, {3, 2, 1});
  test::writeStlBinary(box, dir / "box.stl");
  core::MeshFileStats stats;
  const core::TriangleMesh read = core::readMeshFile(dir / "box.stl", &stats);
  EXPECT_EQ(stats.format, "stl");
  EXPECT_EQ(stats.fileVertices, 36); // one per triangle corner as stored
  EXPECT_EQ(read.vertices.size(), 8u);
  EXPECT_EQ(read.triangles.size(), 12u);
}

TEST(MeshIo, ExtensionIsCaseInsensitive) {
  TempDir dir("io");
  test::writeObj(test::makeBox({0, 0, 0}, {1, 1, 1}), dir / "BOX.OBJ");
  EXPECT_EQ(core::readMeshFile(dir / "BOX.OBJ").triangles.size(), 12u);
}

TEST(MeshIo, DropsTrianglesThatWeldToALine) {
  TempDir dir("io");
  std::ofstream(dir / "d.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 0 0\n"
                                  "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\nf 1 2 5\n";
  core::MeshFileStats stats;
  const core::TriangleMesh read = core::readMeshFile(dir / "d.obj", &stats);
  EXPECT_EQ(read.triangles.size(), 4u);
  EXPECT_EQ(stats.droppedTriangles, 1);
}

TEST(MeshIo, ErrorsNameTheFileAndTheProblem) {
  TempDir dir("io");
  EXPECT_EQ(errorOf(dir / "missing.stl"), (dir / "missing.stl").string() + ": no such file");
  std::filesystem::create_directory(dir / "folder.stl");
  EXPECT_EQ(errorOf(dir / "folder.stl"),
            (dir / "folder.stl").string() + ": is a directory, not a mesh file");
  std::ofstream(dir / "empty.obj").flush();
  EXPECT_EQ(errorOf(dir / "empty.obj"), (dir / "empty.obj").string() + ": file is empty");
  std::ofstream(dir / "model.xyz") << "1 2 3\n";
  EXPECT_NE(errorOf(dir / "model.xyz").find("unsupported file type '.xyz'"), std::string::npos);
  std::ofstream(dir / "lines.obj") << "v 0 0 0\nv 1 0 0\nl 1 2\n";
  EXPECT_NE(errorOf(dir / "lines.obj").find(": "), std::string::npos);
}

TEST(MeshIo, TruncatedBinaryStlIsRejected) {
  TempDir dir("io");
  test::writeStlBinary(test::makeSphere({0, 0, 0}, 1.0, 1), dir / "full.stl");
  std::ifstream in(dir / "full.stl", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.stl", std::ios::binary) << bytes.substr(0, bytes.size() - 70);
  const std::string message = errorOf(dir / "cut.stl");
  EXPECT_EQ(message.rfind((dir / "cut.stl").string() + ": ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}
