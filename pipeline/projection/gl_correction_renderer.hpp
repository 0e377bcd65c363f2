#pragma once
// The OpenGL 3.3 core renderer of the distortion correction (design.md §5), used live. Same
// passes and conventions as CpuCorrectionRenderer (correction_renderer.hpp): pass 1 renders the
// content into a texture with the off-axis matrices; pass 2 renders the surface mesh with the
// projector's ideal pinhole, its fragments projecting their world position with pass 1's matrix
// and sampling pass 1; a third pass pre-distorts through the lens map (an RG32F texture).
//
// The caller owns the context: one OpenGL >= 3.3 context must be current on the calling thread
// when the renderer is made, used and destroyed. It leaves the caller's framebuffer binding and
// viewport as they were; programs, VAOs, textures and the depth test are left changed.
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "projection/correction_renderer.hpp"
#include "projection/gl_program.hpp"

namespace air {

class GlCorrectionRenderer final : public CorrectionRenderer {
 public:
  /// Compiles the shaders. Throws GlError when no context is current, the context is older than
  /// OpenGL 3.3, or a shader fails (with its log).
  GlCorrectionRenderer();
  ~GlCorrectionRenderer() override;
  GlCorrectionRenderer(const GlCorrectionRenderer&) = delete;
  GlCorrectionRenderer& operator=(const GlCorrectionRenderer&) = delete;

  /// Renders and reads the image back (CV_8UC3 BGR, projector size, row 0 at the top).
  cv::Mat render(const CorrectionInputs& inputs) override;
  std::string name() const override { return "opengl"; }

  /// Renders without reading back: the GL name of the output texture (RGBA8, projector size, as
  /// GL stores it: row 0 at the bottom), valid until the next call. For a projector window.
  unsigned renderTexture(const CorrectionInputs& inputs);

  /// The last render's pass-1 image and ideal projector image, read back (BGR, row 0 at top).
  cv::Mat readPass1() const;
  cv::Mat readIdeal() const;
  /// GL_VERSION and GL_RENDERER of the context it was made in.
  const std::string& glDescription() const;

  /// Content textures are uploaded once per cv::Mat buffer (same data pointer and size); call
  /// this after changing a texture's pixels in place.
  void invalidateContent();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air
