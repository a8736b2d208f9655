#pragma once
// EglContext: an OpenGL core-profile context with no window and no display server, for
// rendering into framebuffer objects (tests, `mimic snapshot`, batch rendering on a farm).
//
// Contract: create() opens an EGL display on the surfaceless platform (Mesa: llvmpipe on a
// CPU-only machine, or the GPU's Mesa driver) or, failing that, on the first EGL device
// (EGL_EXT_platform_device: NVIDIA's driver), binds the desktop OpenGL API and creates a
// context of at least the requested core version without a surface. Every failure (no EGL
// display, no surfaceless support, no context) is an Error saying which step failed and the
// EGL error code, never an abort. A context is current on at most one thread: makeCurrent()
// binds it to the calling thread (an Error if another thread holds it). Several contexts may
// live in one process; they share the EGL display, which stays initialised until the process
// exits (terminating it would destroy the other contexts on it).

#include <memory>
#include <string>

#include "mimic/util/expected.h"

namespace mimic {

enum class EglPlatform {
  Automatic,    // surfaceless, then device
  Surfaceless,  // EGL_MESA_platform_surfaceless only
  Device,       // EGL_EXT_platform_device only
};

struct EglContextOptions {
  int glMajor = 3;
  int glMinor = 3;
  EglPlatform platform = EglPlatform::Automatic;
  bool debug = false;  // a debug context (KHR_debug messages)
  bool validate(std::string* error) const;
};

class EglContext {
 public:
  static Expected<std::unique_ptr<EglContext>> create(const EglContextOptions& options = {});
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  Status makeCurrent();
  // Unbinds the context from the calling thread (if it is current there).
  void releaseCurrent();

  // GL_VERSION and GL_RENDERER of the context, e.g. "4.5 (Core Profile) Mesa 22.3.6",
  // "llvmpipe (LLVM 15.0.6, 256 bits)"; and the EGL platform that was opened.
  const std::string& glVersion() const { return glVersion_; }
  const std::string& glRenderer() const { return glRenderer_; }
  const std::string& platformName() const { return platformName_; }

 private:
  EglContext() = default;

  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string glVersion_, glRenderer_, platformName_;
};

}  // namespace mimic
