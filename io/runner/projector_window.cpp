#include "runner/projector_window.hpp"

#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations.
#include <GLFW/glfw3.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>

#include "ports/device_ports.hpp"

namespace air {

namespace {

constexpr const char* kVertex = R"(#version 330 core
const vec2 corners[4] = vec2[](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));
out vec2 uv;
void main() {
  vec2 c = corners[gl_VertexID];
  uv = vec2(0.5 * (c.x + 1.0), 0.5 * (1.0 - c.y));  // row 0 of the image at the top
  gl_Position = vec4(c, 0.0, 1.0);
})";
constexpr const char* kFragment = R"(#version 330 core
in vec2 uv;
uniform sampler2D image;
out vec4 colour;
void main() { colour = vec4(texture(image, uv).rgb, 1.0); })";

GLuint compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok == 0) {
    char log[1024] = {0};
    glGetShaderInfoLog(s, sizeof(log), nullptr, log);
    throw DeviceError(std::string("projector window: shader does not compile: ") + log);
  }
  return s;
}

}  // namespace

struct ProjectorWindow::Impl {
  GLFWwindow* window = nullptr;
  GLuint program = 0, texture = 0, vao = 0;
  std::string description;
  std::string monitor;  ///< the monitor it is fullscreen on; empty when windowed
  int width = 0, height = 0;
  bool have_image = false;
  void draw();
  void goWindowed();
};

namespace {

std::vector<ProjectorWindow*>& openWindows() {
  static std::vector<ProjectorWindow*> windows;
  return windows;
}

void onMonitor(GLFWmonitor* monitor, int event) {
  if (event != GLFW_DISCONNECTED) return;
  const char* name = glfwGetMonitorName(monitor);
  for (ProjectorWindow* w : openWindows()) w->monitorDisconnected(name != nullptr ? name : "");
}

}  // namespace

void ProjectorWindow::Impl::draw() {
  glfwMakeContextCurrent(window);
  int w = 0, h = 0;
  glfwGetFramebufferSize(window, &w, &h);
  glViewport(0, 0, w, h);
  glClearColor(0.0F, 0.0F, 0.0F, 1.0F);
  glClear(GL_COLOR_BUFFER_BIT);
  if (!have_image) return;
  glUseProgram(program);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture);
  glUniform1i(glGetUniformLocation(program, "image"), 0);
  glBindVertexArray(vao);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

void ProjectorWindow::Impl::goWindowed() {
  glfwSetWindowMonitor(window, nullptr, 40, 40, width, height, GLFW_DONT_CARE);
  monitor.clear();
  description = "windowed " + std::to_string(width) + "x" + std::to_string(height);
}

