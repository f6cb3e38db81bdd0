#pragma once

#include <memory>
#include <stdexcept>
#include <string>

namespace accrete::render {

// No OpenGL context of the kind asked for can be had here (no EGL device, no display, a
// driver without GL 3.3 core). what() is one line that says why; callers that can do without
// rendering (the screenshot tests) report it and skip.
class ContextUnavailable : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// An OpenGL 3.3 core context with its function pointers resolved by libepoxy. The Renderer
// draws into its own framebuffer, so a context needs no default framebuffer of any size.
class GlContext {
public:
  virtual ~GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes this the calling thread's current context.
  virtual void makeCurrent() = 0;
  // "<GL_RENDERER>, OpenGL <major>.<minor> <core|compatibility>", for example
  // "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 core".
  virtual std::string description() const = 0;

protected:
  GlContext() = default;
};

// A headless context through EGL without any window system: the EGL device platform on a real
// GPU first, then Mesa's surfaceless platform (llvmpipe without a GPU). Works with DISPLAY and
// EGL_PLATFORM unset. The new context is current on return. Throws ContextUnavailable.
std::unique_ptr<GlContext> createHeadlessContext();

// Whether createHeadlessContext() succeeds here, computed once per process by creating and
// destroying a context; the calling thread's current context is left as it was.
bool headlessAvailable();

// The description() of the calling thread's current context (see GlContext::description).
std::string describeCurrentContext();

} // namespace accrete::render
