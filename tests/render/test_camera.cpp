#include "accrete/render/camera.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "temp_dir.h"
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using accrete::render::Camera;
using accrete::render::CameraFileError;
namespace fs = std::filesystem;

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

// Projects p with camera at the given aspect; returns normalised device coordinates.
Eigen::Vector3f project(const Camera& camera, float aspect, const Eigen::AlignedBox3f& bounds,
                        const Eigen::Vector3f& p) {
  const Eigen::Vector4f clip =
      camera.projection(aspect, bounds) * camera.view() * Eigen::Vector4f(p.x(), p.y(), p.z(), 1);
  return clip.head<3>() / clip.w();
}

TEST(Camera, JsonRoundTrip) {
  Camera camera;
  camera.eye = {1.5f, -200.25f, 80.0f};
  camera.target = {3.0f, 4.0f, 25.5f};
  camera.up = {0.0f, 0.0f, 1.0f};
  camera.fovYDegrees = 42.0f;
  camera.nearPlane = 2.0f;
  camera.farPlane = 900.0f;
  const Camera back = Camera::fromJson(nlohmann::json::parse(camera.toJson().dump()));
  EXPECT_EQ(back.eye, camera.eye);
  EXPECT_EQ(back.target, camera.target);
  EXPECT_EQ(back.up, camera.up);
  EXPECT_EQ(back.fovYDegrees, camera.fovYDegrees);
  EXPECT_EQ(back.nearPlane, camera.nearPlane);
  EXPECT_EQ(back.farPlane, camera.farPlane);
}

