#pragma once
// The projector as a light source (design.md §6, "light transport"): an inverse pinhole camera
// with lens shift and distortion whose image lights the scene. setImage() linearises the image
// with the projector's gamma and black level, scales it by its brightness and pre-blurs it, once;
// then the irradiance at any surface point is a bilinear sample of that image at the point's
// projection, so a single projector pixel lands at its exact geometric place. Shadows are the
// caller's occlusion ray from the point to centre().
//
// Imperfections (resources/scenes/README.md, "Imperfections"; sizes in ProjectorConfig):
// - black level: a black pixel emits black_level x white;
// - falloff: irradiance ~ (falloff_reference_m / distance from the centre)^2;
// - defocus: the blur grows with the point's depth z off the focus distance (thin lens). The
//   image is pre-blurred at a few sigmas (a stack, made once per setImage); a point's sample
//   mixes the two levels around its sigma with weights that give the mixture exactly the
//   variance sigma(z)^2 (a mixture's variance is the weighted mean of its parts').
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/pinhole_camera.hpp"
#include "sim/scene.hpp"
#include "sim/sensor_distortion.hpp"

namespace air::sim {

/// The scene's projector sizes with its imperfections applied: black level 0, no falloff and no
/// defocus where `scene.imperfections` turns them off.
ProjectorConfig projectorLightConfig(const SceneDescription& scene);

class ProjectorLight {
 public:
  ProjectorLight(const PinholeCamera& projector, const ProjectorConfig& config);

  /// The image shown: BGR 8-bit (or grey 8-bit) at the projector's resolution. Throws
  /// air::InvalidInput naming the size or type when it does not fit.
  void setImage(const cv::Mat& image);
  void setPose(const Eigen::Isometry3d& world_from_projector);
  /// Lambert's cosine at the lit surface (default on). `brightness` is the irradiance of a white
  /// pixel at normal incidence at falloff_reference_m (at any distance without falloff).
  void setCosineFalloff(bool on) { cosine_falloff_ = on; }

  /// True when nothing is lit: before the first setImage(), or an image all black with black
  /// level 0 (or brightness 0). Renderers skip the projector. A projector that is on with a black
  /// level is never dark.
  bool dark() const { return dark_; }
  const Eigen::Vector3f& centre() const { return centre_; }
  const PinholeCamera& camera() const { return camera_; }
  const Eigen::Isometry3d& worldFromProjector() const { return world_from_projector_; }
  const ProjectorConfig& config() const { return config_; }

  /// Gaussian sigma (projector pixels) of the blur at depth z (metres, along the projector's
  /// axis): blur_px in quadrature with the defocus, aperture * fx * |1/z - 1/focus| / 4.
  double blurSigmaAt(double z) const;

  /// Irradiance (linear RGB, ambient = 1) that the projector puts on the world point `p` with
  /// unit normal `n`, ignoring occlusion. False (and rgb untouched) where it is zero: outside the
  /// image, behind the projector, or on a surface facing away.
  bool irradiance(const Eigen::Vector3f& p, const Eigen::Vector3f& n, Eigen::Vector3f& rgb) const;

  /// The linear, brightness-scaled image blurred in focus (CV_32FC3, RGB order).
  const cv::Mat& lightImage() const { return levels_.front().image; }
  /// Number of pre-blurred levels (1 without defocus).
  std::size_t blurLevels() const { return levels_.size(); }

 private:
  struct Level {
    float sigma2 = 0.0f;  // variance of its blur, projector pixels^2
    cv::Mat image;        // CV_32FC3, RGB
  };
  /// Bilinear sample of `image` at (u, v), pixel centres at integer coordinates, black beyond.
  Eigen::Vector3f sample(const cv::Mat& image, double u, double v) const;

  PinholeCamera camera_;
  LensDistortion lens_;
  ProjectorConfig config_;
  bool cosine_falloff_ = true;
  bool dark_ = true;
  std::vector<Level> levels_;            // increasing sigma; levels_[0] is in focus (blur_px)
  float defocus_px_per_dioptre_ = 0.0f;  // sigma of the defocus per |1/z - 1/focus| (1/m)
  float inverse_focus_ = 0.0f;           // 1 / focus_distance_m
  float falloff_reference2_ = 0.0f;      // falloff_reference_m^2, 0: no falloff
  Eigen::Isometry3d world_from_projector_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix3f projector_from_world_r_ = Eigen::Matrix3f::Identity();
  Eigen::Vector3f projector_from_world_t_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f centre_ = Eigen::Vector3f::Zero();
  // Bounds of the image's ideal normalised coordinates (with a margin): outside them a point is
  // not lit. Also guards against distortion polynomials folding far-off rays back into the image.
  float x_min_ = 0, x_max_ = 0, y_min_ = 0, y_max_ = 0;
};

}  // namespace air::sim
