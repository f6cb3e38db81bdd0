// The only file that includes GLFW.

#include "accrete/render/renderer.h"
#include "accrete/render/window.h"

#include <epoxy/gl.h>

#include <GLFW/glfw3.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <vector>

namespace accrete::render {
namespace {

// GLFW reports errors through a callback; keep the last one for ContextUnavailable messages.
std::string lastGlfwError;
int liveWindows = 0;
std::mutex glfwMutex;

void onGlfwError(int code, const char* description) {
  lastGlfwError = description ? description : ("GLFW error " + std::to_string(code));
}

GLFWwindow* asGlfw(void* handle) {
  return static_cast<GLFWwindow*>(handle);
}

} // namespace

// GLFW's per-window callbacks, with access to the Window they report to.
struct WindowCallbacks {
  static void onDrop(GLFWwindow* handle, int count, const char** paths) {
    auto* window = static_cast<Window*>(glfwGetWindowUserPointer(handle));
    if (!window)
      return;
    // GLFW frees the strings when the callback returns: copy them.
    for (int i = 0; i < count; ++i)
      if (paths[i])
        window->dropped_.emplace_back(paths[i]);
  }
};

std::unique_ptr<Window> Window::create(const WindowOptions& options) {
  std::lock_guard lock(glfwMutex);
  glfwSetErrorCallback(onGlfwError);
  lastGlfwError.clear();
  if (liveWindows == 0 && !glfwInit())
    throw ContextUnavailable("cannot open a window: " + (lastGlfwError.empty()
                                                             ? std::string("glfwInit failed")
                                                             : lastGlfwError));

  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  // The renderer draws into its own multisampled framebuffer; the window needs no depth or MSAA.
  glfwWindowHint(GLFW_DEPTH_BITS, 0);
  glfwWindowHint(GLFW_STENCIL_BITS, 0);
  glfwWindowHint(GLFW_SAMPLES, 0);

  GLFWwindow* window =
      glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
  if (!window) {
    const std::string reason = lastGlfwError.empty() ? "glfwCreateWindow failed" : lastGlfwError;
    if (liveWindows == 0)
      glfwTerminate();
    throw ContextUnavailable("cannot open an OpenGL 3.3 core window: " + reason);
  }
  ++liveWindows;
  glfwMakeContextCurrent(window);
  glfwSwapInterval(options.vsync ? 1 : 0);
  std::unique_ptr<Window> out(new Window(window));
  glfwSetWindowUserPointer(window, out.get());
  glfwSetDropCallback(window, WindowCallbacks::onDrop);
  return out;
}

Window::Window(void* handle) : handle_(handle) {}

Window::~Window() {
  std::lock_guard lock(glfwMutex);
  if (glfwGetCurrentContext() == asGlfw(handle_))
    glfwMakeContextCurrent(nullptr);
  glfwSetDropCallback(asGlfw(handle_), nullptr);
  glfwSetWindowUserPointer(asGlfw(handle_), nullptr);
  glfwDestroyWindow(asGlfw(handle_));
  if (--liveWindows == 0)
    glfwTerminate();
}

void Window::makeCurrent() {
  glfwMakeContextCurrent(asGlfw(handle_));
}

std::string Window::description() const {
  GLFWwindow* previous = glfwGetCurrentContext();
  glfwMakeContextCurrent(asGlfw(handle_));
  std::string text = describeCurrentContext();
  glfwMakeContextCurrent(previous);
  return text;
}

void* Window::nativeHandle() const {
  return handle_;
}

bool Window::shouldClose() const {
  return glfwWindowShouldClose(asGlfw(handle_)) != 0;
}

void Window::setShouldClose(bool close) {
  glfwSetWindowShouldClose(asGlfw(handle_), close ? GLFW_TRUE : GLFW_FALSE);
}

void Window::swapBuffers() {
  glfwSwapBuffers(asGlfw(handle_));
}

void Window::pollEvents() {
  glfwPollEvents();
}

void Window::waitEvents(double timeoutSeconds) {
  glfwWaitEventsTimeout(timeoutSeconds);
}

std::vector<std::string> Window::takeDroppedPaths() {
  std::vector<std::string> out;
  out.swap(dropped_);
  return out;
}

Eigen::Vector2i Window::framebufferSize() const {
  int width = 0, height = 0;
  glfwGetFramebufferSize(asGlfw(handle_), &width, &height);
  return {width, height};
}

Eigen::Vector2i Window::windowSize() const {
  int width = 0, height = 0;
  glfwGetWindowSize(asGlfw(handle_), &width, &height);
  return {width, height};
}

Image Window::readFramebuffer() const {
  const Eigen::Vector2i size = framebufferSize();
  Image image(size.x(), size.y());
  if (image.empty())
    return image;
  std::vector<uint8_t> rows(image.rgb.size());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, size.x(), size.y(), GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  // OpenGL rows start at the bottom.
  const size_t stride = 3 * size_t(size.x());
  for (int y = 0; y < size.y(); ++y)
    std::copy_n(rows.data() + size_t(size.y() - 1 - y) * stride, stride,
                image.rgb.data() + size_t(y) * stride);
  return image;
}

void Window::present(const Renderer& renderer) {
  const Eigen::Vector2i size = framebufferSize();
  renderer.blitToDefaultFramebuffer(size.x(), size.y());
}

} // namespace accrete::render
