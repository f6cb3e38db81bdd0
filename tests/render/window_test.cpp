// Opens a GLFW window (under Xvfb in CTest), renders a scene into the renderer's framebuffer,
// presents it and checks that the window's back buffer holds the same pixels. Exit 0 on
// success, 1 on failure, 77 when no display is available.

#include "synthetic.h"

#include "accrete/render/camera.h"
#include "accrete/render/image.h"
#include "accrete/render/renderer.h"
#include "accrete/render/scene.h"
#include "accrete/render/window.h"

#include <epoxy/gl.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <vector>

int main() {
  using namespace accrete;
  std::unique_ptr<render::Window> window;
  try {
    window = render::Window::create({.title = "accrete window test",
                                     .width = 320,
                                     .height = 200,
                                     .vsync = false,
                                     .visible = false});
  } catch (const render::ContextUnavailable& e) {
    std::printf("skipped: %s\n", e.what());
    return 77;
  }
  try {
    std::printf("context: %s\n", window->description().c_str());
    if (!window->nativeHandle()) {
      std::fprintf(stderr, "FAIL: no native handle\n");
      return 1;
    }
    const Eigen::Vector2i size = window->framebufferSize();
    render::Renderer renderer(*window, {.width = size.x(), .height = size.y()});
    render::Scene scene;
    scene.platform = render::PlatformLayer(synthetic::rectanglePlatform(32, 22));
    scene.voxels = render::VoxelLayer::buildByHeight(synthetic::pyramidGrid());
    renderer.render(scene, render::Camera::fit(scene.bounds(), -60.0f, 25.0f,
                                               float(size.x()) / float(size.y())));
    const render::Image expected = renderer.readPixels();

    window->present(renderer);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<uint8_t> bottomUp(expected.rgb.size());
    glReadPixels(0, 0, size.x(), size.y(), GL_RGB, GL_UNSIGNED_BYTE, bottomUp.data());
    render::Image actual(size.x(), size.y());
    const size_t row = size_t(3) * size_t(size.x());
    for (int y = 0; y < size.y(); ++y)
      std::memcpy(actual.rgb.data() + size_t(y) * row,
                  bottomUp.data() + size_t(size.y() - 1 - y) * row, row);
    window->swapBuffers();
    window->pollEvents();

    const render::ImageDiff diff = render::compareImages(actual, expected, 0);
    if (!diff.identical()) {
      std::fprintf(stderr, "FAIL: the window shows other pixels than rendered (max %d)\n",
                   diff.maxChannelDifference);
      return 1;
    }
    if (window->shouldClose()) {
      std::fprintf(stderr, "FAIL: a new window wants to close\n");
      return 1;
    }
    std::printf("ok   window: %dx%d presented identically\n", size.x(), size.y());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL: %s\n", e.what());
    return 1;
  }
}
