#include "projection/gl_correction_renderer.hpp"

#include <epoxy/gl.h>

#include <opencv2/core.hpp>
#include <vector>

#include "geometry/errors.hpp"
#include "projection/predistortion_map.hpp"
#include "projection/projector_frustum.hpp"
#include "projection/shader_sources.hpp"

namespace air {

namespace {

// A colour texture (RGBA8, bilinear, clamped, one level) with an optional depth buffer.
struct Target {
  GLuint fbo = 0;
  GLuint color = 0;
  GLuint depth = 0;
  int width = 0;
  int height = 0;
};

void release(Target& t) {
  if (t.fbo != 0) glDeleteFramebuffers(1, &t.fbo);
  if (t.color != 0) glDeleteTextures(1, &t.color);
  if (t.depth != 0) glDeleteRenderbuffers(1, &t.depth);
  t = Target();
}

void setSampling(GLenum filter) {
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, static_cast<GLint>(filter));
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, static_cast<GLint>(filter));
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
}

void ensure(Target& t, int width, int height, bool with_depth, const char* what) {
  if (t.fbo != 0 && t.width == width && t.height == height && (t.depth != 0) == with_depth) return;
  release(t);
  t.width = width;
  t.height = height;
  glGenTextures(1, &t.color);
  glBindTexture(GL_TEXTURE_2D, t.color);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  setSampling(GL_LINEAR);
  glGenFramebuffers(1, &t.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.color, 0);
  if (with_depth) {
    glGenRenderbuffers(1, &t.depth);
    glBindRenderbuffer(GL_RENDERBUFFER, t.depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
  }
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw GlError(std::string("GlCorrectionRenderer: the ") + what + " framebuffer (" +
                  std::to_string(width) + "x" + std::to_string(height) +
                  ") is incomplete, status 0x" + cv::format("%x", status));
}

void checkGl(const char* stage) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR)
    throw GlError(std::string("GlCorrectionRenderer: OpenGL error 0x") + cv::format("%x", e) +
                  " in " + stage);
}

Eigen::Matrix4f toFloat(const Eigen::Matrix4d& m) {
  return m.cast<float>();
}

cv::Mat readBack(const Target& t) {
  cv::Mat bottom_up(t.height, t.width, CV_8UC3);
  GLint previous = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, t.fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  glReadPixels(0, 0, t.width, t.height, GL_BGR, GL_UNSIGNED_BYTE, bottom_up.data);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(previous));
  checkGl("read-back");
  cv::Mat out;
  cv::flip(bottom_up, out, 0);
  return out;
}

struct CachedTexture {
  const void* data = nullptr;
  int rows = 0;
  int cols = 0;
  std::size_t step = 0;
  GLuint name = 0;
  bool used = false;
};

}  // namespace

struct GlCorrectionRenderer::Impl {
  std::string description;
  std::unique_ptr<GlProgram> pass1;
  std::unique_ptr<GlProgram> pass2;
  std::unique_ptr<GlProgram> predistort;
  GLuint content_vao = 0;
  GLuint content_vbo[4] = {0, 0, 0, 0};
  GLuint content_ebo = 0;
  GLuint surface_vao = 0;
  GLuint surface_vbo = 0;
  GLuint surface_ebo = 0;
  GLuint empty_vao = 0;
  Target pass1_target;
  Target ideal_target;
  Target output_target;
  const Target* last = nullptr;
  GLuint map_texture = 0;
  std::unique_ptr<PredistortionMap> map;
  const PredistortionMap* uploaded_map = nullptr;
  std::vector<CachedTexture> textures;

