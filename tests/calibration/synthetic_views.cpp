#include "synthetic_views.hpp"

namespace air::testing {

bool synthesizeCorners(const PinholeCamera& camera, const Eigen::Isometry3d& camera_from_board,
                       const BoardSpec& board, double noise_px, std::mt19937& rng,
                       std::vector<cv::Point2f>* image_points,
                       std::vector<cv::Point3f>* object_points) {
  std::normal_distribution<double> noise(0.0, noise_px);
  image_points->clear();
  *object_points = board.objectPoints();
  for (const cv::Point3f& o : *object_points) {
    const Eigen::Vector3d p = camera_from_board * Eigen::Vector3d(o.x, o.y, o.z);
    if (p.z() <= 0.05) return false;
    const Eigen::Vector2d uv = camera.project(p);
    if (uv.x() < 0 || uv.y() < 0 || uv.x() > camera.width - 1 || uv.y() > camera.height - 1)
      return false;
    image_points->emplace_back(static_cast<float>(uv.x() + noise(rng)),
                               static_cast<float>(uv.y() + noise(rng)));
  }
  return true;
}

PinholeCamera kinectV2Color() {
  PinholeCamera c;
  c.width = 1920;
  c.height = 1080;
  c.fx = 1060.0;
  c.fy = 1058.0;
  c.cx = 958.0;
  c.cy = 536.0;
  c.dist = {0.04, -0.07, 0.0008, -0.0004, 0.02};
  return c;
}

}  // namespace air::testing
