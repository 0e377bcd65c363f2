#pragma once
// People in the rear depth: the foreground mask cleaned by a morphological opening, split into
// connected components whose neighbouring pixels are continuous in depth (so a person walking in
// front of another is a separate blob even where their images overlap), and kept when the blob
// is big enough in 3D to be a person's upper body. Points are in world coordinates, heights
// along world up.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.hpp"
#include "tracking/depth_noise.hpp"

namespace air::tracking {

struct SegmentationOptions {
  /// Radius (pixels) of a square morphological opening of the foreground; 0 = none (default:
  /// isolated speckle never forms a blob of min_pixels anyway, and at 640x480 the opening costs
  /// about a millisecond; 1 breaks one-pixel bridges between blobs).
  int open_radius_px = 0;
  /// Neighbouring pixels belong to one blob when their depths differ by less than
  /// depth_jump + jump_sigmas · σ(z): a head above the shoulders (about 0.1 m behind the chest,
  /// seen from below) stays attached, a person behind another (0.3 m or more) does not.
  double depth_jump = 0.15;
  double jump_sigmas = 4.0;
  DepthNoise noise;
  /// Smallest blob, in pixels, looked at at all (a head at 4 m is about 600 pixels on a Kinect).
  int min_pixels = 150;
  /// A blob must span at least this along up (metres): a head alone (behind a sofa, or cut off
  /// from the shoulders by a time-of-flight camera's invalid edge pixels) shows 0.15-0.2 m.
  double min_height_extent = 0.12;
  /// ... and at most this horizontally (metres): wider is furniture or a wall.
  double max_width = 2.0;

  std::string invalidReason() const;
};

/// One connected foreground blob that may be a person.
struct PersonBlob {
  std::vector<Eigen::Vector3f> points;  ///< world, metres
  std::vector<int> pixels;              ///< v * width + u of each point
  cv::Rect bbox;                        ///< in the depth image
  float top_height = 0.0f;              ///< highest point along up (metres, world origin = 0)
  float bottom_height = 0.0f;
};

class PersonSegmenter {
 public:
  /// `depth_camera`: the rear depth camera's model (with its distortion); `world_from_depth` its
  /// pose; `world_up` unit. Precomputes the ray of every pixel. Throws InvalidInput naming the
  /// bad argument.
  PersonSegmenter(const PinholeCamera& depth_camera, const Eigen::Isometry3d& world_from_depth,
                  const Eigen::Vector3d& world_up, const SegmentationOptions& options = {});

  const SegmentationOptions& options() const { return options_; }
  const PinholeCamera& camera() const { return camera_; }
  const Eigen::Isometry3d& worldFromDepth() const { return world_from_depth_; }
  const Eigen::Vector3d& up() const { return up_; }

  /// Blobs of `depth` (CV_32FC1) within `foreground` (CV_8UC1, non-zero = foreground), largest
  /// first. `labels` (optional) receives CV_32SC1: 1 + the blob's index, 0 elsewhere.
  std::vector<PersonBlob> segment(const cv::Mat& depth, const cv::Mat& foreground,
                                  cv::Mat* labels = nullptr) const;

  /// World point of pixel (u, v) at depth z.
  Eigen::Vector3f worldPoint(int u, int v, float z) const;
  /// Morphological opening of a CV_8UC1 mask by a (2r+1)² square (`scratch`: working memory).
  static void open(const cv::Mat& in, int r, cv::Mat& out, cv::Mat& scratch);

 private:
  PinholeCamera camera_;
  Eigen::Isometry3d world_from_depth_;
  Eigen::Vector3d up_;
  SegmentationOptions options_;
  std::vector<Eigen::Vector2f> rays_;  // per pixel: (x/z, y/z) of its undistorted ray
  Eigen::Matrix3f rotation_;
  Eigen::Vector3f translation_;
  mutable cv::Mat opened_;
  mutable cv::Mat scratch_;
  mutable std::vector<int> queue_;
};

}  // namespace air::tracking