ProjectorWindow::ProjectorWindow(const ProjectorWindowOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (glfwInit() != GLFW_TRUE)
    throw DeviceError("projector window: GLFW could not start (no display? run under xvfb-run -a)");
  int count = 0;
  GLFWmonitor** monitors = glfwGetMonitors(&count);
  GLFWmonitor* target = nullptr;
  if (!options.monitor.empty()) {
    for (int i = 0; i < count; ++i)
      if (options.monitor == std::to_string(i) ||
          options.monitor == glfwGetMonitorName(monitors[i]))
        target = monitors[i];
    if (target == nullptr) {
      glfwTerminate();
      throw DeviceError("projector window: no monitor '" + options.monitor + "' (" +
                        std::to_string(count) + " connected)");
    }
  } else if (count > 1) {
    target = monitors[count - 1];
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  const bool fullscreen = options.fullscreen && target != nullptr;
  impl_->window = glfwCreateWindow(options.width, options.height, options.title.c_str(),
                                   fullscreen ? target : nullptr, nullptr);
  if (impl_->window == nullptr) {
    glfwTerminate();
    throw DeviceError("projector window: no OpenGL 3.3 core window could be made");
  }
  impl_->description = fullscreen ? std::string("fullscreen on ") + glfwGetMonitorName(target)
                                  : "windowed " + std::to_string(options.width) + "x" +
                                        std::to_string(options.height);
  impl_->monitor = fullscreen ? glfwGetMonitorName(target) : "";
  impl_->width = options.width;
  impl_->height = options.height;
  openWindows().push_back(this);
  glfwSetMonitorCallback(onMonitor);
  glfwMakeContextCurrent(impl_->window);
  glfwSwapInterval(0);
  impl_->program = glCreateProgram();
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertex);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragment);
  glAttachShader(impl_->program, vs);
  glAttachShader(impl_->program, fs);
  glLinkProgram(impl_->program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  glGenVertexArrays(1, &impl_->vao);
  glGenTextures(1, &impl_->texture);
  glBindTexture(GL_TEXTURE_2D, impl_->texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

ProjectorWindow::~ProjectorWindow() {
  auto& open = openWindows();
  open.erase(std::remove(open.begin(), open.end(), this), open.end());
  if (impl_->window != nullptr) {
    glfwMakeContextCurrent(impl_->window);
    glDeleteTextures(1, &impl_->texture);
    glDeleteVertexArrays(1, &impl_->vao);
    glDeleteProgram(impl_->program);
    glfwDestroyWindow(impl_->window);
  }
  glfwTerminate();
}

void ProjectorWindow::show(const cv::Mat& image) {
  glfwMakeContextCurrent(impl_->window);
  if (!image.empty()) {
    cv::Mat rgb;
    cv::cvtColor(image, rgb, image.channels() == 1 ? cv::COLOR_GRAY2RGB : cv::COLOR_BGR2RGB);
    glBindTexture(GL_TEXTURE_2D, impl_->texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(rgb.step / 3));
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, rgb.cols, rgb.rows, 0, GL_RGB, GL_UNSIGNED_BYTE,
                 rgb.data);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    impl_->have_image = true;
  }
  impl_->draw();
  glfwSwapBuffers(impl_->window);
  glfwPollEvents();
  if (glfwGetKey(impl_->window, GLFW_KEY_ESCAPE) == GLFW_PRESS)
    glfwSetWindowShouldClose(impl_->window, GLFW_TRUE);
}

bool ProjectorWindow::closed() const {
  return glfwWindowShouldClose(impl_->window) != 0;
}

std::string ProjectorWindow::description() const {
  return impl_->description;
}

std::vector<std::string> ProjectorWindow::monitors() {
  int count = 0;
  GLFWmonitor** list = glfwGetMonitors(&count);
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) {
    const char* n = glfwGetMonitorName(list[i]);
    names.emplace_back(n != nullptr ? n : "monitor " + std::to_string(i));
  }
  return names;
}

void ProjectorWindow::moveToMonitor(const std::string& monitor) {
  if (monitor.empty() || monitor == "windowed") {
    impl_->goWindowed();
    return;
  }
  int count = 0;
  GLFWmonitor** list = glfwGetMonitors(&count);
  for (int i = 0; i < count; ++i) {
    const char* name = glfwGetMonitorName(list[i]);
    if (monitor == std::to_string(i) || (name != nullptr && monitor == name)) {
      const GLFWvidmode* mode = glfwGetVideoMode(list[i]);
      glfwSetWindowMonitor(impl_->window, list[i], 0, 0,
                           mode != nullptr ? mode->width : impl_->width,
                           mode != nullptr ? mode->height : impl_->height,
                           mode != nullptr ? mode->refreshRate : GLFW_DONT_CARE);
      impl_->monitor = name != nullptr ? name : std::to_string(i);
      impl_->description = "fullscreen on " + impl_->monitor;
      return;
    }
  }
  throw DeviceError("projector window: no monitor '" + monitor + "' (" + std::to_string(count) +
                    " connected)");
}

bool ProjectorWindow::monitorDisconnected(const std::string& name) {
  if (impl_->monitor.empty() || name != impl_->monitor) return false;
  impl_->goWindowed();
  impl_->description += " (monitor " + name + " was unplugged)";
  return true;
}

cv::Mat ProjectorWindow::grab() {
  impl_->draw();
  int w = 0, h = 0;
  glfwGetFramebufferSize(impl_->window, &w, &h);
  cv::Mat rgb(h, w, CV_8UC3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rgb.data);
  glfwSwapBuffers(impl_->window);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::flip(bgr, bgr, 0);  // GL rows run bottom-up
  return bgr;
}

}  // namespace air
