#include "gl_test_context.hpp"

#include <GLFW/glfw3.h>

namespace air::test {

namespace {
std::string g_last_error;
void onError(int, const char* description) {
  g_last_error = description;
}
}  // namespace

HiddenGlContext::HiddenGlContext(int major, int minor) {
  glfwSetErrorCallback(onError);
  if (glfwInit() != GLFW_TRUE) {
    error_ = "glfwInit failed (" + g_last_error + "); is there a display? Run under xvfb-run -a";
    return;
  }
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  if (major > 0) {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, major);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, minor);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  }
  window_ = glfwCreateWindow(64, 64, "air test", nullptr, nullptr);
  if (window_ == nullptr) {
    error_ = "no OpenGL " + std::to_string(major) + "." + std::to_string(minor) +
             " context: " + g_last_error;
    return;
  }
  glfwMakeContextCurrent(window_);
}

HiddenGlContext::~HiddenGlContext() {
  if (window_ != nullptr) {
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(window_);
  }
}

void HiddenGlContext::makeCurrent() {
  glfwMakeContextCurrent(window_);
}

void HiddenGlContext::releaseCurrent() {
  glfwMakeContextCurrent(nullptr);
}

}  // namespace air::test
