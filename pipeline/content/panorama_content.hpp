#pragma once
// A 360-degree panorama (the paper's §3.3 viewer): an equirectangular image on a sphere around
// the eye, which the view can turn by yaw and pitch.
//
// Mapping. The panorama's frame is built from world up (RigCalibration::world_up) and world
// forward, the world +z axis (where the front camera looks at pan = tilt = 0) made horizontal:
// right = forward x up. A direction with components (x, y, z) along (right, up, forward) has
// longitude atan2(x, z) (0 straight ahead, +90 deg to the right, +-180 deg behind) and latitude
// asin(y) (+90 deg straight up). The image spans longitude -180..+180 deg from its left column
// to its right one and latitude +90..-90 deg from its top row to its bottom one:
//   u = 0.5 + lon / (2 pi),  v = 0.5 - lat / pi   (ContentMesh uv: u right, v down).
// So the image's centre is straight ahead, its left/right edges (the seam) straight behind,
// and it is seen unmirrored from inside. yaw and pitch turn the picture, not the eye: the
// panorama point at (lon = yaw, lat = pitch) is the one seen straight ahead.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "content/content_scene.hpp"

namespace air {

struct PanoramaOptions {
  double radius_m = 10.0;        ///< sphere radius; far enough to lie behind every real surface
  int longitude_segments = 128;  ///< around (2.8 deg each); >= 8
  int latitude_segments = 64;    ///< pole to pole (2.8 deg each); >= 4
  double yaw_rad = 0.0;    ///< longitude seen straight ahead; increasing it pans the view right
  double pitch_rad = 0.0;  ///< latitude seen straight ahead, in (-pi/2, pi/2); > 0 looks up

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

/// World directions of the panorama's axes for `world_up` (unit) and the options' yaw/pitch:
/// columns are the directions of (lon +90, lat 0), (lat +90) and (lon 0, lat 0). Throws
/// InvalidInput when world_up is not a unit vector or lies along world z (no forward).
Eigen::Matrix3d worldFromPanorama(const Eigen::Vector3d& world_up, const PanoramaOptions& options);

/// (longitude, latitude) in radians of a world direction (any length > 0).
Eigen::Vector2d panoramaLonLat(const Eigen::Vector3d& world_direction,
                               const Eigen::Matrix3d& world_from_panorama);
/// The unit world direction of (longitude, latitude).
Eigen::Vector3d panoramaDirection(double lon, double lat,
                                  const Eigen::Matrix3d& world_from_panorama);
/// The texture coordinate (u, v) of (longitude, latitude).
Eigen::Vector2d panoramaUv(double lon, double lat);

class PanoramaContent {
 public:
  /// Reads a JPEG or PNG (cv::imread). Images wider than `max_width` pixels are reduced (area
  /// averaging) so the texture fits a GPU; 0 keeps any size. Throws FileError naming the file
  /// when it is missing or not a readable image.
  static PanoramaContent load(const std::string& path, int max_width = 8192);

  /// Any size (a 2:1 image covers the sphere without stretching); grey or BGRA images are
  /// converted to BGR, 16-bit ones scaled to 8 bit. Throws InvalidInput when empty.
  explicit PanoramaContent(const cv::Mat& equirectangular, std::string name = "panorama");

  const cv::Mat& image() const { return image_; }  ///< 8-bit BGR
  const std::string& name() const { return name_; }

  /// The sphere around `eye` (world metres), textured with the image: one mesh, unlit, front
  /// faces towards the eye, seam vertices duplicated (u = 0 and u = 1), each pole a row of
  /// vertices (one per longitude segment, at its middle u) so no triangle spans the image's
  /// top or bottom row stretched. The texture is shared with image() (no copy).
  ContentScene scene(const Eigen::Vector3d& eye, const Eigen::Vector3d& world_up,
                     const PanoramaOptions& options = {}) const;

 private:
  cv::Mat image_;
  std::string name_;
};

}  // namespace air