  GLuint texture(const cv::Mat& image) {
    for (CachedTexture& c : textures)
      if (c.data == image.data && c.rows == image.rows && c.cols == image.cols &&
          c.step == image.step[0]) {
        c.used = true;
        return c.name;
      }
    CachedTexture c;
    c.data = image.data;
    c.rows = image.rows;
    c.cols = image.cols;
    c.step = image.step[0];
    c.used = true;
    glGenTextures(1, &c.name);
    glBindTexture(GL_TEXTURE_2D, c.name);
    cv::Mat packed = image.step[0] % 3 == 0 ? image : image.clone();
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(packed.step[0] / 3));
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, image.cols, image.rows, 0, GL_BGR, GL_UNSIGNED_BYTE,
                 packed.data);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    setSampling(GL_LINEAR);
    textures.push_back(c);
    return c.name;
  }

  void dropUnusedTextures() {
    std::vector<CachedTexture> kept;
    for (CachedTexture& c : textures) {
      if (c.used) {
        c.used = false;
        kept.push_back(c);
      } else {
        glDeleteTextures(1, &c.name);
      }
    }
    textures.swap(kept);
  }
};

GlCorrectionRenderer::GlCorrectionRenderer() : impl_(std::make_unique<Impl>()) {
  impl_->description = requireGl33("GlCorrectionRenderer");
  impl_->pass1 = std::make_unique<GlProgram>("projection_pass1 (resources/shaders)",
                                             projection_shaders::projection_pass1_vert,
                                             projection_shaders::projection_pass1_frag);
  impl_->pass2 = std::make_unique<GlProgram>("projection_pass2 (resources/shaders)",
                                             projection_shaders::projection_pass2_vert,
                                             projection_shaders::projection_pass2_frag);
  impl_->predistort = std::make_unique<GlProgram>("projection_predistort (resources/shaders)",
                                                  projection_shaders::projection_predistort_vert,
                                                  projection_shaders::projection_predistort_frag);
  glGenVertexArrays(1, &impl_->content_vao);
  glGenBuffers(4, impl_->content_vbo);
  glGenBuffers(1, &impl_->content_ebo);
  glGenVertexArrays(1, &impl_->surface_vao);
  glGenBuffers(1, &impl_->surface_vbo);
  glGenBuffers(1, &impl_->surface_ebo);
  glGenVertexArrays(1, &impl_->empty_vao);
  glGenTextures(1, &impl_->map_texture);
  checkGl("set-up");
}

GlCorrectionRenderer::~GlCorrectionRenderer() {
  Impl& s = *impl_;
  // Without a current context there is nothing to delete into (the context is gone).
  if (glGetString(GL_VERSION) == nullptr) return;
  for (CachedTexture& c : s.textures) glDeleteTextures(1, &c.name);
  release(s.pass1_target);
  release(s.ideal_target);
  release(s.output_target);
  glDeleteTextures(1, &s.map_texture);
  glDeleteVertexArrays(1, &s.content_vao);
  glDeleteBuffers(4, s.content_vbo);
  glDeleteBuffers(1, &s.content_ebo);
  glDeleteVertexArrays(1, &s.surface_vao);
  glDeleteBuffers(1, &s.surface_vbo);
  glDeleteBuffers(1, &s.surface_ebo);
  glDeleteVertexArrays(1, &s.empty_vao);
}

const std::string& GlCorrectionRenderer::glDescription() const {
  return impl_->description;
}

void GlCorrectionRenderer::invalidateContent() {
  for (CachedTexture& c : impl_->textures) glDeleteTextures(1, &c.name);
  impl_->textures.clear();
}

