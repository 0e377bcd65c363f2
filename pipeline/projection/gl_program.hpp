#pragma once
// OpenGL helpers of the GPU renderer (air_projection_gl): the context check and shader
// programs. The caller owns the context (pipeline/ opens no windows): it must be current on the
// calling thread whenever these are used. GL headers stay out of this header.
#include <stdexcept>
#include <string>

namespace air {

/// OpenGL is missing or unusable: no current context, a version below 3.3, a shader that does
/// not compile (with its log), an incomplete framebuffer, a GL error after a pass.
class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws GlError unless a desktop OpenGL >= 3.3 context is current; `who` starts the message.
/// Returns the GL_VERSION and GL_RENDERER strings, e.g. "4.5 (Core Profile) Mesa 22.3.6, llvmpipe".
std::string requireGl33(const std::string& who);

/// A linked vertex + fragment program. Throws GlError naming `name` and the stage, with the
/// compiler's or linker's log.
class GlProgram {
 public:
  GlProgram(const std::string& name, const char* vertex_source, const char* fragment_source);
  ~GlProgram();
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;

  unsigned id() const { return id_; }
  /// Location of a uniform; -1 when the program does not use it.
  int uniform(const char* name) const;

 private:
  unsigned id_ = 0;
};

}  // namespace air
