#include "devices/display_probe.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <mutex>

namespace air::dev {

namespace {

std::string g_glfw_error;

void onGlfwError(int /*code*/, const char* description) {
  g_glfw_error = description != nullptr ? description : "unknown GLFW error";
}

}  // namespace

DisplayInfo probeDisplay() {
  static std::mutex mutex;  // GLFW is not thread-safe
  std::lock_guard<std::mutex> lock(mutex);
  DisplayInfo info;
  if (const char* d = std::getenv("WAYLAND_DISPLAY"); d != nullptr && d[0] != '\0')
    info.display = std::string("wayland ") + d;
  if (const char* d = std::getenv("DISPLAY"); d != nullptr && d[0] != '\0') info.display = d;
  g_glfw_error.clear();
  glfwSetErrorCallback(onGlfwError);
  if (glfwInit() != GLFW_TRUE) {
    info.error = g_glfw_error.empty() ? "GLFW cannot start" : g_glfw_error;
    return info;
  }
  info.available = true;
  int count = 0;
  GLFWmonitor** monitors = glfwGetMonitors(&count);
  GLFWmonitor* primary = glfwGetPrimaryMonitor();
  for (int i = 0; i < count; ++i) {
    MonitorInfo m;
    const char* name = glfwGetMonitorName(monitors[i]);
    m.name = name != nullptr ? name : "";
    if (const GLFWvidmode* mode = glfwGetVideoMode(monitors[i])) {
      m.width = mode->width;
      m.height = mode->height;
      m.refresh_hz = mode->refreshRate;
    }
    glfwGetMonitorPos(monitors[i], &m.x, &m.y);
    m.primary = monitors[i] == primary;
    info.monitors.push_back(m);
  }
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  g_glfw_error.clear();
  GLFWwindow* window = glfwCreateWindow(64, 64, "air doctor", nullptr, nullptr);
  if (window == nullptr) {
    info.gl_error = g_glfw_error.empty() ? "no OpenGL 3.3 core context" : g_glfw_error;
  } else {
    glfwMakeContextCurrent(window);
    // Through GLFW's loader: no GL library is linked for two strings.
    using GetString = const unsigned char* (*)(unsigned int);
    auto get = reinterpret_cast<GetString>(glfwGetProcAddress("glGetString"));
    constexpr unsigned int kVersion = 0x1F02;   // GL_VERSION
    constexpr unsigned int kRenderer = 0x1F01;  // GL_RENDERER
    if (get != nullptr) {
      if (const unsigned char* v = get(kVersion))
        info.gl_version = reinterpret_cast<const char*>(v);
      if (const unsigned char* r = get(kRenderer))
        info.gl_renderer = reinterpret_cast<const char*>(r);
    }
    info.gl33 = !info.gl_version.empty();
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(window);
  }
  glfwTerminate();
  return info;
}

}  // namespace air::dev
