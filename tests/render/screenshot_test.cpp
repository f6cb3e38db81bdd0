// Renders fixed synthetic scenes headless and compares them with the goldens in golden/.
//
//   accrete_render_screenshots <golden-dir> <failure-dir>
//
// Exit 0 when every scene matches, 1 when one does not (actual and diff PNGs are written into
// failure-dir), 77 when no headless OpenGL context can be had (CTest reports "skipped").
// ACCRETE_UPDATE_GOLDENS=1 rewrites the goldens instead of comparing.

#include "golden.h"
#include "synthetic.h"

#include "accrete/core/errors.h"
#include "accrete/render/camera.h"
#include "accrete/render/context.h"
#include "accrete/render/image.h"
#include "accrete/render/renderer.h"
#include "accrete/render/scene.h"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace accrete;
namespace fs = std::filesystem;

constexpr int kWidth = 400;
constexpr int kHeight = 300;
constexpr int kSkip = 77;

struct Case {
  std::string name;
  std::function<render::Scene()> scene;
  float azimuth = -60.0f;
  float elevation = 25.0f;
};

render::Scene steppedMeshScene() {
  render::Scene scene;
  scene.platform = render::PlatformLayer(synthetic::rectanglePlatform(32, 22));
  scene.meshes.emplace_back(synthetic::steppedShape(), render::Shading::Flat);
  return scene;
}

render::Scene smoothSphereScene() {
  render::Scene scene;
  scene.platform = render::PlatformLayer(synthetic::rectanglePlatform(18, 18));
  render::MeshLayer sphere(synthetic::sphere(12.0, 48, 24), render::Shading::Smooth);
  sphere.color = Eigen::Vector3f(0.45f, 0.62f, 0.85f);
  scene.meshes.push_back(std::move(sphere));
  return scene;
}

render::Scene voxelHeightScene() {
  render::Scene scene;
  scene.platform = render::PlatformLayer(synthetic::rectanglePlatform(28, 22));
  scene.voxels = render::VoxelLayer::buildByHeight(synthetic::pyramidGrid());
  return scene;
}

// A section through the voxels and a mesh: the voxel layer is built from the voxels behind
// the plane so that the cut shows solid faces; the plane itself cuts the mesh.
render::Scene voxelClippedScene() {
  const Eigen::Vector4f plane(0.0f, -1.0f, 0.0f, -1.0f); // hides y < -1 (the front half)
  const core::VoxelGrid grid = synthetic::pyramidGrid();
  const std::vector<uint8_t> mask = render::clipMask(grid, plane);
  render::Scene scene;
  scene.platform = render::PlatformLayer(synthetic::rectanglePlatform(28, 22));
  scene.voxels = render::VoxelLayer::build(grid, render::voxelCenterHeights(grid), {1.0f, 23.0f},
                                           {.include = mask});
  scene.voxels->colormap = render::Colormap::Viridis;
  core::TriangleMesh sphere = synthetic::sphere(5.0, 32, 16);
  for (auto& v : sphere.vertices)
    v += Eigen::Vector3d(-3.0, 0.0, 24.0); // resting on the top step, cut in half by the plane
  render::MeshLayer ball(sphere, render::Shading::Smooth);
  ball.color = Eigen::Vector3f(0.85f, 0.35f, 0.30f);
  scene.meshes.push_back(std::move(ball));
  scene.clipPlane = plane;
  return scene;
}

std::vector<Case> cases() {
  return {{"stepped_mesh", steppedMeshScene},
          {"smooth_sphere", smoothSphereScene, -45.0f, 30.0f},
          {"voxels_height", voxelHeightScene},
          {"voxels_clipped", voxelClippedScene, -70.0f, 35.0f}};
}

render::Camera cameraFor(const Case& c, const render::Scene& scene) {
  return render::Camera::fit(scene.bounds(), c.azimuth, c.elevation, float(kWidth) / kHeight);
}

std::vector<char> fileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The same scene twice in one renderer, and once in a fresh renderer that feeds voxel faces
// the other way (instanced instead of pulled), must give the same pixels; the same image must
// encode to the same PNG bytes.
int checkDeterminism(render::GlContext& context, const fs::path& failureDir) {
  const Case c = cases()[2];
  const render::Scene scene = c.scene();
  const render::Camera camera = cameraFor(c, scene);
  render::Renderer first(
      context, {.width = kWidth, .height = kHeight, .voxelPath = render::VoxelDrawPath::Pulled});
  first.render(scene, camera);
  const render::Image a = first.readPixels();
  // Through a resize and back, which rebuilds the framebuffers.
  first.resize(kWidth / 2, kHeight / 3);
  first.render(scene, camera);
  if (first.readPixels().width != kWidth / 2) {
    std::fprintf(stderr, "FAIL determinism: resize did not take\n");
    return 1;
  }
  first.resize(kWidth, kHeight);
  first.render(scene, camera);
  const render::Image b = first.readPixels();
  render::Renderer second(
      context, {.width = kWidth, .height = kHeight, .voxelPath = render::VoxelDrawPath::Instanced});
  second.render(scene, camera);
  const render::Image d = second.readPixels();
  if (a.rgb != b.rgb) {
    std::fprintf(stderr, "FAIL determinism: repeated renders of %s differ (max %d)\n",
                 c.name.c_str(), render::compareImages(b, a, 0).maxChannelDifference);
    return 1;
  }
  if (a.rgb != d.rgb) {
    std::fprintf(stderr, "FAIL determinism: pulled and instanced voxels differ (max %d)\n",
                 render::compareImages(d, a, 0).maxChannelDifference);
    return 1;
  }
  fs::create_directories(failureDir);
  const fs::path p1 = failureDir / "determinism_1.png", p2 = failureDir / "determinism_2.png";
  render::writePng(a, p1);
  render::writePng(d, p2);
  const bool same = fileBytes(p1) == fileBytes(p2);
  fs::remove(p1);
  fs::remove(p2);
  if (!same) {
    std::fprintf(stderr, "FAIL determinism: the same image encoded to different PNG bytes\n");
    return 1;
  }
  std::printf("ok   determinism: repeated renders, both voxel paths and PNG encodings are "
              "byte-identical\n");
  return 0;
}

int run(const fs::path& goldenDir, const fs::path& failureDir) {
  std::unique_ptr<render::GlContext> context;
  try {
    context = render::createHeadlessContext();
  } catch (const render::ContextUnavailable& e) {
    std::printf("skipped: %s\n", e.what());
    return kSkip;
  }
  std::printf("context: %s\n", context->description().c_str());

  int failures = 0;
  {
    render::Renderer renderer(*context, {.width = kWidth, .height = kHeight});
    for (const Case& c : cases()) {
      const render::Scene scene = c.scene();
      renderer.render(scene, cameraFor(c, scene));
      failures += golden::compareWithGolden(renderer.readPixels(), goldenDir / (c.name + ".png"),
                                            failureDir);
    }
  }
  failures += checkDeterminism(*context, failureDir);
  return failures == 0 ? 0 : 1;
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <golden-dir> <failure-dir>\n", argv[0]);
    return 2;
  }
  try {
    return run(argv[1], argv[2]);
  } catch (const accrete::core::Error& e) {
    std::fprintf(stderr, "FAIL: %s\n", e.describe().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL: %s\n", e.what());
  }
  return 1;
}
