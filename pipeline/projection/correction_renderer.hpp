#pragma once
// Distortion correction (paper §3.2.3, design.md §5), after Everitt's projective texture
// mapping: pass 1 renders the content from the user's eye through the virtual screen; pass 2
// renders the sensed surface from the projector's ideal pinhole, each surface point showing pass
// 1's image where the eye sees that point; then the image is pre-distorted for the projector's
// lens. Two renderers implement it: CpuCorrectionRenderer (the exact reference) and
// GlCorrectionRenderer (OpenGL 3.3 core, live); they agree on >= 99 % of pixels within 2 levels.
//
// Shared conventions, so the two agree:
// - images are 8-bit BGR, row 0 at the top, pixel centres at integer coordinates;
// - sampling is bilinear with the edge clamped (GL_LINEAR, CLAMP_TO_EDGE, no mipmaps);
// - content textures are sampled at (u W - 0.5, v H - 0.5); vertex colours (linear RGB) are
//   encoded with gamma 1/2.2 per pixel; meshes with normals are lit by a head light at the eye,
//   k = ambient + (1 - ambient) max(0, n·l), applied as base · k^(1/2.2);
// - a projector pixel shows `background` where no surface is, where the surface point is behind
//   the eye or outside the virtual screen, and where the lens map has no inverse; inside the
//   screen it shows pass 1 (whose own background is ContentScene::background).
// Occlusion between the eye and the surface is not modelled (neither does the paper): every
// surface point the projector reaches shows what the eye would see in its direction.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "content/content_scene.hpp"
#include "geometry/pinhole_camera.hpp"
#include "geometry/surface_mesh.hpp"
#include "projection/off_axis_view.hpp"

namespace air {

struct CorrectionOptions {
  /// Pre-distort for the projector's lens (when its model has distortion). Off: the ideal
  /// pinhole image is shown as it is (at the panel's size).
  bool predistort = true;
  /// BGR 0..255 of projector pixels that show no content (see above).
  cv::Scalar background = cv::Scalar(0, 0, 0);
  /// Pass 2's clip planes, metres along the projector's optical axis.
  double projector_near = 0.05;
  double projector_far = 50.0;
  /// Ambient share of the head light for content meshes with normals, in [0, 1].
  double ambient = 0.3;

  /// Empty when valid; otherwise "options.<field>: reason".
  std::string invalidReason() const;
};

/// Everything one corrected frame depends on. The pointers are borrowed for the call.
struct CorrectionInputs {
  const ContentScene* content = nullptr;
  /// Pass 1: eye, virtual screen, pass-1 size and clip planes (OffAxisView::make).
  OffAxisView view;
  /// The sensed surface, world coordinates.
  const SurfaceMesh* surface = nullptr;
  /// The projector's calibrated model (rig.yaml): its size is the output's size.
  PinholeCamera projector;
  Eigen::Isometry3d world_from_projector = Eigen::Isometry3d::Identity();
  CorrectionOptions options;

  /// Empty when the inputs can be rendered; otherwise the first problem, naming the field.
  std::string invalidReason() const;
};

class CorrectionRenderer {
 public:
  virtual ~CorrectionRenderer() = default;
  /// The corrected projector image: CV_8UC3 BGR at the projector's size. Throws InvalidInput
  /// when inputs.invalidReason() is not empty.
  virtual cv::Mat render(const CorrectionInputs& inputs) = 0;
  /// "cpu" or "opengl".
  virtual std::string name() const = 0;
};

}  // namespace air
