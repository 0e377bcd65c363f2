#include "synthetic_rear.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <opencv2/imgproc.hpp>

namespace air::tracking::test {

namespace {

constexpr double kMiss = std::numeric_limits<double>::infinity();

// An ellipsoid of half-axes r * ratios (across, up, forward) about c, its forward the horizontal
// direction from c towards o: in the frame where it is a sphere of radius r the ray keeps its
// parameter t.
double hitHead(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
               const Eigen::Vector3d& up, double r, double breadth, double height) {
  Eigen::Vector3d forward = o - c;
  forward -= forward.dot(up) * up;
  forward = forward.norm() > 1e-9 ? forward.normalized() : up.unitOrthogonal();
  const Eigen::Vector3d across = up.cross(forward);
  const Eigen::Vector3d m((o - c).dot(across) / breadth, (o - c).dot(up) / height,
                          (o - c).dot(forward));
  const Eigen::Vector3d e(d.dot(across) / breadth, d.dot(up) / height, d.dot(forward));
  const double a = e.squaredNorm();
  const double b = m.dot(e);
  const double disc = b * b - a * (m.squaredNorm() - r * r);
  if (disc < 0.0) return kMiss;
  const double t = (-b - std::sqrt(disc)) / a;
  return t > 1e-6 ? t : kMiss;
}

// Vertical cylinder along `up` from `base` to base + up * h, capped.
double hitCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& base,
                   const Eigen::Vector3d& up, double r, double h) {
  const Eigen::Vector3d m = o - base;
  const Eigen::Vector3d mp = m - m.dot(up) * up;
  const Eigen::Vector3d dp = d - d.dot(up) * up;
  double best = kMiss;
  const double a = dp.squaredNorm();
  if (a > 1e-12) {
    const double b = mp.dot(dp);
    const double disc = b * b - a * (mp.squaredNorm() - r * r);
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double along = (m + t * d).dot(up);
      if (t > 1e-6 && along >= 0.0 && along <= h) best = t;
    }
  }
  for (double cap : {0.0, h}) {
    const double dn = d.dot(up);
    if (std::abs(dn) < 1e-12) continue;
    const double t = (cap - m.dot(up)) / dn;
    if (t <= 1e-6 || t >= best) continue;
    const Eigen::Vector3d q = m + t * d;
    if ((q - q.dot(up) * up).squaredNorm() <= r * r) best = t;
  }
  return best;
}

double hitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const SynthBox& box) {
  double t0 = -kMiss, t1 = kMiss;
  for (int k = 0; k < 3; ++k) {
    const double lo = box.centre[k] - 0.5 * box.size[k];
    const double hi = box.centre[k] + 0.5 * box.size[k];
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < lo || o[k] > hi) return kMiss;
      continue;
    }
    double a = (lo - o[k]) / d[k];
    double b = (hi - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return (t0 <= t1 && t0 > 1e-6) ? t0 : kMiss;
}

}  // namespace

SyntheticRear::SyntheticRear() {
  // Looking along world -z (turned 180 degrees about y), tilted up 22 degrees, 0.95 m above the
  // floor at y = 1.1.
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(22.0 * 3.14159265358979323846 / 180.0, Eigen::Vector3d::UnitX())
          .toRotationMatrix();
  world_from_rear.linear() = turn * tilt;
  world_from_rear.translation() = Eigen::Vector3d(0.0, 0.15, -0.05);
}

cv::Mat SyntheticRear::render(std::uint64_t seed) const {
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d o = world_from_rear.translation();
  const Eigen::Matrix3d r = world_from_rear.linear();
  const auto count = static_cast<std::size_t>(camera.width * camera.height);
  if (rays_.size() != count) {
    rays_.resize(count);
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u)
        rays_[static_cast<std::size_t>(v * camera.width + u)] =
            camera.rayThrough(Eigen::Vector2d(u, v));
  }
  cv::Mat field;  // correlated unit noise per pixel, when asked for
  if (correlation_px > 1) {
    cv::Mat white(camera.height, camera.width, CV_32FC1);
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u) white.at<float>(v, u) = static_cast<float>(gauss(rng));
    cv::boxFilter(white, field, CV_32F, cv::Size(correlation_px, correlation_px), cv::Point(-1, -1),
                  true, cv::BORDER_REFLECT_101);
    field *= static_cast<double>(correlation_px);
  }
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d& ray_cam = rays_[static_cast<std::size_t>(v * camera.width + u)];
      const Eigen::Vector3d d = (r * ray_cam).normalized();
      double t = kMiss;
      if (wall_z != 0.0 && std::abs(d.z()) > 1e-9) {
        const double tw = (wall_z - o.z()) / d.z();
        if (tw > 0.0) t = tw;
      }
      for (const SynthBox& b : boxes) t = std::min(t, hitBox(o, d, b));
      for (const SynthPerson& p : people) {
        const double body = p.height - 2.0 * p.head_height_ratio * p.head_radius;
        t = std::min(t, hitCylinder(o, d, p.floor, up, p.body_radius, body));
        t = std::min(t, hitHead(o, d, p.headCentre(up), up, p.head_radius, p.head_breadth_ratio,
                                p.head_height_ratio));
      }
      if (!std::isfinite(t)) continue;
      // z of the hit in the camera frame: t along the unit ray, ray_cam has z = 1.
      depth.at<float>(v, u) = static_cast<float>(t / ray_cam.norm());
    }
  if (fattening_px > 0) {
    cv::Mat far = depth.clone();
    far.setTo(1e6, depth <= 0.0f);
    cv::Mat nearest;
    const int size = 2 * fattening_px + 1;
    cv::erode(far, nearest, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(size, size)),
              cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    for (int v = 0; v < camera.height; ++v)
      for (int u = 0; u < camera.width; ++u) {
        float& z = depth.at<float>(v, u);
        if (z > 0.0f && z - nearest.at<float>(v, u) > 0.05f) z = nearest.at<float>(v, u);
      }
  }
  // The noise, drawn pixel by pixel in the same order as the hits.
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      float& z = depth.at<float>(v, u);
      if (!(z > 0.0f)) continue;
      const double g = field.empty() ? gauss(rng) : static_cast<double>(field.at<float>(v, u));
      z = static_cast<float>(static_cast<double>(z) +
                             noise_scale * noise.sigma(static_cast<double>(z)) * g);
    }
  return depth;
}

}  // namespace air::tracking::test
