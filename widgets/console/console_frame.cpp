#include "console/console_frame.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace air::console {

namespace {

using Rgb = std::array<std::uint8_t, 3>;

void addAxes(LineSet* l, const Eigen::Isometry3d& pose, double length) {
  const Eigen::Vector3d o = pose.translation();
  l->add(o, pose * Eigen::Vector3d(length, 0, 0), {230, 60, 60});
  l->add(o, pose * Eigen::Vector3d(0, length, 0), {60, 210, 60});
  l->add(o, pose * Eigen::Vector3d(0, 0, length), {70, 110, 255});
}

void addFrustum(LineSet* l, const PinholeCamera& cam, const Eigen::Isometry3d& pose, double range,
                Rgb c) {
  const double w = cam.width, h = cam.height;
  const Eigen::Vector2d px[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  Eigen::Vector3d corner[4];
  for (int i = 0; i < 4; ++i) corner[i] = pose * (cam.rayThrough(px[i]) * range);
  const Eigen::Vector3d o = pose.translation();
  for (int i = 0; i < 4; ++i) {
    l->add(o, corner[i], c);
    l->add(corner[i], corner[(i + 1) % 4], c);
  }
}

/// Rays through every pixel (z = 1) of a camera, kept while the camera stays the same.
const std::vector<Eigen::Vector3f>& rayTable(const PinholeCamera& cam) {
  thread_local PinholeCamera cached;
  thread_local std::vector<Eigen::Vector3f> rays;
  const bool same = cached.width == cam.width && cached.height == cam.height &&
                    cached.fx == cam.fx && cached.fy == cam.fy && cached.cx == cam.cx &&
                    cached.cy == cam.cy && cached.dist == cam.dist;
  if (!same || rays.empty()) {
    rays.resize(static_cast<size_t>(cam.width) * static_cast<size_t>(cam.height));
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u)
        rays[static_cast<size_t>(v) * static_cast<size_t>(cam.width) + static_cast<size_t>(u)] =
            cam.rayThrough({u, v}).cast<float>();
    cached = cam;
  }
  return rays;
}

Rgb heightColour(double h) {
  // Blue (low) through teal to yellow (high) over -1.5 .. 1.5 m.
  const double t = std::clamp((h + 1.5) / 3.0, 0.0, 1.0);
  return {static_cast<std::uint8_t>(40 + 215 * t), static_cast<std::uint8_t>(90 + 140 * t),
          static_cast<std::uint8_t>(220 - 180 * t)};
}

}  // namespace

