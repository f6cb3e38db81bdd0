#include "accrete/core/errors.h"
#include "accrete/core/mesh_io.h"
#include "accrete/core/mesh_validation.h"
#include "shapes.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace accrete;

namespace {

std::string problemOf(core::TriangleMesh mesh) {
  try {
    core::validateSolid(mesh, "part.stl");
  } catch (const core::Error& e) {
    return e.describe();
  }
  return "";
}

// Welds by writing and reading an OBJ, as a user's file would be.
core::TriangleMesh welded(const core::TriangleMesh& mesh) {
  test::TempDir dir("weld");
  test::writeStlBinary(mesh, dir / "m.stl");
  return core::readMeshFile(dir / "m.stl");
}

} // namespace

TEST(MeshValidation, AcceptsClosedSolids) {
  for (const core::TriangleMesh& m :
       {test::makeBox({0, 0, 0}, {2, 3, 4}), test::makeSphere({0, 0, 0}, 5.0),
        test::makeTorus({0, 0, 0}, 10.0, 3.0), test::makeHook()}) {
    core::TriangleMesh copy = m;
    const core::OrientResult r = core::validateSolid(copy, "part.stl");
    EXPECT_EQ(r.flippedComponents, 0);
    EXPECT_EQ(r.components, 1);
    EXPECT_GT(r.volume, 0.0);
  }
  const core::MeshCheck c = core::checkMesh(test::makeTorus({0, 0, 0}, 10.0, 3.0));
  EXPECT_TRUE(c.closed() && c.edgeManifold() && c.consistentlyOriented());
}

TEST(MeshValidation, OpenMeshCountsBoundaryEdges) {
  core::TriangleMesh box = test::makeBox({0, 0, 0}, {1, 1, 1});
  box.triangles.pop_back();
  EXPECT_EQ(problemOf(box), "part.stl: mesh is not closed (3 boundary edges)");
  box.triangles.pop_back(); // the whole +x face is gone
  EXPECT_EQ(problemOf(box), "part.stl: mesh is not closed (4 boundary edges)");
}

TEST(MeshValidation, EdgeSharedByFourTrianglesIsNotManifold) {
  // Two boxes touching along one edge.
  const core::TriangleMesh m =
      welded(test::merge(test::makeBox({0, 0, 0}, {1, 1, 1}), test::makeBox({1, 1, 0}, {2, 2, 1})));
  EXPECT_EQ(problemOf(m),
            "part.stl: mesh is not edge-manifold (1 edge shared by more than two triangles)");
}

TEST(MeshValidation, OneFlippedTriangleIsInconsistent) {
  core::TriangleMesh box = test::makeBox({0, 0, 0}, {1, 1, 1});
  std::swap(box.triangles[3][1], box.triangles[3][2]);
  EXPECT_EQ(
      problemOf(box),
      "part.stl: mesh is not consistently oriented (3 edges used twice in the same direction)");
}

TEST(MeshValidation, DoubleSidedSheetHasZeroVolume) {
  core::TriangleMesh sheet;
  sheet.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  sheet.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 0, 3}, {1, 3, 2}}; // back split the other way
  EXPECT_EQ(problemOf(sheet), "part.stl: mesh has zero volume");
}

TEST(MeshValidation, NonFiniteCoordinates) {
  core::TriangleMesh box = test::makeBox({0, 0, 0}, {1, 1, 1});
  box.vertices[5].y() = std::nan("");
  EXPECT_EQ(problemOf(box), "part.stl: mesh has non-finite coordinates (1 vertex)");
}

TEST(MeshValidation, InsideOutMeshIsFlipped) {
  core::TriangleMesh sphere = test::flipped(test::makeSphere({3, 0, 0}, 2.0));
  const double volume = -sphere.signedVolume();
  const core::OrientResult r = core::validateSolid(sphere, "part.stl");
  EXPECT_EQ(r.flippedComponents, 1);
  EXPECT_NEAR(r.volume, volume, 1e-9 * volume);
  EXPECT_GT(sphere.signedVolume(), 0.0);
}

