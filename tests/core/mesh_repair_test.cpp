// --repair: each defect a user's file may have is mended into a solid that validates, a valid
// solid is left exactly as it was, and what cannot be mended is refused naming what is left.
#include "accrete/core/errors.h"
#include "accrete/core/mesh_io.h"
#include "accrete/core/mesh_repair.h"
#include "accrete/core/mesh_validation.h"
#include "accrete/core/model.h"
#include "shapes.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace accrete;

namespace {

// Repairs, then validates: the volume of the solid, or -1 when validation refused it.
double repairedVolume(core::TriangleMesh& mesh, core::MeshRepair& repair,
                      const core::RepairOptions& options = {}) {
  repair = core::repairMesh(mesh, options);
  try {
    return core::validateSolid(mesh, "part.stl").volume;
  } catch (const core::Error& e) {
    ADD_FAILURE() << e.describe() << " after " << repair.summary();
    return -1.0;
  }
}

// Welds by writing and reading an STL, as a user's file would be.
core::TriangleMesh welded(const core::TriangleMesh& mesh) {
  test::TempDir dir("weld");
  test::writeStlBinary(mesh, dir / "m.stl");
  return core::readMeshFile(dir / "m.stl");
}

// The triangles around the vertex `v`, removed: a hole with as many edges as v had neighbours.
core::TriangleMesh withoutFan(core::TriangleMesh mesh, int32_t v) {
  std::erase_if(mesh.triangles, [&](const std::array<int32_t, 3>& t) {
    return t[0] == v || t[1] == v || t[2] == v;
  });
  return mesh;
}

} // namespace

TEST(MeshRepair, LeavesAValidSolidExactlyAsItIs) {
  for (const core::TriangleMesh& m : {test::makeBox({0, 0, 0}, {2, 3, 4}), test::makeHook(),
                                      test::makeTorus({0, 0, 0}, 10.0, 3.0)}) {
    core::TriangleMesh copy = m;
    const core::MeshRepair r = core::repairMesh(copy);
    EXPECT_TRUE(r.requested);
    EXPECT_FALSE(r.needed);
    EXPECT_EQ(r.summary(), "nothing to repair");
    EXPECT_EQ(copy.vertices, m.vertices);
    EXPECT_EQ(copy.triangles, m.triangles);
  }
}

TEST(MeshRepair, FillsSmallHolesAndKeepsTheShape) {
  const core::TriangleMesh sphere = test::makeSphere({0, 0, 0}, 10.0, 3);
  const double volume = sphere.signedVolume();
  // One triangle missing (3 border edges), and the six around a vertex of the subdivision (6
  // edges).
  for (const core::TriangleMesh& holed : {[&] {
                                            core::TriangleMesh m = sphere;
                                            m.triangles.erase(m.triangles.begin() + 17);
                                            return m;
                                          }(),
                                          withoutFan(sphere, 12)}) {
    core::TriangleMesh m = holed;
    ASSERT_FALSE(core::checkMesh(m).closed());
    core::MeshRepair r;
    const double v = repairedVolume(m, r);
    EXPECT_TRUE(r.needed);
    EXPECT_EQ(r.holesFilled, 1) << r.summary();
    EXPECT_GT(r.holeFaces, 0);
    EXPECT_EQ(r.holesLeft, 0);
    EXPECT_NEAR(v, volume, 0.01 * volume);
    EXPECT_NE(r.summary().find("1 hole filled"), std::string::npos) << r.summary();
  }
}

TEST(MeshRepair, LeavesHolesLargerThanTheLimitAndLoadingSaysSo) {
  core::TriangleMesh box = test::makeBox({0, 0, 0}, {10, 10, 10});
  box.triangles.resize(box.triangles.size() - 2); // the whole +x face: 4 border edges
  core::TriangleMesh m = box;
  const core::MeshRepair r = core::repairMesh(m, {3});
  EXPECT_EQ(r.holesFilled, 0);
  EXPECT_EQ(r.holesLeft, 1);
  EXPECT_EQ(r.largestHoleLeft, 4);

  test::TempDir dir("holes");
  test::writeOff(box, dir / "open.off");
  core::LoadOptions options;
  try {
    core::loadModel(dir / "open.off", options);
    ADD_FAILURE() << "an open box loaded";
  } catch (const core::RepairableError& e) {
    EXPECT_NE(e.describe().find("--repair may fix it"), std::string::npos) << e.describe();
  }
  options.repair = true;
  options.repairOptions.maxHoleEdges = 3;
  try {
    core::loadModel(dir / "open.off", options);
    ADD_FAILURE() << "a hole larger than the limit was filled";
  } catch (const core::RepairableError& e) {
    ADD_FAILURE() << "after --repair, the error still suggests it: " << e.describe();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.describe(), (dir / "open.off").string() +
                                ": mesh is not closed (4 boundary edges) after --repair (1 hole "
                                "left open (up to 4 edges))");
  }
  options.repairOptions.maxHoleEdges = 64;
  const core::Model model = core::loadModel(dir / "open.off", options);
  EXPECT_NEAR(model.volume, 1000.0, 1e-6);
  EXPECT_EQ(model.repair.holesFilled, 1);
}