TEST(Camera, FileRoundTripWithoutClipPlanes) {
  accrete::test::TempDir dir("camera");
  const fs::path file = dir.path() / "view.json";
  Camera camera = Camera::fit(
      Eigen::AlignedBox3f(Eigen::Vector3f(-10, -5, 0), Eigen::Vector3f(10, 5, 30)), -30.0f, 20.0f);
  accrete::render::saveCamera(camera, file);
  const Camera back = accrete::render::loadCamera(file);
  EXPECT_TRUE(back.eye.isApprox(camera.eye));
  EXPECT_TRUE(back.target.isApprox(camera.target));
  EXPECT_EQ(back.nearPlane, 0.0f);
  EXPECT_FALSE(nlohmann::json::parse(std::ifstream(file)).contains("near"));
  // Nothing but the file itself is left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

// Each malformed file must throw a CameraFileError whose one-line describe() names the file.
void expectCameraError(const std::string& text, const std::string& expectedPart) {
  accrete::test::TempDir dir("camera");
  const fs::path file = dir.path() / "bad_camera.json";
  writeText(file, text);
  try {
    accrete::render::loadCamera(file);
    FAIL() << "no error for: " << text;
  } catch (const CameraFileError& e) {
    const std::string message = e.describe();
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(expectedPart), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(Camera, MalformedFilesNameTheFileAndTheProblem) {
  expectCameraError("{ \"eye\": [1, 2, 3], ", "not valid JSON");
  expectCameraError("[1, 2, 3]", "must be a JSON object");
  expectCameraError(R"({"target": [0, 0, 0]})", "missing \"eye\"");
  expectCameraError(R"({"eye": [0, 0], "target": [0, 0, 0]})", "\"eye\" must be an array of 3");
  expectCameraError(R"({"eye": [0, "a", 1], "target": [0, 0, 0]})", "\"eye\" must be an array");
  expectCameraError(R"({"eye": [1, 1, 1], "target": [0, 0, 0], "fov": 30})", "unknown key \"fov\"");
  expectCameraError(R"({"eye": [1, 1, 1], "target": [1, 1, 1]})", "must differ");
  expectCameraError(R"({"eye": [1, 1, 1], "target": [0, 0, 0], "fovYDegrees": 200})",
                    "between 0 and 180");
  expectCameraError(R"({"eye": [1, 1, 1], "target": [0, 0, 0], "near": 1})", "together");
  expectCameraError(R"({"eye": [1, 1, 1], "target": [0, 0, 0], "near": 5, "far": 2})",
                    "0 < near < far");
}

TEST(Camera, MissingFileIsAnError) {
  try {
    accrete::render::loadCamera("/nonexistent/dir/camera.json");
    FAIL();
  } catch (const CameraFileError& e) {
    EXPECT_EQ(e.describe(), "/nonexistent/dir/camera.json: cannot open the camera file");
  }
  EXPECT_THROW(accrete::render::saveCamera(Camera{}, "/nonexistent/dir/camera.json"),
               CameraFileError);
}

TEST(Camera, ErrorDerivesFromCoreError) {
  try {
    Camera::fromJson(nlohmann::json::parse("{}"));
    FAIL();
  } catch (const accrete::core::Error& e) {
    EXPECT_TRUE(e.file().empty());
    EXPECT_STREQ(e.what(), "missing \"eye\"");
  }
}

TEST(Camera, ViewPutsEyeAtOriginLookingDownNegativeZ) {
  Camera camera;
  camera.eye = {10, -50, 20};
  camera.target = {0, 0, 5};
  const Eigen::Matrix4f view = camera.view();
  const Eigen::Vector4f eye = view * Eigen::Vector4f(10, -50, 20, 1);
  EXPECT_LT(eye.head<3>().norm(), 1e-4f);
  const Eigen::Vector4f target = view * Eigen::Vector4f(0, 0, 5, 1);
  EXPECT_NEAR(target.x(), 0.0f, 1e-4f);
  EXPECT_NEAR(target.y(), 0.0f, 1e-4f);
  EXPECT_NEAR(target.z(), -camera.distance(), 1e-3f);
  // World z stays up on screen.
  const Eigen::Vector4f above = view * Eigen::Vector4f(0, 0, 15, 1);
  EXPECT_GT(above.y(), target.y());
}

TEST(Camera, ProjectionMapsClipPlanesToDepthRange) {
  Camera camera;
  camera.eye = {0, 0, 0};
  camera.target = {0, 1, 0};
  camera.nearPlane = 2.0f;
  camera.farPlane = 50.0f;
  const Eigen::AlignedBox3f unused;
  EXPECT_NEAR(project(camera, 1.0f, unused, {0, 2, 0}).z(), -1.0f, 1e-5f);
  EXPECT_NEAR(project(camera, 1.0f, unused, {0, 50, 0}).z(), 1.0f, 1e-5f);
}

TEST(Camera, FitKeepsTheBoundsInView) {
  const Eigen::AlignedBox3f boxes[] = {
      {Eigen::Vector3f(-10, -10, 0), Eigen::Vector3f(10, 10, 20)},
      {Eigen::Vector3f(-40, -3, 0), Eigen::Vector3f(40, 3, 5)},     // long and flat
      {Eigen::Vector3f(-2, -2, 0), Eigen::Vector3f(2, 2, 150)},     // tall and thin
      {Eigen::Vector3f(100, 200, 0), Eigen::Vector3f(101, 260, 1)}, // away from the origin
  };
  for (const auto& box : boxes)
    for (float aspect : {0.5f, 1.0f, 1.6f, 2.5f})
      for (float azimuth : {-60.0f, 0.0f, 135.0f})
        for (float elevation : {-20.0f, 0.0f, 25.0f, 80.0f}) {
          const Camera camera = Camera::fit(box, azimuth, elevation, aspect);
          EXPECT_TRUE(camera.target.isApprox(box.center()));
          EXPECT_NEAR(camera.azimuthDegrees(), azimuth, 0.01f);
          EXPECT_NEAR(camera.elevationDegrees(), elevation, 0.01f);
          float extent = 0.0f;
          for (int c = 0; c < 8; ++c) {
            const Eigen::Vector3f ndc =
                project(camera, aspect, box, box.corner(Eigen::AlignedBox3f::CornerType(c)));
            EXPECT_LE(std::abs(ndc.x()), 1.0f) << "aspect " << aspect << " az " << azimuth;
            EXPECT_LE(std::abs(ndc.y()), 1.0f) << "aspect " << aspect << " el " << elevation;
            EXPECT_GT(ndc.z(), -1.0f);
            EXPECT_LT(ndc.z(), 1.0f);
            extent = std::max({extent, std::abs(ndc.x()), std::abs(ndc.y())});
          }
          // Not lost in the distance either: the box fills a good part of the frame.
          EXPECT_GT(extent, 0.6f);
        }
}

TEST(Camera, FitOfEmptyBoundsIsUsable) {
  const Camera camera = Camera::fit(Eigen::AlignedBox3f(), -60.0f, 25.0f);
  EXPECT_TRUE(camera.eye.allFinite());
  EXPECT_GT(camera.distance(), 0.0f);
}

TEST(Camera, OrbitPanZoom) {
  Camera camera =
      Camera::fit(Eigen::AlignedBox3f(Eigen::Vector3f(-10, -10, 0), Eigen::Vector3f(10, 10, 20)),
                  -60.0f, 25.0f);
  const float distance = camera.distance();
  camera.orbit(30.0f, 10.0f);
  EXPECT_NEAR(camera.distance(), distance, 1e-3f);
  EXPECT_NEAR(camera.azimuthDegrees(), -30.0f, 1e-3f);
  EXPECT_NEAR(camera.elevationDegrees(), 35.0f, 1e-3f);
  camera.orbit(0.0f, 500.0f);
  EXPECT_NEAR(camera.elevationDegrees(), 89.0f, 1e-3f); // stops short of the pole

  const Eigen::Vector3f target = camera.target;
  camera.pan(0.1f, 0.0f);
  EXPECT_NEAR((camera.target - target).dot(camera.right()),
              0.1f * 2.0f * distance * std::tan(0.5f * camera.fovYDegrees * 3.14159265f / 180.0f),
              1e-3f);
  EXPECT_NEAR(camera.distance(), distance, 1e-3f);

  camera.zoom(0.5f);
  EXPECT_NEAR(camera.distance(), 0.5f * distance, 1e-3f);
}

TEST(Camera, ClipRangeEnclosesBounds) {
  const Eigen::AlignedBox3f box(Eigen::Vector3f(-10, -10, 0), Eigen::Vector3f(10, 10, 20));
  const Camera camera = Camera::fit(box, 10.0f, 30.0f);
  const Eigen::Vector2f range = camera.clipRange(box);
  EXPECT_GT(range.x(), 0.0f);
  for (int c = 0; c < 8; ++c) {
    const float depth =
        camera.forward().dot(box.corner(Eigen::AlignedBox3f::CornerType(c)) - camera.eye);
    EXPECT_GT(depth, range.x());
    EXPECT_LT(depth, range.y());
  }
}

} // namespace