TEST(MeshValidation, CavityIsKeptAndLooseInvertedShellFlipped) {
  // A hollow sphere: the inner shell faces inward, as a cavity must.
  core::TriangleMesh hollow = test::merge(test::makeSphere({0, 0, 0}, 10.0),
                                          test::flipped(test::makeSphere({0, 0, 0}, 6.0)));
  const double expected = hollow.signedVolume();
  core::OrientResult r = core::validateSolid(hollow, "part.stl");
  EXPECT_EQ(r.components, 2);
  EXPECT_EQ(r.flippedComponents, 0);
  EXPECT_NEAR(r.volume, expected, 1e-9 * expected);

  // The same inner shell outside the big one is a separate part modelled inside out.
  core::TriangleMesh apart = test::merge(test::makeSphere({0, 0, 0}, 10.0),
                                         test::flipped(test::makeSphere({30, 0, 0}, 6.0)));
  r = core::validateSolid(apart, "part.stl");
  EXPECT_EQ(r.flippedComponents, 1);
  EXPECT_NEAR(r.volume,
              test::makeSphere({0, 0, 0}, 10.0).signedVolume() +
                  test::makeSphere({0, 0, 0}, 6.0).signedVolume(),
              1e-6);
}

TEST(MeshValidation, OverlappingShellsIntersectAndTheFirstPairIsLocated) {
  // Two closed boxes, each valid alone, overlapping in [1, 2] x [0, 1] x [0, 1].
  const core::TriangleMesh m =
      test::merge(test::makeBox({0, 0, 0}, {2, 1, 1}), test::makeBox({1, -1, -1}, {3, 2, 2}));
  const std::string problem = problemOf(m);
  EXPECT_EQ(problem.rfind("part.stl: mesh intersects itself (", 0), 0u) << problem;
  EXPECT_NE(problem.find("triangles cross another; the first pair, triangles "), std::string::npos)
      << problem;
  // The pair is located where the shells cross: x between the first box's end and the second's
  // start, as the centroid of two crossing faces is.
  const size_t near = problem.find("near (");
  ASSERT_NE(near, std::string::npos) << problem;
  const double x = std::stod(problem.substr(near + 6));
  EXPECT_GT(x, 0.0);
  EXPECT_LT(x, 3.0);
}

TEST(MeshValidation, AShellFoldedThroughItselfIntersects) {
  // A box whose top corner is pushed down through its bottom face: still closed, edge-manifold
  // and consistently oriented, but its faces cross.
  core::TriangleMesh box = test::makeBox({0, 0, 0}, {1, 1, 1});
  const core::MeshCheck before = core::checkMesh(box);
  for (Eigen::Vector3d& v : box.vertices)
    if (v == Eigen::Vector3d(1, 1, 1))
      v = Eigen::Vector3d(0.4, 0.4, -0.6);
  const core::MeshCheck after = core::checkMesh(box);
  EXPECT_TRUE(after.closed() && after.edgeManifold() && after.consistentlyOriented());
  EXPECT_EQ(after.boundaryEdges, before.boundaryEdges);
  EXPECT_EQ(problemOf(box).rfind("part.stl: mesh intersects itself (", 0), 0u) << problemOf(box);
}

TEST(MeshValidation, ShellsTouchingAtACornerDoNotIntersect) {
  // Welded, the two boxes share the vertex (1, 1, 1): a pinch, which a solid may have.
  const core::TriangleMesh m =
      welded(test::merge(test::makeBox({0, 0, 0}, {1, 1, 1}), test::makeBox({1, 1, 1}, {2, 2, 2})));
  EXPECT_EQ(problemOf(m), "");
}

TEST(MeshValidation, ShellsStandingFaceToFaceDoNotIntersect) {
  // A slab on a stem, the two boxes not welded: the stem's top and the slab's underside are
  // coplanar and face opposite ways. A third box sunk into the slab does intersect.
  const core::TriangleMesh stand =
      test::merge(test::makeBox({-2, -2, 0}, {2, 2, 2}), test::makeBox({-10, -10, 2}, {10, 10, 5}));
  EXPECT_EQ(problemOf(stand), "");
  const core::TriangleMesh sunk = test::merge(stand, test::makeBox({5, 5, 4}, {7, 7, 8}));
  EXPECT_EQ(problemOf(sunk).rfind("part.stl: mesh intersects itself (", 0), 0u) << problemOf(sunk);
}