std::string fixedDigits(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

void LineSet::add(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Rgb c) {
  points.emplace_back(a.cast<float>());
  points.emplace_back(b.cast<float>());
  rgb.push_back(c);
}

LineSet rigLines(const RigCalibration& rig, const PanTilt& angles, double range) {
  LineSet l;
  addAxes(&l, Eigen::Isometry3d::Identity(), 0.3);
  const Eigen::Isometry3d front = rig.worldFromFront(angles.pan, angles.tilt);
  addAxes(&l, front, 0.12);
  addFrustum(&l, rig.front.depth, front, range, {200, 200, 200});
  const Eigen::Isometry3d projector = rig.worldFromProjector(angles.pan, angles.tilt);
  addAxes(&l, projector, 0.12);
  addFrustum(&l, rig.projector, projector, range, {255, 170, 40});
  addAxes(&l, rig.world_from_rear, 0.12);
  addFrustum(&l, rig.rear.depth, rig.world_from_rear, 0.6 * range, {60, 220, 230});
  // Motor axes: the outer one fixed in world, the inner one carried by the outer link.
  const bool pan_outer = rig.motors.order == ChainOrder::PanOuter;
  const MotorAxis& outer = pan_outer ? rig.motors.pan : rig.motors.tilt;
  const MotorAxis& inner = pan_outer ? rig.motors.tilt : rig.motors.pan;
  const Eigen::Isometry3d outer_motion = outer.motion(pan_outer ? angles.pan : angles.tilt);
  const Rgb magenta = {230, 80, 230};
  l.add(outer.point - 0.4 * outer.direction, outer.point + 0.4 * outer.direction, magenta);
  l.add(outer_motion * (inner.point - 0.4 * inner.direction),
        outer_motion * (inner.point + 0.4 * inner.direction), {160, 80, 255});
  return l;
}

void addUserFrustum(LineSet* l, const Eigen::Vector3d& eye, const Eigen::Vector3d& ll,
                    const Eigen::Vector3d& lr, const Eigen::Vector3d& ul) {
  const Eigen::Vector3d ur = lr + (ul - ll);
  const Eigen::Vector3d c[4] = {ll, lr, ur, ul};
  const Rgb green = {90, 255, 120};
  for (int i = 0; i < 4; ++i) {
    l->add(eye, c[i], green);
    l->add(c[i], c[(i + 1) % 4], green);
  }
}

WorldCloud worldCloud(const cv::Mat& depth, const cv::Mat& color, const RgbdIntrinsics& camera,
                      const Eigen::Isometry3d& world_from_front, const Eigen::Vector3d& up,
                      int stride) {
  WorldCloud c;
  if (depth.empty() || depth.type() != CV_32FC1 || depth.cols != camera.depth.width ||
      depth.rows != camera.depth.height)
    return c;
  stride = std::max(1, stride);
  // The depth camera's range bias out, as the surface stage takes it (rig.yaml depth_correction).
  cv::Mat corrected;
  if (!camera.depth_correction.empty()) camera.depth_correction.apply(depth, corrected);
  const cv::Mat& measured = camera.depth_correction.empty() ? depth : corrected;
  const std::vector<Eigen::Vector3f>& rays = rayTable(camera.depth);
  const Eigen::Matrix3f r = world_from_front.linear().cast<float>();
  const Eigen::Vector3f t = world_from_front.translation().cast<float>();
  const bool coloured = !color.empty() && color.type() == CV_8UC3 &&
                        color.cols == camera.color.width && color.rows == camera.color.height;
  const Eigen::Isometry3d color_from_depth = camera.color_from_depth;
  const Eigen::Vector3f upf = up.cast<float>();
  c.points.reserve(static_cast<size_t>(depth.total()) / static_cast<size_t>(stride * stride));
  c.rgb.reserve(c.points.capacity());
  for (int v = 0; v < measured.rows; v += stride) {
    const float* row = measured.ptr<float>(v);
    for (int u = 0; u < depth.cols; u += stride) {
      const float z = row[u];
      if (!(z > 0.0F)) continue;
      const Eigen::Vector3f p_cam =
          rays[static_cast<size_t>(v) * static_cast<size_t>(depth.cols) + static_cast<size_t>(u)] *
          z;
      const Eigen::Vector3f p = r * p_cam + t;
      Rgb rgb = heightColour(static_cast<double>(upf.dot(p)));
      if (coloured) {
        const Eigen::Vector3d q = color_from_depth * p_cam.cast<double>();
        if (q.z() > 0.0) {
          const Eigen::Vector2d px = camera.color.project(q);
          const int x = static_cast<int>(std::lround(px.x()));
          const int y = static_cast<int>(std::lround(px.y()));
          if (x >= 0 && y >= 0 && x < color.cols && y < color.rows) {
            const cv::Vec3b& b = color.at<cv::Vec3b>(y, x);
            rgb = {b[2], b[1], b[0]};
          }
        }
      }
      c.points.push_back(p);
      c.rgb.push_back(rgb);
    }
  }
  return c;
}

void addFootprint(LineSet* lines, WorldCloud* cloud, const PinholeCamera& projector,
                  const Eigen::Isometry3d& world_from_projector, const cv::Mat& image) {
  constexpr int kGx = 48, kGy = 30;
  struct Cell {
    float z = std::numeric_limits<float>::infinity();
    Eigen::Vector3f p = Eigen::Vector3f::Zero();
  };
  std::vector<Cell> grid(kGx * kGy);
  const Eigen::Isometry3d projector_from_world = world_from_projector.inverse();
  const Eigen::Matrix3f r = projector_from_world.linear().cast<float>();
  const Eigen::Vector3f t = projector_from_world.translation().cast<float>();
  const bool tint = !image.empty() && image.type() == CV_8UC3;
  const float fx = static_cast<float>(projector.fx), fy = static_cast<float>(projector.fy);
  const float cx = static_cast<float>(projector.cx), cy = static_cast<float>(projector.cy);
  const float w = static_cast<float>(projector.width), h = static_cast<float>(projector.height);
  for (size_t i = 0; i < cloud->points.size(); ++i) {
    const Eigen::Vector3f q = r * cloud->points[i] + t;
    if (q.z() <= 0.05F) continue;
    // The ideal pinhole is enough for a picture; the lens distortion moves pixels by a few.
    const float u = fx * q.x() / q.z() + cx, v = fy * q.y() / q.z() + cy;
    if (u < 0.0F || v < 0.0F || u >= w || v >= h) continue;
    const int gx = static_cast<int>(u / w * kGx), gy = static_cast<int>(v / h * kGy);
    Cell& cell = grid[static_cast<size_t>(gy) * kGx + static_cast<size_t>(gx)];
    if (q.z() < cell.z) {
      cell.z = q.z();
      cell.p = cloud->points[i];
    }
    if (tint) {
      const int x =
          std::min(image.cols - 1, static_cast<int>(u / w * static_cast<float>(image.cols)));
      const int y =
          std::min(image.rows - 1, static_cast<int>(v / h * static_cast<float>(image.rows)));
      const cv::Vec3b& b = image.at<cv::Vec3b>(y, x);
      if (b[0] + b[1] + b[2] > 30) {
        std::array<std::uint8_t, 3>& c = cloud->rgb[i];
        c = {static_cast<std::uint8_t>((c[0] + 3 * b[2]) / 4),
             static_cast<std::uint8_t>((c[1] + 3 * b[1]) / 4),
             static_cast<std::uint8_t>((c[2] + 3 * b[0]) / 4)};
      }
    }
  }
  const Rgb yellow = {255, 230, 0};
  auto occupied = [&](int x, int y) { return std::isfinite(grid[y * kGx + x].z); };
  auto link = [&](const Cell* a, const Cell* b) {
    if (a != nullptr && b != nullptr && (a->p - b->p).norm() < 0.15F)
      lines->add(a->p.cast<double>(), b->p.cast<double>(), yellow);
  };
  // Each image edge traced on the surface: the first lit cell of every column (row) from it.
  for (int side = 0; side < 4; ++side) {
    const Cell* prev = nullptr;
    const int n = side < 2 ? kGx : kGy;
    for (int k = 0; k < n; ++k) {
      const Cell* found = nullptr;
      const int m = side < 2 ? kGy : kGx;
      for (int s = 0; s < m && found == nullptr; ++s) {
        const int x = side == 0 ? k : side == 1 ? k : side == 2 ? s : kGx - 1 - s;
        const int y = side == 0 ? s : side == 1 ? kGy - 1 - s : k;
        if (occupied(x, y)) found = &grid[y * kGx + x];
      }
      link(prev, found);
      prev = found;
    }
  }
}

}  // namespace air::console
