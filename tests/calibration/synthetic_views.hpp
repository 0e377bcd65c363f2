#pragma once
// Board corners as a camera would see them, from known geometry, with pixel noise: the
// calibration maths tested on exact ground truth without rendering images.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "calibration/chessboard.hpp"
#include "geometry/pinhole_camera.hpp"

namespace air::testing {

/// Projects the board corners seen from `camera_from_board`; noise is Gaussian, sigma in px.
/// Returns false when a corner falls outside the image or behind the camera.
bool synthesizeCorners(const PinholeCamera& camera, const Eigen::Isometry3d& camera_from_board,
                       const BoardSpec& board, double noise_px, std::mt19937& rng,
                       std::vector<cv::Point2f>* image_points,
                       std::vector<cv::Point3f>* object_points);

PinholeCamera kinectV2Color();

}  // namespace air::testing
