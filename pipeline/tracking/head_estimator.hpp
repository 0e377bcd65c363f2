#pragma once
// The head and eye of one person blob. The top of the blob (a high percentile of the heights
// along up, not one pixel) and the points near it give the head region; a sphere fitted to that
// region (robust Gauss-Newton on the depth residual along each point's ray, radius bounded) gives
// the head centre and radius, i.e. the true top of the head even when the camera, looking up from
// the rig, never sees it. The eye sits eye_below_top below that top along up and eye_forward in
// front of the head's axis, towards the rig (a user watching the projection faces the rear camera).
// The fit's covariance, inflated for correlated sensor errors, is the measurement noise of the
// filter.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tracking/depth_noise.hpp"
#include "tracking/person_segmenter.hpp"

namespace air::tracking {

struct HeadOptions {
  /// Eyes below the top of the head (metres, along up): 0.11 m, the adult mean vertex-to-eye
  /// (pupil) height of anthropometric tables.
  double eye_below_top = 0.11;
  /// Eyes in front of the head's vertical axis, horizontally towards the rear camera (metres):
  /// 0.09 m, the adult mean from the head's centre to the eyes (8-10 cm). A user whose eyes sit
  /// elsewhere is corrected in the console (its eye sliders).
  double eye_forward = 0.09;
  /// Head candidates: up to this far below the blob's top (metres; a head is about 0.22 m tall,
  /// and the shoulders start below it) ...
  double head_band = 0.15;
  /// ... and at most this far horizontally from the axis through the top region (metres; the
  /// shoulders are 0.2 m or more from it).
  double max_head_offset = 0.13;
  /// Height band below the top whose horizontal centroid gives that axis (metres).
  double axis_band = 0.08;
  /// Head radius bounds (metres); a fit outside them is not a head.
  double min_radius = 0.06;
  double max_radius = 0.15;
  /// Radius assumed when nothing better is known (metres).
  double default_radius = 0.10;
  /// Head points whose direction from the centre is further than this from the camera's are left
  /// out of the final fit (degrees): near the silhouette depth is biased towards the camera.
  double max_incidence_deg = 60.0;
  /// Fewer head points than this: no measurement.
  int min_head_points = 40;
  /// Largest robust sigma of the head points' distances from the sphere: max_residual_min +
  /// max_residual_sigmas · σ(z) at the head's range. A sphere forced onto shoulders or an arm
  /// fits worse than the sensor's noise; a head does not.
  double max_residual_min = 0.004;
  double max_residual_sigmas = 2.0;
  DepthNoise noise;
  int iterations = 6;
  /// Points used per fit at most (evenly thinned beyond).
  int max_fit_points = 1200;
  /// The fit's covariance assumes independent pixels; depth noise is correlated over a head
  /// (quantization terraces, lateral jitter), so it is multiplied by this and a floor is added.
  double covariance_inflation = 4.0;
  double sigma_floor = 0.002;  ///< metres, per axis

  std::string invalidReason() const;
};

/// One head seen in one frame.
struct HeadMeasurement {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();     ///< world, metres
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< head centre, world
  Eigen::Vector3d top = Eigen::Vector3d::Zero();     ///< top of the head, world
  double radius = 0.0;
  Eigen::Matrix3d eye_covariance = Eigen::Matrix3d::Identity();  ///< m²
  int points = 0;             ///< head points selected for the final fit (before thinning)
  double residual = 0.0;      ///< robust RMS point-to-sphere distance, metres
  cv::Rect head_bbox;         ///< the head points' box in the depth image
  int blob = -1;              ///< index of the blob it came from
  bool face_refined = false;  ///< moved sideways by a face detection
};

class HeadEstimator {
 public:
  /// `image_size`: the depth image's (for the border test); `world_up` unit; `camera_position`:
  /// the rear camera's centre in world (for "forward").
  HeadEstimator(cv::Size image_size, const Eigen::Vector3d& world_up,
                const Eigen::Vector3d& camera_position, const HeadOptions& options = {});

  const HeadOptions& options() const { return options_; }

  /// The head of `blob`, or nothing when the blob has no usable head (too few points, a head cut
  /// by the image border, a fit that does not look like a head).
  std::optional<HeadMeasurement> estimate(const PersonBlob& blob) const;

 private:
  cv::Size image_size_;
  Eigen::Vector3d up_;
  Eigen::Vector3d camera_position_;
  HeadOptions options_;
  mutable std::vector<float> heights_;
  mutable std::vector<int> selected_;
};

}  // namespace air::tracking
