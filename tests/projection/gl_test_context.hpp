#pragma once
// A hidden GLFW window whose OpenGL context the GL tests and benchmark render with (under Xvfb:
// `xvfb-run -a`). pipeline/ never makes contexts; its callers do, like this.
#include <string>

struct GLFWwindow;

namespace air::test {

class HiddenGlContext {
 public:
  /// Requests an OpenGL `major`.`minor` core context (0.0: whatever the driver gives, legacy).
  explicit HiddenGlContext(int major = 3, int minor = 3);
  ~HiddenGlContext();
  HiddenGlContext(const HiddenGlContext&) = delete;
  HiddenGlContext& operator=(const HiddenGlContext&) = delete;

  bool ok() const { return window_ != nullptr; }
  /// Why there is no context (no display, no GL), when !ok().
  const std::string& error() const { return error_; }
  void makeCurrent();
  static void releaseCurrent();

 private:
  GLFWwindow* window_ = nullptr;
  std::string error_;
};

}  // namespace air::test