unsigned GlCorrectionRenderer::renderTexture(const CorrectionInputs& in) {
  if (const std::string why = in.invalidReason(); !why.empty())
    throw InvalidInput("GlCorrectionRenderer: " + why);
  if (glGetString(GL_VERSION) == nullptr)
    throw GlError("GlCorrectionRenderer: no current OpenGL context at render()");
  Impl& s = *impl_;
  GLint previous_draw = 0, previous_read = 0, viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous_draw);
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous_read);
  glGetIntegerv(GL_VIEWPORT, viewport);
  glGetError();  // errors from before this call are the caller's

  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_DITHER);
  glDisable(GL_FRAMEBUFFER_SRGB);
  glDisable(GL_MULTISAMPLE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);

  // Pass 1: the content from the eye.
  const ContentScene& content = *in.content;
  ensure(s.pass1_target, in.view.width, in.view.height, true, "pass-1");
  glBindFramebuffer(GL_FRAMEBUFFER, s.pass1_target.fbo);
  glViewport(0, 0, in.view.width, in.view.height);
  glClearColor(static_cast<float>(content.background[2] / 255.0),
               static_cast<float>(content.background[1] / 255.0),
               static_cast<float>(content.background[0] / 255.0), 1.0f);
  glClearDepth(1.0);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(s.pass1->id());
  const Eigen::Matrix4f vp = toFloat(in.view.viewProjection());
  glUniformMatrix4fv(s.pass1->uniform("u_view_projection"), 1, GL_FALSE, vp.data());
  const Eigen::Vector3f eye = in.view.eye.cast<float>();
  glUniform3f(s.pass1->uniform("u_eye"), eye.x(), eye.y(), eye.z());
  glUniform1f(s.pass1->uniform("u_ambient"), static_cast<float>(in.options.ambient));
  glUniform1i(s.pass1->uniform("u_texture"), 0);
  glBindVertexArray(s.content_vao);
  for (const ContentMesh& mesh : content.meshes) {
    if (mesh.triangles.empty()) continue;
    const auto n = static_cast<GLsizeiptr>(mesh.positions.size());
    glBindBuffer(GL_ARRAY_BUFFER, s.content_vbo[0]);
    glBufferData(GL_ARRAY_BUFFER, n * 12, mesh.positions.data(), GL_STREAM_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
    glEnableVertexAttribArray(0);
    int mode = 2;
    if (mesh.texture >= 0) {
      mode = 0;
      glBindBuffer(GL_ARRAY_BUFFER, s.content_vbo[1]);
      glBufferData(GL_ARRAY_BUFFER, n * 8, mesh.uv.data(), GL_STREAM_DRAW);
      glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 8, nullptr);
      glEnableVertexAttribArray(1);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, s.texture(content.textures[mesh.texture]));
    } else {
      glDisableVertexAttribArray(1);
      glVertexAttrib2f(1, 0.0f, 0.0f);
    }
    if (mesh.texture < 0 && !mesh.colors.empty()) {
      mode = 1;
      glBindBuffer(GL_ARRAY_BUFFER, s.content_vbo[2]);
      glBufferData(GL_ARRAY_BUFFER, n * 12, mesh.colors.data(), GL_STREAM_DRAW);
      glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
      glEnableVertexAttribArray(2);
    } else {
      glDisableVertexAttribArray(2);
      glVertexAttrib3f(2, 1.0f, 1.0f, 1.0f);
    }
    const bool lit = !mesh.normals.empty();
    if (lit) {
      glBindBuffer(GL_ARRAY_BUFFER, s.content_vbo[3]);
      glBufferData(GL_ARRAY_BUFFER, n * 12, mesh.normals.data(), GL_STREAM_DRAW);
      glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
      glEnableVertexAttribArray(3);
    } else {
      glDisableVertexAttribArray(3);
      glVertexAttrib3f(3, 0.0f, 0.0f, 0.0f);
    }
    glUniform1i(s.pass1->uniform("u_mode"), mode);
    glUniform1i(s.pass1->uniform("u_lit"), lit ? 1 : 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.content_ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.triangles.size()) * 12,
                 mesh.triangles.data(), GL_STREAM_DRAW);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * mesh.triangles.size()), GL_UNSIGNED_INT,
                   nullptr);
  }
  s.dropUnusedTextures();
  checkGl("pass 1");

  // The ideal camera, and the lens map when pre-distorting.
  const bool predistort = in.options.predistort && in.projector.hasDistortion();
  PinholeCamera ideal = in.projector;
  ideal.dist.clear();
  if (predistort) {
    if (!s.map || !s.map->builtFor(in.projector)) {
      s.map = std::make_unique<PredistortionMap>(in.projector);
      s.uploaded_map = nullptr;
    }
    ideal = s.map->idealCamera();
  }

  // Pass 2: the surface from the projector, textured by pass 1 from the eye.
  ensure(s.ideal_target, ideal.width, ideal.height, true, "pass-2");
  glBindFramebuffer(GL_FRAMEBUFFER, s.ideal_target.fbo);
  glViewport(0, 0, ideal.width, ideal.height);
  const cv::Scalar& bg = in.options.background;
  const float bg_rgb[3] = {static_cast<float>(bg[2] / 255.0), static_cast<float>(bg[1] / 255.0),
                           static_cast<float>(bg[0] / 255.0)};
  glClearColor(bg_rgb[0], bg_rgb[1], bg_rgb[2], 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(s.pass2->id());
  const Eigen::Matrix4f clip_from_world =
      toFloat(clipFromCamera(ideal, in.options.projector_near, in.options.projector_far) *
              in.world_from_projector.inverse().matrix());
  glUniformMatrix4fv(s.pass2->uniform("u_clip_from_world"), 1, GL_FALSE, clip_from_world.data());
  glUniformMatrix4fv(s.pass2->uniform("u_pass1_clip_from_world"), 1, GL_FALSE, vp.data());
  glUniform3fv(s.pass2->uniform("u_background"), 1, bg_rgb);
  glUniform1i(s.pass2->uniform("u_pass1"), 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, s.pass1_target.color);
  const SurfaceMesh& surface = *in.surface;
  if (!surface.triangles.empty()) {
    glBindVertexArray(s.surface_vao);
    glBindBuffer(GL_ARRAY_BUFFER, s.surface_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(surface.vertices.size()) * 12,
                 surface.vertices.data(), GL_STREAM_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
    glEnableVertexAttribArray(0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.surface_ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(surface.triangles.size()) * 12,
                 surface.triangles.data(), GL_STREAM_DRAW);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * surface.triangles.size()),
                   GL_UNSIGNED_INT, nullptr);
  }
  checkGl("pass 2");
  s.last = &s.ideal_target;

  // Pass 3: lens pre-distortion through the map.
  if (predistort) {
    if (s.uploaded_map != s.map.get()) {
      glBindTexture(GL_TEXTURE_2D, s.map_texture);
      const cv::Mat& m = s.map->map();
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(m.step[0] / m.elemSize()));
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RG32F, m.cols, m.rows, 0, GL_RG, GL_FLOAT, m.data);
      glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
      setSampling(GL_NEAREST);
      s.uploaded_map = s.map.get();
    }
    ensure(s.output_target, in.projector.width, in.projector.height, false, "pre-distortion");
    glBindFramebuffer(GL_FRAMEBUFFER, s.output_target.fbo);
    glViewport(0, 0, in.projector.width, in.projector.height);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(s.predistort->id());
    glUniform1i(s.predistort->uniform("u_ideal"), 0);
    glUniform1i(s.predistort->uniform("u_map"), 1);
    glUniform2f(s.predistort->uniform("u_ideal_size"), static_cast<float>(ideal.width),
                static_cast<float>(ideal.height));
    glUniform1i(s.predistort->uniform("u_height"), in.projector.height);
    glUniform3fv(s.predistort->uniform("u_background"), 1, bg_rgb);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, s.ideal_target.color);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, s.map_texture);
    glBindVertexArray(s.empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glActiveTexture(GL_TEXTURE0);
    checkGl("pre-distortion");
    s.last = &s.output_target;
  }

  glBindVertexArray(0);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previous_draw));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(previous_read));
  glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
  return s.last->color;
}

cv::Mat GlCorrectionRenderer::render(const CorrectionInputs& inputs) {
  renderTexture(inputs);
  return readBack(*impl_->last);
}

cv::Mat GlCorrectionRenderer::readPass1() const {
  if (impl_->pass1_target.fbo == 0) return {};
  return readBack(impl_->pass1_target);
}

cv::Mat GlCorrectionRenderer::readIdeal() const {
  if (impl_->ideal_target.fbo == 0) return {};
  return readBack(impl_->ideal_target);
}

}  // namespace air
