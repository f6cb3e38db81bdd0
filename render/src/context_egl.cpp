// The only file that includes EGL. EGL is reached through libepoxy, which loads libEGL.so.1
// at run time, so a machine without EGL gets ContextUnavailable instead of a loader error.

#include "accrete/render/context.h"

#include <dlfcn.h>
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace accrete::render {
namespace {

std::string eglErrorName(EGLint error) {
  switch (error) {
  case EGL_SUCCESS:
    return "EGL_SUCCESS";
  case EGL_NOT_INITIALIZED:
    return "EGL_NOT_INITIALIZED";
  case EGL_BAD_ACCESS:
    return "EGL_BAD_ACCESS";
  case EGL_BAD_ALLOC:
    return "EGL_BAD_ALLOC";
  case EGL_BAD_ATTRIBUTE:
    return "EGL_BAD_ATTRIBUTE";
  case EGL_BAD_CONFIG:
    return "EGL_BAD_CONFIG";
  case EGL_BAD_CONTEXT:
    return "EGL_BAD_CONTEXT";
  case EGL_BAD_DISPLAY:
    return "EGL_BAD_DISPLAY";
  case EGL_BAD_MATCH:
    return "EGL_BAD_MATCH";
  case EGL_BAD_PARAMETER:
    return "EGL_BAD_PARAMETER";
  case EGL_BAD_SURFACE:
    return "EGL_BAD_SURFACE";
  default:
    return "EGL error " + std::to_string(error);
  }
}

bool hasExtension(EGLDisplay display, const char* name) {
  const char* list = eglQueryString(display, EGL_EXTENSIONS);
  return list && epoxy_extension_in_string(list, name);
}

// eglInitialize is not reference counted and eglTerminate ends every context on a display, so
// count our own users of each display.
std::mutex displayMutex;
std::map<EGLDisplay, int> displayUsers;

void retainDisplay(EGLDisplay display) {
  std::lock_guard lock(displayMutex);
  ++displayUsers[display];
}

void releaseDisplay(EGLDisplay display) {
  std::lock_guard lock(displayMutex);
  if (--displayUsers[display] == 0) {
    displayUsers.erase(display);
    eglTerminate(display);
  }
}

class EglContext final : public GlContext {
public:
  EglContext(EGLDisplay display, EGLContext context) : display_(display), context_(context) {}

  ~EglContext() override {
    if (eglGetCurrentContext() == context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    releaseDisplay(display_);
  }

  void makeCurrent() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw ContextUnavailable("eglMakeCurrent failed: " + eglErrorName(eglGetError()));
  }

  std::string description() const override {
    // GL strings need the context current; restore whatever was current before.
    EGLContext previous = eglGetCurrentContext();
    EGLDisplay previousDisplay = eglGetCurrentDisplay();
    EGLSurface previousDraw = eglGetCurrentSurface(EGL_DRAW);
    EGLSurface previousRead = eglGetCurrentSurface(EGL_READ);
    if (previous != context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_);
    std::string text = describeCurrentContext();
    if (previous != context_) {
      if (previous == EGL_NO_CONTEXT)
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      else
        eglMakeCurrent(previousDisplay, previousDraw, previousRead, previous);
    }
    return text;
  }

private:
  EGLDisplay display_;
  EGLContext context_;
};

#if defined(__SANITIZE_ADDRESS__)
// Mesa's software driver keeps what it allocates once (under pthread_once) in its own globals,
// and the driver is unloaded at exit before LeakSanitizer looks, which then takes that memory
// for a leak it cannot name. Kept loaded, the memory stays reachable. Sanitizer builds only.
void keepMesaDriverLoaded() {
  static const bool kept = [] {
    for (const char* path : {"/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so",
                             "/usr/lib/x86_64-linux-gnu/dri/kms_swrast_dri.so"})
      dlopen(path, RTLD_NOW | RTLD_NODELETE);
    return true;
  }();
  (void)kept;
}
#endif

// Initialises display and creates a current 3.3 core context on it without a surface, or
// returns EGL_NO_CONTEXT with why in reason. Takes over the display's initialisation.
EGLContext createContextOn(EGLDisplay display, std::string& reason) {
#if defined(__SANITIZE_ADDRESS__)
  keepMesaDriverLoaded();
#endif
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    reason = "eglInitialize failed: " + eglErrorName(eglGetError());
    return EGL_NO_CONTEXT;
  }
  retainDisplay(display);
  auto fail = [&](std::string why) {
    reason = std::move(why);
    releaseDisplay(display);
    return EGL_NO_CONTEXT;
  };
  if (major * 10 + minor < 15 && !hasExtension(display, "EGL_KHR_create_context"))
    return fail("EGL " + std::to_string(major) + "." + std::to_string(minor) +
                " without EGL_KHR_create_context cannot request a core profile");
  if (!hasExtension(display, "EGL_KHR_surfaceless_context"))
    return fail("EGL_KHR_surfaceless_context is missing");
  if (!eglBindAPI(EGL_OPENGL_API))
    return fail("eglBindAPI(EGL_OPENGL_API) failed: " + eglErrorName(eglGetError()));

  // Any config will do (we draw into our own framebuffer); prefer one, else go without.
  const EGLint configAttributes[] = {EGL_SURFACE_TYPE,
                                     EGL_PBUFFER_BIT,
                                     EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_BIT,
                                     EGL_RED_SIZE,
                                     8,
                                     EGL_GREEN_SIZE,
                                     8,
                                     EGL_BLUE_SIZE,
                                     8,
                                     EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configCount = 0;
  if (!eglChooseConfig(display, configAttributes, &config, 1, &configCount) || configCount < 1) {
    if (!hasExtension(display, "EGL_KHR_no_config_context"))
      return fail("no EGL config renders OpenGL");
    config = EGL_NO_CONFIG_KHR;
  }

  const EGLint contextAttributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                      3,
                                      EGL_CONTEXT_MINOR_VERSION,
                                      3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                      EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttributes);
  if (context == EGL_NO_CONTEXT)
    return fail("no OpenGL 3.3 core context: " + eglErrorName(eglGetError()));
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    const EGLint error = eglGetError();
    eglDestroyContext(display, context);
    return fail("surfaceless eglMakeCurrent failed: " + eglErrorName(error));
  }
  return context;
}

