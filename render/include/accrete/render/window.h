#pragma once

#include "accrete/render/context.h"
#include "accrete/render/image.h"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace accrete::render {

class Renderer;

struct WindowOptions {
  std::string title = "Accrete";
  int width = 1280;
  int height = 800;
  bool vsync = true;
  bool visible = true;
};

// A GLFW window with an OpenGL 3.3 core context. GLFW is initialised with the first window and
// terminated with the last; all calls belong on the main thread.
class Window : public GlContext {
public:
  // Throws ContextUnavailable when there is no display (GLFW 3.3 needs X11; use Xvfb for
  // tests) or no GL 3.3 core context.
  static std::unique_ptr<Window> create(const WindowOptions& options = {});
  ~Window() override;

  void makeCurrent() override;
  std::string description() const override;

  // The GLFWwindow*, for ImGui's GLFW backend; opaque so that no header here includes GLFW.
  void* nativeHandle() const;

  bool shouldClose() const;
  void setShouldClose(bool close);
  void swapBuffers();
  void pollEvents();
  // Blocks until an event arrives or timeoutSeconds pass (an idle GUI need not spin).
  void waitEvents(double timeoutSeconds);

  // The paths of the files dropped on the window since the last call (UTF-8, in the order the
  // desktop gave them), gathered while events are polled; poll once per frame.
  std::vector<std::string> takeDroppedPaths();

  Eigen::Vector2i framebufferSize() const; // pixels
  Eigen::Vector2i windowSize() const;      // screen coordinates

  // Copies the renderer's last image over the whole default framebuffer; call before drawing
  // any overlay (ImGui) and swapBuffers().
  void present(const Renderer& renderer);

  // The back buffer as drawn so far (the 3D view and any overlay), RGB, top row first: a
  // screenshot of the whole window, panels included. Call before swapBuffers().
  Image readFramebuffer() const;

private:
  explicit Window(void* handle);
  friend struct WindowCallbacks;
  void* handle_ = nullptr;
  std::vector<std::string> dropped_;
};

} // namespace accrete::render
