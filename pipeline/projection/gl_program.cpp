#include "projection/gl_program.hpp"

#include <epoxy/gl.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace air {

std::string requireGl33(const std::string& who) {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  if (version == nullptr)
    throw GlError(who +
                  ": no current OpenGL context; make an OpenGL 3.3 core context current on this "
                  "thread first (e.g. a hidden GLFW window; under no display, xvfb-run)");
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  std::string what =
      std::string(version) + ", " + (renderer != nullptr ? renderer : "unknown renderer");
  int major = 0, minor = 0;
  const bool es = std::string(version).rfind("OpenGL ES", 0) == 0;
  if (es || std::sscanf(version, "%d.%d", &major, &minor) != 2)
    throw GlError(who + ": needs desktop OpenGL 3.3 or newer; the current context is " + what);
  if (major < 3 || (major == 3 && minor < 3))
    throw GlError(who + ": needs OpenGL 3.3 or newer; the current context is OpenGL " + what);
  return what;
}

namespace {

unsigned compile(const std::string& name, GLenum stage, const char* source) {
  const char* stage_name = stage == GL_VERTEX_SHADER ? "vertex" : "fragment";
  const GLuint s = glCreateShader(stage);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = GL_FALSE;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetShaderInfoLog(s, length, nullptr, log.data());
    glDeleteShader(s);
    throw GlError(name + ": the " + stage_name +
                  " shader does not compile: " + std::string(log.data()));
  }
  return s;
}

}  // namespace

GlProgram::GlProgram(const std::string& name, const char* vertex_source,
                     const char* fragment_source) {
  const GLuint vs = compile(name, GL_VERTEX_SHADER, vertex_source);
  GLuint fs = 0;
  try {
    fs = compile(name, GL_FRAGMENT_SHADER, fragment_source);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  id_ = glCreateProgram();
  glAttachShader(id_, vs);
  glAttachShader(id_, fs);
  glLinkProgram(id_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetProgramiv(id_, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetProgramInfoLog(id_, length, nullptr, log.data());
    glDeleteProgram(id_);
    id_ = 0;
    throw GlError(name + ": the program does not link: " + std::string(log.data()));
  }
}

GlProgram::~GlProgram() {
  if (id_ != 0) glDeleteProgram(id_);
}

int GlProgram::uniform(const char* name) const {
  return glGetUniformLocation(id_, name);
}

}  // namespace air
