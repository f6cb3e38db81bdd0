// accrete_render_bench [width height]
//
// Times the voxel layer on synthetic grids of about 0.5 M voxels: a solid sphere (few exposed
// faces per voxel) and two gyroid lattices (many): face extraction, re-colouring, and frames
// with 4x MSAA and without, through both voxel draw paths. Headless.

#include "synthetic.h"

#include "accrete/render/camera.h"
#include "accrete/render/context.h"
#include "accrete/render/image.h"
#include "accrete/render/renderer.h"
#include "accrete/render/scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using namespace accrete;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

struct Frames {
  double first = 0, upload = 0, steady = 0, recoloured = 0, scalarUpload = 0;
  render::VoxelDrawPath path = render::VoxelDrawPath::Automatic;
};

// First frame (with upload), the median of 5 steady frames and a frame after re-colouring.
Frames measure(render::GlContext& context, render::Scene& scene, const render::Camera& camera,
               const std::vector<float>& heights, const std::vector<float>& other, int width,
               int height, int samples, render::VoxelDrawPath path) {
  render::Renderer renderer(context, {.width = width,
                                      .height = height,
                                      .samples = samples,
                                      .voxelPath = path,
                                      .finishForTiming = true});
  Frames result;
  result.path = renderer.voxelPath();
  scene.voxels->setScalars(heights);
  const auto firstStart = Clock::now();
  renderer.render(scene, camera);
  result.first = msSince(firstStart);
  result.upload = renderer.lastStats().uploadMs;
  std::vector<double> frames;
  for (int f = 0; f < 5; ++f) {
    renderer.render(scene, camera);
    frames.push_back(renderer.lastStats().drawMs);
  }
  result.steady = median(frames);
  scene.voxels->setScalars(other);
  renderer.render(scene, camera);
  result.scalarUpload = renderer.lastStats().uploadMs;
  result.recoloured = renderer.lastStats().uploadMs + renderer.lastStats().drawMs;
  return result;
}

void bench(const char* name, const core::VoxelGrid& grid, render::GlContext& context, int width,
           int height) {
  const auto buildStart = Clock::now();
  render::Scene scene;
  scene.voxels = render::VoxelLayer::buildByHeight(grid);
  const double buildMs = msSince(buildStart);

  const std::vector<float> heights = render::voxelCenterHeights(grid);
  std::vector<float> other(size_t(grid.size()));
  for (size_t v = 0; v < other.size(); ++v)
    other[v] = float(grid.voxels[v].x());
  const auto recolourStart = Clock::now();
  scene.voxels->setScalars(other);
  const double recolourMs = msSince(recolourStart);

  const double half = 0.5 * grid.width * grid.dims.x();
  scene.platform = render::PlatformLayer(synthetic::rectanglePlatform(half * 1.1, half * 1.1));
  const render::Camera camera =
      render::Camera::fit(scene.bounds(), -60.0f, 25.0f, float(width) / float(height));

  std::printf("%s: %lld voxels, %zu exposed faces (%.2f per voxel), %dx%d\n", name,
              static_cast<long long>(grid.size()), scene.voxels->faces().size(),
              double(scene.voxels->faces().size()) / double(grid.size()), width, height);
  std::printf("  build layer (faces + height scalars)  %7.1f ms\n", buildMs);
  std::printf("  setScalars (re-colour, CPU)           %7.1f ms\n", recolourMs);
  for (int samples : {4, 1})
    for (render::VoxelDrawPath path :
         {render::VoxelDrawPath::Pulled, render::VoxelDrawPath::Instanced}) {
      const Frames f =
          measure(context, scene, camera, heights, other, width, height, samples, path);
      std::printf("  %dx MSAA %-9s first %7.1f ms (upload %5.1f)  steady %7.1f ms  "
                  "re-coloured %7.1f ms (upload %4.1f)\n",
                  samples, f.path == render::VoxelDrawPath::Pulled ? "pulled" : "instanced",
                  f.first, f.upload, f.steady, f.recoloured, f.scalarUpload);
    }

  render::Renderer renderer(context, {.width = width, .height = height});
  scene.voxels->setScalars(heights);
  renderer.render(scene, camera);
  const auto readStart = Clock::now();
  const render::Image image = renderer.readPixels();
  std::printf("  readPixels                            %7.1f ms\n", msSince(readStart));
  if (const char* dir = std::getenv("ACCRETE_BENCH_PNG_DIR"))
    render::writePng(image, std::string(dir) + "/bench_" + name + ".png");
}

// A gyroid lattice filling about half of an n^3 box; a shorter period exposes more faces.
core::VoxelGrid gyroid(int n, double period) {
  return synthetic::voxelGrid({n, n, n}, 0.8, [&](int i, int j, int k) {
    const double s = 2.0 * 3.14159265358979 / period;
    const double x = i * s, y = j * s, z = k * s;
    return std::sin(x) * std::cos(y) + std::sin(y) * std::cos(z) + std::sin(z) * std::cos(x) > 0.0;
  });
}

} // namespace

int main(int argc, char** argv) {
  const int width = argc > 2 ? std::atoi(argv[1]) : 1280;
  const int height = argc > 2 ? std::atoi(argv[2]) : 800;
  std::unique_ptr<render::GlContext> context;
  try {
    context = render::createHeadlessContext();
  } catch (const render::ContextUnavailable& e) {
    std::printf("skipped: %s\n", e.what());
    return 77;
  }
  std::printf("context: %s\n", context->description().c_str());

  // Solid sphere of radius 50 cells: 4/3 pi 50^3 = 0.52 M voxels.
  const int n = 100;
  const auto sphereStart = Clock::now();
  const core::VoxelGrid sphere = synthetic::voxelGrid({n, n, n}, 0.8, [&](int i, int j, int k) {
    const double x = i + 0.5 - n / 2.0, y = j + 0.5 - n / 2.0, z = k + 0.5 - n / 2.0;
    return x * x + y * y + z * z < 50.0 * 50.0;
  });
  std::printf("(sphere grid made in %.0f ms)\n", msSince(sphereStart));
  bench("sphere", sphere, *context, width, height);

  bench("gyroid_coarse", gyroid(n, 12.0), *context, width, height);
  bench("gyroid_fine", gyroid(n, 7.0), *context, width, height);
  return 0;
}
