#pragma once

#include "accrete/render/camera.h"
#include "accrete/render/context.h"
#include "accrete/render/image.h"
#include "accrete/render/scene.h"

#include <Eigen/Core>

#include <memory>
#include <stdexcept>

namespace accrete::render {

// A shader failed to compile or link; what() names the shader file and quotes the driver log.
class ShaderError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// How voxel faces reach the vertex shader (see shaders/voxel.vert). Both give the same image.
enum class VoxelDrawPath {
  Automatic, // Pulled on software rasterisers (llvmpipe), Instanced on GPUs
  Instanced, // one instance per face
  Pulled,    // one draw, records fetched from buffer textures
};

struct RendererOptions {
  int width = 1280;
  int height = 800;
  // MSAA samples, resolved into a single-sample texture (deterministic on llvmpipe). 4x costs
  // llvmpipe about three times the frame time of 1: a GUI may use 1 while the view moves.
  int samples = 4;
  // A vertical gradient, top to bottom.
  Eigen::Vector3f backgroundTop{0.95f, 0.96f, 0.97f};
  Eigen::Vector3f backgroundBottom{0.74f, 0.77f, 0.81f};
  VoxelDrawPath voxelPath = VoxelDrawPath::Automatic;
  // Wait for the GPU at the end of render() so that RenderStats::drawMs is the real draw time
  // (benchmarks); off for the GUI, where it would stall the frame.
  bool finishForTiming = false;
};

// What the last render() did, for the GUI's status line and for benchmarks.
struct RenderStats {
  int64_t triangles = 0;  // mesh and platform triangles drawn
  int64_t voxelFaces = 0; // exposed voxel faces drawn
  double uploadMs = 0.0;  // time spent uploading changed layers
  double drawMs = 0.0;    // first draw call to resolve; includes GPU time with finishForTiming
};

// Draws a Scene into a framebuffer it owns (RGBA8 colour + depth). Construct it with the
// context it will draw with; that context must outlive it and be current whenever a member
// is called. The same scene, size and camera give the same pixels on the same driver.
class Renderer {
public:
  explicit Renderer(GlContext& context, const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  void resize(int width, int height);
  int width() const;
  int height() const;
  // MSAA samples from the next render() on (clamped to what the driver offers; the targets are
  // rebuilt when it changes): a GUI draws at 1 while the camera moves, at full quality after.
  void setSamples(int samples);
  int samples() const;

  // Draws the background and every visible layer, uploading layers whose generation changed.
  void render(const Scene& scene, const Camera& camera);
  // The last render() as RGB, top row first.
  Image readPixels() const;

  // The single-sample result (GL_RGBA8 texture, rows bottom first as usual in GL: give
  // ImGui::Image uv0 = (0, 1), uv1 = (1, 0)), for blitting into a window or an ImGui panel.
  unsigned int colorTexture() const;
  unsigned int framebuffer() const;
  // Copies the result into the current context's default framebuffer (a window), scaled to
  // width x height pixels.
  void blitToDefaultFramebuffer(int width, int height) const;

  const RenderStats& lastStats() const;
  // The path Automatic resolved to on this context.
  VoxelDrawPath voxelPath() const;
  GlContext& context() const;

  // Drops every GPU copy of scene layers (the next render uploads them again).
  void releaseSceneBuffers();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace accrete::render
