#pragma once
// A tiny exact ray caster for unit tests of pipeline/tracking without the virtual rig: a pinhole
// rear camera (no distortion) looking at a wall, boxes and "people" (a vertical capped cylinder
// with an ellipsoid head on top, facing the camera; io/sim's shaped body has shoulders, arms and a
// nose besides), depth noise σ(z) of a chosen model along the rays.
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/pinhole_camera.hpp"
#include "tracking/depth_noise.hpp"

namespace air::tracking::test {

struct SynthPerson {
  Eigen::Vector3d floor = Eigen::Vector3d::Zero();  ///< world floor point under the head
  double height = 1.75;
  double body_radius = 0.2;
  double head_radius = 0.1;  ///< half-length front to back
  /// Half-breadth and half-height over head_radius (adult means; 1 and 1: a sphere).
  double head_breadth_ratio = 0.8;
  double head_height_ratio = 1.15;
  Eigen::Vector3d headCentre(const Eigen::Vector3d& up) const {
    return floor + up * (height - head_height_ratio * head_radius);
  }
  Eigen::Vector3d eye(const Eigen::Vector3d& up, double below_top = 0.11) const {
    return floor + up * (height - below_top);
  }
};

struct SynthBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.3);  ///< axis-aligned in world
};

struct SyntheticRear {
  PinholeCamera camera = PinholeCamera::fromFov(640, 480, 57.8);
  /// World is y down (up = -y), floor at y = 1.1; the camera 0.95 m above it looking along -z,
  /// tilted up 22 degrees, like the tracking_* scenes.
  Eigen::Isometry3d world_from_rear = Eigen::Isometry3d::Identity();
  Eigen::Vector3d up = Eigen::Vector3d(0, -1, 0);
  double wall_z = -4.0;  ///< a wall facing the camera at this world z (0: none)
  std::vector<SynthPerson> people;
  std::vector<SynthBox> boxes;
  DepthNoise noise;          ///< σ(z) of the depth noise, along the rays
  double noise_scale = 1.0;  ///< 0: exact depths
  /// > 1: the noise is white noise box-averaged over this many pixels square (rescaled to keep
  /// σ), as a structured-light camera's block matcher correlates it; 1: white per pixel.
  int correlation_px = 1;
  /// > 0: a structured-light camera's edge fattening (io/sim's depth renderer does the same): a
  /// pixel within this many pixels (square window) of a surface nearer by more than 5 cm reads
  /// that surface's exact depth, before the noise.
  int fattening_px = 0;

  SyntheticRear();
  /// Depth image (CV_32FC1, metres along z; 0 = nothing hit) for noise seed `seed`.
  cv::Mat render(std::uint64_t seed) const;

 private:
  mutable std::vector<Eigen::Vector3d> rays_;  // per pixel, camera frame, z = 1 (cached)
};

}  // namespace air::tracking::test