// Mesa's software device (llvmpipe) is also listed as an EGL device; the surfaceless platform
// reaches it anyway, so the device platform is only for real GPUs.
bool isSoftwareDevice(EGLDeviceEXT device) {
  const char* extensions = eglQueryDeviceStringEXT(device, EGL_EXTENSIONS);
  return extensions && epoxy_extension_in_string(extensions, "EGL_MESA_device_software");
}

} // namespace

std::unique_ptr<GlContext> createHeadlessContext() {
  if (!epoxy_has_egl())
    throw ContextUnavailable("no EGL library (libEGL.so.1) could be loaded");

  // Client extensions: EGL_NO_DISPLAY asks for the ones that need no display.
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client)
    throw ContextUnavailable("EGL has no client extensions (no EGL vendor library?)");
  const bool platformBase = epoxy_extension_in_string(client, "EGL_EXT_platform_base");
  if (!platformBase)
    throw ContextUnavailable("no EGL driver can pick a platform (EGL_EXT_platform_base is "
                             "missing; is an EGL vendor library such as Mesa's installed?)");

  std::vector<std::string> reasons;

  if (epoxy_extension_in_string(client, "EGL_EXT_platform_device") &&
      (epoxy_extension_in_string(client, "EGL_EXT_device_enumeration") ||
       epoxy_extension_in_string(client, "EGL_EXT_device_base"))) {
    EGLint count = 0;
    if (eglQueryDevicesEXT(0, nullptr, &count) && count > 0) {
      std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
      eglQueryDevicesEXT(count, devices.data(), &count);
      for (EGLint d = 0; d < count; ++d) {
        if (isSoftwareDevice(devices[size_t(d)]))
          continue;
        EGLDisplay display =
            eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[size_t(d)], nullptr);
        if (display == EGL_NO_DISPLAY)
          continue;
        std::string reason;
        EGLContext context = createContextOn(display, reason);
        if (context != EGL_NO_CONTEXT)
          return std::make_unique<EglContext>(display, context);
        reasons.push_back("device " + std::to_string(d) + ": " + reason);
      }
    }
  }

  if (epoxy_extension_in_string(client, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay display =
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY) {
      reasons.push_back("surfaceless: no display (" + eglErrorName(eglGetError()) + ")");
    } else {
      std::string reason;
      EGLContext context = createContextOn(display, reason);
      if (context != EGL_NO_CONTEXT)
        return std::make_unique<EglContext>(display, context);
      reasons.push_back("surfaceless: " + reason);
    }
  } else {
    reasons.push_back("EGL_MESA_platform_surfaceless is missing");
  }

  std::string message = "no headless OpenGL 3.3 core context";
  for (size_t r = 0; r < reasons.size(); ++r)
    message += (r == 0 ? ": " : "; ") + reasons[r];
  if (reasons.empty())
    message += ": no GPU device and no surfaceless platform";
  throw ContextUnavailable(message);
}

bool headlessAvailable() {
  static const bool available = [] {
    EGLContext previous = EGL_NO_CONTEXT;
    EGLDisplay previousDisplay = EGL_NO_DISPLAY;
    EGLSurface previousDraw = EGL_NO_SURFACE, previousRead = EGL_NO_SURFACE;
    if (epoxy_has_egl()) {
      previous = eglGetCurrentContext();
      previousDisplay = eglGetCurrentDisplay();
      previousDraw = eglGetCurrentSurface(EGL_DRAW);
      previousRead = eglGetCurrentSurface(EGL_READ);
    }
    bool ok = false;
    try {
      ok = createHeadlessContext() != nullptr;
    } catch (const ContextUnavailable&) {
      ok = false;
    }
    if (previous != EGL_NO_CONTEXT)
      eglMakeCurrent(previousDisplay, previousDraw, previousRead, previous);
    return ok;
  }();
  return available;
}

} // namespace accrete::render