TEST(MeshRepair, RemovesDuplicateFacesAndMendsFlippedOnes) {
  const core::TriangleMesh sphere = test::makeSphere({0, 0, 0}, 10.0, 2);
  core::TriangleMesh twice = sphere;
  twice.triangles.push_back(twice.triangles[5]);
  twice.triangles.push_back(twice.triangles[9]);
  ASSERT_FALSE(core::checkMesh(twice).edgeManifold());
  core::MeshRepair r;
  EXPECT_NEAR(repairedVolume(twice, r), sphere.signedVolume(), 1e-6 * sphere.signedVolume());
  EXPECT_EQ(r.duplicateFaces, 4) << r.summary(); // both copies go; the holes are filled again

  core::TriangleMesh flipped = sphere;
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  std::swap(flipped.triangles[40][1], flipped.triangles[40][2]);
  ASSERT_FALSE(core::checkMesh(flipped).consistentlyOriented());
  EXPECT_NEAR(repairedVolume(flipped, r), sphere.signedVolume(), 1e-9 * sphere.signedVolume());
  EXPECT_EQ(r.turnedFaces, 2) << r.summary();
  EXPECT_EQ(core::checkMesh(flipped).misorientedEdges, 0);
}

TEST(MeshRepair, EdgesOfThreeFacesLoseTheirLooseFin) {
  // A fin: two triangles standing on two edges of the sphere, each edge now of three faces.
  core::TriangleMesh m = test::makeSphere({0, 0, 0}, 10.0, 2);
  const double volume = m.signedVolume();
  const auto& t = m.triangles[0];
  const int32_t tip = int32_t(m.vertices.size());
  m.vertices.push_back(m.vertices[size_t(t[0])] * 1.1);
  m.triangles.push_back({t[0], t[1], tip});
  m.triangles.push_back({t[1], t[2], tip});
  EXPECT_EQ(core::checkMesh(m).nonManifoldEdges, 2);
  core::MeshRepair r;
  EXPECT_NEAR(repairedVolume(m, r), volume, 1e-9 * volume);
  EXPECT_EQ(r.looseFaces, 2) << r.summary();
}

TEST(MeshRepair, BoxesWeldedAlongAnEdgeAreSplitThere) {
  const core::TriangleMesh m =
      welded(test::merge(test::makeBox({0, 0, 0}, {1, 1, 1}), test::makeBox({1, 1, 0}, {2, 2, 1})));
  core::TriangleMesh copy = m;
  core::MeshRepair r;
  EXPECT_NEAR(repairedVolume(copy, r), 2.0, 1e-12);
  EXPECT_EQ(r.splitVertices, 2) << r.summary();
  EXPECT_EQ(r.looseFaces, 0);
}

TEST(MeshRepair, OverlappingShellsAreUnited) {
  // Two boxes overlapping in [1, 2] x [0, 1] x [0, 1]: their union is the first (2) and the
  // second (18) less their common part (1).
  core::TriangleMesh boxes =
      test::merge(test::makeBox({0, 0, 0}, {2, 1, 1}), test::makeBox({1, -1, -1}, {3, 2, 2}));
  core::MeshRepair r;
  EXPECT_NEAR(repairedVolume(boxes, r), 19.0, 1e-9);
  EXPECT_EQ(r.shellsUnited, 2) << r.summary();
  EXPECT_EQ(core::checkMesh(boxes).components, 1);

  // Three spheres in a row, each overlapping the next.
  core::TriangleMesh spheres =
      test::merge(test::merge(test::makeSphere({0, 0, 0}, 5.0), test::makeSphere({6, 0, 0}, 5.0)),
                  test::makeSphere({12, 0, 0}, 5.0));
  const double one = test::makeSphere({0, 0, 0}, 5.0).signedVolume();
  EXPECT_LT(repairedVolume(spheres, r), 3.0 * one);
  EXPECT_GT(core::validateSolid(spheres, "part.stl").volume, 2.0 * one);
  EXPECT_EQ(r.shellsUnited, 3) << r.summary();
}

TEST(MeshRepair, AShellFoldedThroughItselfIsMendedOrRefusedNamingWhatIsLeft) {
  // The box of MeshValidation.AShellFoldedThroughItselfIntersects.
  core::TriangleMesh box = test::makeBox({0, 0, 0}, {1, 1, 1});
  for (Eigen::Vector3d& v : box.vertices)
    if (v == Eigen::Vector3d(1, 1, 1))
      v = Eigen::Vector3d(0.4, 0.4, -0.6);
  const core::MeshRepair r = core::repairMesh(box);
  EXPECT_TRUE(r.needed);
  if (r.selfIntersectionsLeft) {
    EXPECT_NE(r.summary().find("self-intersections left"), std::string::npos);
  } else {
    EXPECT_EQ(r.foldsRemoved, 1) << r.summary();
    EXPECT_NO_THROW(core::validateSolid(box, "part.stl"));
  }
}

TEST(MeshRepair, FacesOverNonFiniteVerticesAreDroppedAndTheHoleFilled) {
  core::TriangleMesh m = test::makeSphere({0, 0, 0}, 10.0, 2);
  const double volume = m.signedVolume();
  m.vertices[0] = Eigen::Vector3d(std::nan(""), 0.0, 0.0);
  core::MeshRepair r;
  EXPECT_NEAR(repairedVolume(m, r), volume, 0.05 * volume);
  EXPECT_EQ(r.nonFiniteFaces, 5) << r.summary(); // the icosahedron's vertex has five
  EXPECT_EQ(r.holesFilled, 1);
}

TEST(MeshRepair, LoadingWithRepairLeavesACleanModelAsItIs) {
  test::TempDir dir("clean");
  test::writeStlBinary(test::makeHook(), dir / "hook.stl");
  core::LoadOptions options;
  const core::Model plain = core::loadModel(dir / "hook.stl", options);
  options.repair = true;
  const core::Model repaired = core::loadModel(dir / "hook.stl", options);
  EXPECT_FALSE(repaired.repair.needed);
  EXPECT_EQ(repaired.mesh.vertices, plain.mesh.vertices);
  EXPECT_EQ(repaired.mesh.triangles, plain.mesh.triangles);
  EXPECT_EQ(repaired.fileToPlatform, plain.fileToPlatform);
}
