#pragma once
// Fills the holes of a depth image from the surface around them (design.md §5 "Surface"): the
// slopes where a depth sensor returns nothing are where the paper's errors are largest.
//
// Each hole (a 4-connected region without measurements) small enough is filled in inverse depth
// w = 1/z, which is affine in the undistorted normalised image coordinates for any plane: first
// the plane of w fitted to the hole's border, then a membrane (harmonic) correction of the
// border's residuals, solved by red-black SOR. A plane is filled exactly whatever its slope and
// the lens distortion; a curved surface gets the smooth (harmonic) interpolation of its border,
// which across a narrow hole is the straight chord of 1/z.
//
// A hole whose border holds two surfaces (the border depths, sorted, have a gap that
// DepthDiscontinuity calls a separation) lies at an occlusion edge, and interpolating across it
// would bridge the two. `at_discontinuity` says what happens then:
//  - Background: fill from the farther surface only (the border beyond the last gap). Right for a
//  structured-light sensor, whose holes beside objects are the emitter's shadow on
//    the background.
//  - Foreground: fill from the nearer surface only (the border below the first gap). Right for a
//  time-of-flight sensor's grazing
//    slope: the slope is the near object's face turning away from the camera, and the depth jump
//    is at its far side, to the background beyond the silhouette.
//  - LeaveEmpty.
// A large hole whose sorted border depths have no such gap but whose border pixels within 6 px of
// each other lie on two surfaces (a grazing face receding towards the background, its dropouts
// joined along the whole face, so that its own depths fill the gap) is treated the same way,
// each pixel's window at least 8 px and split at its own gap.
// Such a hole is filled pixel by pixel, each from a plane fitted to the measurements of the
// chosen side around it (a window growing until it holds enough). A Kinect v2's grazing slope
// keeps a fraction of its pixels (a few tens of per cent at 18 degrees, scattered), and its
// dropouts join into one hole touching the background: each dropout is then filled from the
// slope's surviving pixels around it.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "depth/depth_discontinuity.hpp"
#include "depth/depth_rays.hpp"

namespace air {

enum class DiscontinuityFill { Background, Foreground, LeaveEmpty };
const char* toString(DiscontinuityFill f);

struct HoleFillerOptions {
  /// Holes larger than this many pixels are left empty (a region the sensor cannot see at all:
  /// out of range, the sky, a window).
  int max_hole_area = 20000;
  /// Holes with a pixel further than this from the nearest measurement are left empty: a thin
  /// band (a slope's dropouts) is filled however long, a wide blob is not.
  double max_hole_radius_px = 12.0;
  DepthDiscontinuity edges;
  /// Foreground suits the default sensor, the Kinect v2 (time of flight); Background a Kinect 360.
  DiscontinuityFill at_discontinuity = DiscontinuityFill::Foreground;
  /// Holes touching the image border are filled too (the image border is a free edge).
  bool fill_at_image_border = true;
  /// Fewer border pixels than this (on the side filled from): left empty.
  int min_border_pixels = 3;
  /// SOR stops when the largest update is below this depth (metres) or after max_iterations.
  double tolerance = 1e-5;
  int max_iterations = 300;

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

struct HoleFillResult {
  cv::Mat depth;   ///< CV_32FC1: the input with the filled holes; 0 where still empty
  cv::Mat filled;  ///< CV_8UC1: 1 where the depth was filled
  int holes = 0;   ///< holes found (4-connected regions without measurements)
  int holes_filled = 0;
  int holes_too_large = 0;
  int holes_at_discontinuity = 0;  ///< holes whose border held two surfaces (filled or not)
  int pixels_filled = 0;
};

class HoleFiller {
 public:
  /// Throws InvalidInput naming the field when the options are invalid.
  HoleFiller(std::shared_ptr<const DepthRays> rays, HoleFillerOptions options = {});
  explicit HoleFiller(const PinholeCamera& camera, HoleFillerOptions options = {});

  /// `depth`: CV_32FC1 of the camera's size, 0 (or negative, NaN) = no measurement. Throws
  /// InvalidInput naming the input otherwise. Deterministic whatever the number of threads.
  /// Not for concurrent calls on one filler (it reuses its scratch images).
  HoleFillResult fill(const cv::Mat& depth);
  /// The same into `result`, reusing its images when they have the right size and type.
  void fill(const cv::Mat& depth, HoleFillResult& result);

  const HoleFillerOptions& options() const { return options_; }
  const DepthRays& rays() const { return *rays_; }

 private:
  std::shared_ptr<const DepthRays> rays_;
  HoleFillerOptions options_;
  // Scratch reused from frame to frame.
  struct Run {
    int v;   // row
    int u0;  // first column
    int u1;  // one past the last
    int parent;
  };
  cv::Mat clean_, invalid_, distance_, local_;
  std::vector<Run> runs_;
  std::vector<int> row_start_;
  std::vector<int> hole_of_run_;
  std::vector<std::vector<int>> borders_;  // per hole
};

}  // namespace air
