#pragma once
// Fusion of the views the platform saw at other pan/tilt angles into the current one (beyond the
// paper; design.md §5 "Surface"). Each settled view leaves a keyframe: its measured samples
// (every `subsample`-th pixel) as world points with normals, one keyframe per bin of pan and
// tilt, renewed at most every min_keyframe_interval_s and forgotten after max_age_s, so that a
// thing that moved away is not fused forever. Fusing splats the keyframes' samples into the
// current depth camera (the depth where the pixel's ray meets the sample's tangent plane; splats
// of one surface that overlap are averaged, weighted by how near each sample landed; a surface
// behind is hidden) and uses them only where the current frame measured nothing, in holes worth
// it (not the odd random dropout): where the hole stayed empty, and where the hole filler
// guessed, unless the sample lies behind the guess (then it is a surface the current view
// cannot see, hidden behind what was filled).
//
// Why it helps: some holes depend on where the camera looks. A Kinect v2 measures z up to 4.5 m,
// and a wall beyond that straight ahead comes into range at the side of the image once the
// platform pans (its z there is the distance times the cosine of the angle off the axis); a
// person who walked by uncovers the wall behind; the image border cuts off what another pan
// angle sees whole.
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "depth/depth_discontinuity.hpp"
#include "depth/depth_rays.hpp"
#include "ports/clock.hpp"
#include "rig/pan_tilt_kinematics.hpp"

namespace air {

struct SurfaceFusionOptions {
  double pose_bin_deg = 5.0;  ///< one keyframe per bin of this size in pan and in tilt
  int subsample = 2;          ///< samples kept: every n-th pixel of every n-th row
  std::size_t max_keyframes = 16;
  double max_age_s = 8.0;  ///< keyframes older than this are forgotten
  /// A bin's keyframe is renewed at most this often. 0: by every settled frame, so that it holds
  /// the temporal filter's latest, best averaged depth (about 1 ms per frame).
  double min_keyframe_interval_s = 0.0;
  /// Each sample covers (2 r + 1)^2 pixels around where it lands: with subsample n seen from
  /// about as far, samples land n pixels apart, so r = n / 2 leaves no gaps.
  int splat_radius_px = 1;
  /// Samples landing on one pixel within this fraction of the nearest one's depth are averaged
  /// (one surface seen twice); further behind, they are hidden by it.
  double merge_relative = 0.01;
  /// Tangent planes are not taken across a discontinuity, and a sample further behind a filled
  /// guess than this is hidden by it.
  DepthDiscontinuity edges;

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

struct FusionStats {
  int keyframes = 0;        ///< keyframes held
  int keyframes_used = 0;   ///< keyframes with a sample landing in the current view
  int pixels_fused = 0;     ///< current pixels that took a fused sample
  int pixels_rejected = 0;  ///< filled pixels whose fused sample lay behind the guess
};

class SurfaceFusion {
 public:
  /// Throws InvalidInput naming the field when the options are invalid.
  SurfaceFusion(std::shared_ptr<const DepthRays> rays, SurfaceFusionOptions options = {});

  /// Fuses the keyframes into the current frame seen from `world_from_camera` at time `now`.
  /// `depth` (CV_32FC1, 0 = none) is the current depth after hole filling, `filled` (CV_8UC1,
  /// nonzero = a filled guess) its filled pixels, `measured` (CV_8UC1, nonzero = measured now);
  /// pixels that take a fused sample get its depth, filled = 0 and fused = 1 (`fused` is
  /// allocated as CV_8UC1 and zeroed first). Drops keyframes older than max_age_s first.
  FusionStats fuse(const Eigen::Isometry3d& world_from_camera, Timestamp now, cv::Mat& depth,
                   cv::Mat& filled, const cv::Mat& measured, cv::Mat& fused);

  /// Keeps the measured samples of `measured_depth` (CV_32FC1, 0 = none; not filled or fused:
  /// only what the sensor saw) as the keyframe of the bin of `angles`, unless that bin's keyframe
  /// is younger than min_keyframe_interval_s. Returns whether a keyframe was stored.
  bool insert(const cv::Mat& measured_depth, const Eigen::Isometry3d& world_from_camera,
              const PanTilt& angles, Timestamp now);

  std::size_t keyframes() const { return keyframes_.size(); }
  void clear() { keyframes_.clear(); }
  const SurfaceFusionOptions& options() const { return options_; }

 private:
  struct Keyframe {
    int pan_bin = 0;
    int tilt_bin = 0;
    Timestamp time = 0;
    std::vector<Eigen::Vector3f> points;   // world
    std::vector<Eigen::Vector3f> normals;  // world, unit
  };
  void expire(Timestamp now);

  std::shared_ptr<const DepthRays> rays_;
  SurfaceFusionOptions options_;
  double max_distortion_px_ = 0.0;   // how far the lens moves a pixel from its pinhole place
  std::vector<Keyframe> keyframes_;  // oldest first
};

}  // namespace air
