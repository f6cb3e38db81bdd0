#include "accrete/core/errors.h"
#include "accrete/core/model.h"
#include "shapes.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

using namespace accrete;

TEST(Model, PlacesLowestPointOnThePlatformCentred) {
  test::TempDir dir("model");
  test::writeObj(test::makeBox({10, 20, -5}, {14, 26, 3}), dir / "box.obj");
  const core::Model m = core::loadModel(dir / "box.obj");
  const Eigen::AlignedBox3d b = m.mesh.bounds();
  EXPECT_DOUBLE_EQ(b.min().z(), 0.0);
  EXPECT_NEAR(b.center().x(), 0.0, 1e-12);
  EXPECT_NEAR(b.center().y(), 0.0, 1e-12);
  EXPECT_NEAR(m.volume, 4.0 * 6.0 * 8.0, 1e-9);
  EXPECT_TRUE(m.size.isApprox(Eigen::Vector3d(4, 6, 8)));
  EXPECT_EQ(m.format, "obj");
  // The stored transform maps the file's points onto the placed ones.
  const Eigen::Vector4d corner = m.fileToPlatform * Eigen::Vector4d(10, 20, -5, 1);
  EXPECT_TRUE(corner.head<3>().isApprox(Eigen::Vector3d(-2, -3, 0)));
}

TEST(Model, UpAxisAndScale) {
  test::TempDir dir("model");
  test::writeObj(test::makeBox({0, 0, 0}, {1, 5, 2}), dir / "box.obj");
  core::LoadOptions options;
  options.up = core::UpAxis::PosY;
  core::Model m = core::loadModel(dir / "box.obj", options);
  EXPECT_TRUE(m.size.isApprox(Eigen::Vector3d(1, 2, 5))) << m.size.transpose();

  options.up = core::UpAxis::NegX;
  options.scale = 2.0;
  m = core::loadModel(dir / "box.obj", options);
  EXPECT_TRUE(m.size.isApprox(Eigen::Vector3d(4, 10, 2))) << m.size.transpose();
  EXPECT_NEAR(m.volume, 80.0, 1e-9);

  options.scaleTo = 63.0;
  m = core::loadModel(dir / "box.obj", options);
  EXPECT_NEAR(m.size.maxCoeff(), 63.0, 1e-9);
  EXPECT_GT(m.mesh.signedVolume(), 0.0); // a rotation never mirrors
}

TEST(Model, EveryUpRotationIsProperAndLiftsItsAxis) {
  const std::pair<core::UpAxis, Eigen::Vector3d> cases[] = {
      {core::UpAxis::PosX, {1, 0, 0}}, {core::UpAxis::NegX, {-1, 0, 0}},
      {core::UpAxis::PosY, {0, 1, 0}}, {core::UpAxis::NegY, {0, -1, 0}},
      {core::UpAxis::PosZ, {0, 0, 1}}, {core::UpAxis::NegZ, {0, 0, -1}}};
  for (const auto& [axis, file] : cases) {
    const Eigen::Matrix3d r = core::upRotation(axis);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    EXPECT_TRUE((r * file).isApprox(Eigen::Vector3d::UnitZ()));
    EXPECT_EQ(core::parseUpAxis(core::toString(axis)), axis);
  }
  EXPECT_FALSE(core::parseUpAxis("w"));
}

TEST(Model, ValidationErrorsNameTheFile) {
  test::TempDir dir("model");
  core::TriangleMesh open = test::makeBox({0, 0, 0}, {1, 1, 1});
  open.triangles.resize(10);
  test::writeOff(open, dir / "open.off");
  try {
    core::loadModel(dir / "open.off");
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.describe(), (dir / "open.off").string() +
                                ": mesh is not closed (4 boundary edges); --repair may fix it");
  }
}
