#pragma once
// The head and eye of one person blob. The top of the blob (a high percentile of the heights
// along up, not one pixel) and the points near it give the head region; a sphere fitted to that
// region gives the head centre and size, i.e. the true top of the head even when the camera,
// looking up from the rig, never sees it. A head is not a sphere: it is fitted as an ellipsoid of
// an adult's mean proportions (narrower across than front to back, taller than long), turned to
// face the rear camera, by robust Gauss-Newton on the depth residual along each point's ray in the
// frame where that ellipsoid is a sphere (the ray parameter is kept by a linear map). A person's
// own head differs from the mean (and has a nose): that mismatch is what the per-user correction
// (the eye sliders) takes up. The eye sits eye_below_top below that top along up and eye_forward in
// front of the head's axis, towards the rig (a user watching the projection faces the rear camera).
// The fit's covariance, inflated for correlated sensor errors, is the measurement noise of the
// filter.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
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
  /// The head's shape: its half-breadth (across) and half-height (vertex to chin) as fractions of
  /// its half-length (front to back, the "radius"). Adults' means: head breadth 15-16 cm, length
  /// 19-20 cm, vertex to menton 22-24 cm (ANSUR II), i.e. 0.8 and 1.15. 1 and 1: a sphere.
  double head_breadth_ratio = 0.8;
  double head_height_ratio = 1.15;
  /// The breadth is fitted per head (its width is what a frontal view sees best), with the
  /// population's spread as its prior (SD ~0.04 of the ratio: head breadth SD ~0.6 cm); the height
  /// is not (the camera below the head never sees its top). A head narrower than the mean fitted
  /// with the mean's breadth comes out small, and its top low by a centimetre.
  bool fit_breadth = true;
  double head_breadth_sigma = 0.04;
  /// Head radius (half-length) bounds (metres); a fit outside them is not a head.
  double min_radius = 0.06;
  double max_radius = 0.15;
  /// Radius assumed when nothing better is known (metres).
  double default_radius = 0.10;
  /// Head points whose direction from the centre is further than this from the camera's are left
  /// out of the final fit (degrees): near the silhouette depth is biased towards the camera.
  double max_incidence_deg = 60.0;
  /// Head points within this many pixels of the blob's silhouette are left out of the fits
  /// (square window): a structured-light camera's block matcher fattens a foreground object's
  /// edge, so the pixels just outside a head read the head's own depth (resources/scenes/README.md,
  /// `depth_edge_fattening`: 2 px on a Kinect 360; Khoshelham & Oude Elberink 2012), which makes
  /// a fitted head wider and its top higher by about those pixels' width (7 mm at 2 m). 2: that
  /// fattening (3 tracks as well on the virtual rig's walks; 1 leaves most of the bias). 0: none.
  int silhouette_margin_px = 2;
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
  /// (quantization terraces, lateral jitter, a structured-light camera's block matcher), so it is
  /// multiplied by the area over which the fit's residuals are correlated (measured per head,
  /// along rows and columns up to correlation_lag_px; 0: not measured), at least by
  /// covariance_inflation, and a floor is added.
  double covariance_inflation = 4.0;
  int correlation_lag_px = 12;
  double sigma_floor = 0.002;  ///< metres, per axis

  std::string invalidReason() const;
};

/// A person's head shape as learned over many frames (the tracker learns one per track): a prior
/// for one frame's fit. One frame alone tells a head's size poorly from the curvature of the cap
/// it sees (centimetres of depth noise at 3 m, correlated over a structured-light camera's
/// matching window), and the eye's height moves with the size (the top is 1.15 radii above the
/// centre), while a person's head does not change size from frame to frame.
struct HeadShape {
  double radius = 0.1;          ///< half-length front to back, metres
  double radius_sigma = 0.005;  ///< its uncertainty, metres (> 0)
  double breadth_ratio = 0.8;   ///< half-breadth over radius
  double breadth_sigma = 0.04;  ///< its uncertainty (> 0)
};

/// One head seen in one frame.
struct HeadMeasurement {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();     ///< world, metres
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< head centre, world
  Eigen::Vector3d top = Eigen::Vector3d::Zero();     ///< top of the head, world
  double radius = 0.0;         ///< the head's half-length front to back (metres)
  double breadth_ratio = 0.0;  ///< its half-breadth over radius, as fitted
  /// The shape this frame alone gives (its fit without a learned shape): what a tracker learns
  /// the shape from. Equal to radius and breadth_ratio when no shape was given.
  double frame_radius = 0.0;
  double frame_breadth_ratio = 0.0;
  bool shape_prior = false;  ///< fitted with a learned head shape as the prior
  /// The image area (pixels) over which the residuals are correlated: 1 for white noise.
  double noise_correlation_area = 1.0;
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
  /// The same, then, when `shape_of` gives a learned shape for that frame's head (it is called
  /// with the measurement of the frame alone; a tracker answers with the shape of the track it
  /// belongs to, or nothing), fitted again with that shape as the prior of its size and breadth.
  using ShapeLookup = std::function<std::optional<HeadShape>(const HeadMeasurement&)>;
  std::optional<HeadMeasurement> estimate(const PersonBlob& blob,
                                          const ShapeLookup& shape_of) const;

 private:
  cv::Size image_size_;
  Eigen::Vector3d up_;
  Eigen::Vector3d camera_position_;
  HeadOptions options_;
  mutable std::vector<float> heights_;
  mutable std::vector<unsigned char> inner_;  // per blob point: not within the silhouette margin
  mutable cv::Mat mask_, eroded_;
  mutable std::vector<int> selected_;
  mutable std::vector<Eigen::Vector3d> rays_;  // head frame, per blob point
  mutable std::vector<double> ranges_;
  mutable std::vector<int> all_head_;  // the head points before thinning
  mutable std::vector<float> grid_;    // their residuals over their image box
};

}  // namespace air::tracking
