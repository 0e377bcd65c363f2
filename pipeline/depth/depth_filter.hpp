#pragma once
// Depth filtering of the surface stage (design.md §5 "Surface"), in three steps on a depth image
// (CV_32FC1, metres, 0 = no measurement):
//  1. temporal: a per-pixel running average that restarts where the depth jumps by more than
//     k sigma(z), so that still surfaces lose their noise and moving things do not smear;
//  2. flying pixels: a sample that agrees with too few of its neighbours while disagreeing with
//     others (a time-of-flight pixel mixing the two depths of an edge) is removed, so that no
//     surface is bridged to another through it;
//  3. spatial: a bilateral filter in depth over valid neighbours only, whose range kernel has
//     compact support (Tukey's biweight), so that it never averages across a discontinuity;
//     separable (along rows, then columns) for speed.
// The filter keeps the temporal state between frames; reset() forgets it (the camera moved).
#include <opencv2/core.hpp>
#include <string>

#include "depth/depth_discontinuity.hpp"
#include "depth/depth_noise.hpp"

namespace air {

struct DepthFilterOptions {
  DepthNoise noise;          ///< sigma(z) of the sensor
  DepthDiscontinuity edges;  ///< what separates two surfaces (flying pixels)

  bool temporal = true;
  /// A new sample further than this many sigma(z) from the running mean restarts it. 4: a still
  /// surface restarts on fewer than 1 in 10^4 samples, a 1 cm step at 2 m (5 sigma) restarts.
  double temporal_reset_sigmas = 4.0;
  /// The running mean averages up to this many frames, then becomes an exponential average with
  /// weight 1 / temporal_frames: noise falls by ~sqrt(2 n - 1) = 3.9 for 8, and a slow change
  /// (drift, a slowly deforming sheet) is followed within about n frames.
  int temporal_frames = 8;
  /// A pixel that returns nothing keeps its mean for this many frames and shows it meanwhile:
  /// random and grazing-angle dropouts differ from frame to frame, so holding a little fills
  /// them from the recent past. 0 disables holding.
  int hold_frames = 2;

  bool remove_flying_pixels = true;

  bool spatial = true;
  int spatial_radius = 2;         ///< pixels: 2r + 1 taps along rows, then along columns
  double spatial_sigma_px = 1.5;  ///< Gaussian weight against image distance
  /// Range kernel support in sigma(z): neighbours further than this from the centre's depth get
  /// no weight. 5: a plane's neighbours (differences of two samples: sqrt(2) sigma) keep almost
  /// all their weight, a slope steeper than 5 sigma per pixel is left as it is.
  double range_sigmas = 5.0;

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

class DepthFilter {
 public:
  /// Throws InvalidInput naming the field when the options are invalid.
  explicit DepthFilter(DepthFilterOptions options = {});

  /// Filters one frame. `depth` is CV_32FC1 (0, negative or non-finite = no measurement);
  /// throws InvalidInput naming the input otherwise, or when its size changed without reset().
  /// Returns a new CV_32FC1 image, 0 where there is no measurement.
  cv::Mat apply(const cv::Mat& depth);
  /// The same into `out`, reusing it when it has the right size and type (not `depth` itself).
  void apply(const cv::Mat& depth, cv::Mat& out);

  // The steps one by one (apply() runs the enabled ones in this order). Each returns a new image.
  cv::Mat temporalStep(const cv::Mat& depth);
  cv::Mat removeFlyingPixels(const cv::Mat& depth) const;
  cv::Mat spatialStep(const cv::Mat& depth);

  /// Forgets the temporal state: the next frame starts every pixel afresh.
  void reset();
  const DepthFilterOptions& options() const { return options_; }

 private:
  // Each writes into `out` (same size); `padded` is a view into an image with a zero border of
  // at least 1 (flying pixels) or spatial_radius (spatial) pixels, 0 = no measurement.
  void temporalInto(const cv::Mat& depth, cv::Mat& out);
  void flyingInto(const cv::Mat& padded, cv::Mat& out) const;
  void spatialInto(const cv::Mat& padded, cv::Mat& out);

  DepthFilterOptions options_;
  cv::Mat scratch_a_;  // padded buffers reused from frame to frame
  cv::Mat scratch_b_;
  cv::Mat scratch_c_;
  cv::Mat mean_;     // CV_32F running mean, 0 = none
  cv::Mat count_;    // CV_32F frames averaged (a small integer)
  cv::Mat missing_;  // CV_32F consecutive frames without a sample (a small integer)
};

}  // namespace air
