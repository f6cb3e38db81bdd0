#include "accrete/render/context.h"

#include <epoxy/gl.h>

#include <string>

namespace accrete::render {

std::string describeCurrentContext() {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  GLint major = 0, minor = 0, profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor >= 32)
    glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  const bool core = (profile & GL_CONTEXT_CORE_PROFILE_BIT) != 0;
  return std::string(renderer ? renderer : "unknown renderer") + ", OpenGL " +
         std::to_string(major) + "." + std::to_string(minor) + (core ? " core" : " compatibility");
}

#ifndef ACCRETE_RENDER_HAS_EGL
std::unique_ptr<GlContext> createHeadlessContext() {
  throw ContextUnavailable("headless rendering is not built in (ACCRETE_WITH_EGL=OFF)");
}

bool headlessAvailable() {
  return false;
}
#endif

} // namespace accrete::render
