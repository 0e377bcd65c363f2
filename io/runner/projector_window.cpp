#include "runner/projector_window.hpp"

#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations.
#include <GLFW/glfw3.h>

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
};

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
  }
  int w = 0, h = 0;
  glfwGetFramebufferSize(impl_->window, &w, &h);
  glViewport(0, 0, w, h);
  glClearColor(0.0F, 0.0F, 0.0F, 1.0F);
  glClear(GL_COLOR_BUFFER_BIT);
  glUseProgram(impl_->program);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, impl_->texture);
  glUniform1i(glGetUniformLocation(impl_->program, "image"), 0);
  glBindVertexArray(impl_->vao);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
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

}  // namespace air
