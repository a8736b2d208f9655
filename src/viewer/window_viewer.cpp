// The viewer in a GLFW window.
#include <chrono>
#include <string>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <imgui.h>

#include "mimic/viewer/viewer_host.h"

namespace mimic {

namespace {

std::string lastGlfwError() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

// Owns glfwInit/glfwTerminate and the window.
struct GlfwSession {
  GLFWwindow* window = nullptr;
  bool initialised = false;
  ~GlfwSession() {
    if (window) glfwDestroyWindow(window);
    if (initialised) glfwTerminate();
  }
};

}  // namespace

Status runViewerWindow(ViewerDocument document, const WindowOptions& options) {
  GlfwSession glfw;
  if (!glfwInit())
    return Error{"cannot open a window: " + lastGlfwError() +
                 " (no display? `mimic view SCENE --script FILE` runs offscreen)"};
  glfw.initialised = true;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  const std::string title =
      "Mimic - " + (document.path().empty() ? std::string("untitled") : document.path().string());
  glfw.window = glfwCreateWindow(options.width, options.height, title.c_str(), nullptr, nullptr);
  if (!glfw.window) return Error{"cannot open an OpenGL 3.3 core window: " + lastGlfwError()};
  glfwMakeContextCurrent(glfw.window);
  glfwSwapInterval(options.vsync ? 1 : 0);

  Expected<std::unique_ptr<Viewer>> viewer = Viewer::create(std::move(document), options.viewer);
  if (!viewer) return viewer.error();
  if (!ImGui_ImplGlfw_InitForOpenGL(glfw.window, true))
    return Error{"Dear ImGui's GLFW backend could not start"};
  glfwSetWindowUserPointer(glfw.window, viewer->get());
  // Closing the window asks first when there are unsaved changes.
  glfwSetWindowCloseCallback(glfw.window, [](GLFWwindow* w) {
    glfwSetWindowShouldClose(w, GLFW_FALSE);
    static_cast<Viewer*>(glfwGetWindowUserPointer(w))->requestQuit();
  });

  using Clock = std::chrono::steady_clock;
  Clock::time_point last = Clock::now();
  Status result;
  while (!(*viewer)->shouldQuit()) {
    glfwPollEvents();
    const Clock::time_point now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - last).count();
    last = now;
    int width = 0, height = 0;
    glfwGetFramebufferSize(glfw.window, &width, &height);
    if (width <= 0 || height <= 0) {  // minimised
      glfwWaitEventsTimeout(0.1);
      continue;
    }
    ImGui_ImplGlfw_NewFrame();
    FrameTarget target;
    target.width = width;
    target.height = height;
    if (Status st = (*viewer)->frame(elapsed, target); !st) {
      result = st;
      break;
    }
    glfwSwapBuffers(glfw.window);
  }
  ImGui_ImplGlfw_Shutdown();
  viewer->reset();
  return result;
}

}  // namespace mimic
