#include "mimic/render/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "gl_objects.h"

namespace mimic {

namespace {

std::string eglErrorText(const std::string& step) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", unsigned(eglGetError()));
  return std::string("EGL: ") + step + " failed (EGL error " + code + ")";
}

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p; p = std::strstr(p + n, name))
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

// Displays are initialised once and never terminated: eglTerminate would destroy the contexts
// of every other renderer on the same display (EGL hands out one display per platform), and
// Mesa unloads its driver on terminate, leaking a few allocations each time (LeakSanitizer
// reports them). Re-initialising an initialised display is a no-op, so no count is needed.
Status initializeDisplay(EGLDisplay display) {
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return Error{eglErrorText("eglInitialize")};
  return {};
}

EGLDisplay surfacelessDisplay(const char* clientExtensions, std::string* why) {
  if (!hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless")) {
    *why = "EGL_MESA_platform_surfaceless is not supported";
    return EGL_NO_DISPLAY;
  }
  auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  EGLDisplay d = getPlatformDisplay ? getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA,
                                                         EGL_DEFAULT_DISPLAY, nullptr)
                                    : EGL_NO_DISPLAY;
  if (d == EGL_NO_DISPLAY) *why = eglErrorText("eglGetPlatformDisplayEXT(surfaceless)");
  return d;
}

EGLDisplay deviceDisplay(const char* clientExtensions, std::string* why) {
  if (!hasExtension(clientExtensions, "EGL_EXT_platform_device")) {
    *why = "EGL_EXT_platform_device is not supported";
    return EGL_NO_DISPLAY;
  }
  auto queryDevices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  EGLDeviceEXT device = nullptr;
  EGLint count = 0;
  if (!queryDevices || !getPlatformDisplay || !queryDevices(1, &device, &count) || count < 1) {
    *why = "no EGL device found";
    return EGL_NO_DISPLAY;
  }
  EGLDisplay d = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
  if (d == EGL_NO_DISPLAY) *why = eglErrorText("eglGetPlatformDisplayEXT(device)");
  return d;
}

// The first platform that gives an initialised display; `name` says which.
Expected<EGLDisplay> openDisplay(EglPlatform platform, std::string* name) {
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  std::string whySurfaceless, whyDevice;
  if (platform != EglPlatform::Device) {
    EGLDisplay d = surfacelessDisplay(clientExtensions, &whySurfaceless);
    if (d != EGL_NO_DISPLAY) {
      Status st = initializeDisplay(d);
      if (st) {
        *name = "surfaceless";
        return d;
      }
      whySurfaceless = st.error().message;
    }
  }
  if (platform != EglPlatform::Surfaceless) {
    EGLDisplay d = deviceDisplay(clientExtensions, &whyDevice);
    if (d != EGL_NO_DISPLAY) {
      Status st = initializeDisplay(d);
      if (st) {
        *name = "device";
        return d;
      }
      whyDevice = st.error().message;
    }
  }
  std::string message = "EGL: no display for headless OpenGL";
  if (!whySurfaceless.empty()) message += "; surfaceless: " + whySurfaceless;
  if (!whyDevice.empty()) message += "; device: " + whyDevice;
  return Error{message + " (on Debian: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri)"};
}

}  // namespace

bool EglContextOptions::validate(std::string* error) const {
  if (glMajor < 3 || (glMajor == 3 && glMinor < 3) || glMinor < 0) {
    if (error) *error = "EGL context: Mimic needs OpenGL 3.3 or newer";
    return false;
  }
  return true;
}

Expected<std::unique_ptr<EglContext>> EglContext::create(const EglContextOptions& options) {
  std::string why;
  if (!options.validate(&why)) return Error{why};
  std::unique_ptr<EglContext> self(new EglContext());
  Expected<EGLDisplay> display = openDisplay(options.platform, &self->platformName_);
  if (!display) return display.error();
  self->display_ = *display;

  const char* extensions = eglQueryString(*display, EGL_EXTENSIONS);
  if (!hasExtension(extensions, "EGL_KHR_surfaceless_context"))
    return Error{"EGL: the " + self->platformName_ + " display lacks EGL_KHR_surfaceless_context"};
  if (!hasExtension(extensions, "EGL_KHR_no_config_context") &&
      !hasExtension(extensions, "EGL_MESA_configless_context"))
    return Error{"EGL: the " + self->platformName_ + " display lacks EGL_KHR_no_config_context"};
  if (!eglBindAPI(EGL_OPENGL_API)) return Error{eglErrorText("eglBindAPI(EGL_OPENGL_API)")};

  // EGL_CONTEXT_OPENGL_DEBUG is EGL 1.5; older drivers reject it, so only ask when wanted.
  std::vector<EGLint> attributes = {
      EGL_CONTEXT_MAJOR_VERSION,       options.glMajor,
      EGL_CONTEXT_MINOR_VERSION,       options.glMinor,
      EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT};
  if (options.debug) attributes.insert(attributes.end(), {EGL_CONTEXT_OPENGL_DEBUG, EGL_TRUE});
  attributes.push_back(EGL_NONE);
  self->context_ = eglCreateContext(*display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes.data());
  if (self->context_ == EGL_NO_CONTEXT) {
    self->context_ = nullptr;
    return Error{eglErrorText("eglCreateContext (OpenGL " + std::to_string(options.glMajor) + "." +
                              std::to_string(options.glMinor) + " core)")};
  }
  if (Status st = self->makeCurrent(); !st) return st.error();
  self->glVersion_ = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  self->glRenderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return self;
}

EglContext::~EglContext() {
  if (context_) {
    eglBindAPI(EGL_OPENGL_API);
    if (eglGetCurrentContext() == context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
}

Status EglContext::makeCurrent() {
  // The bound client API is per thread, and eglGetCurrentContext answers for it.
  if (!eglBindAPI(EGL_OPENGL_API)) return Error{eglErrorText("eglBindAPI(EGL_OPENGL_API)")};
  if (eglGetCurrentContext() == context_) return {};
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    return Error{eglErrorText("eglMakeCurrent")};
  return {};
}

void EglContext::releaseCurrent() {
  eglBindAPI(EGL_OPENGL_API);
  if (eglGetCurrentContext() == context_)
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

}  // namespace mimic
