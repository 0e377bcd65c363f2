#include "tracking/head_estimator.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <utility>

#include "geometry/errors.hpp"

namespace air::tracking {

std::string HeadOptions::invalidReason() const {
  if (!(eye_below_top >= 0.0 && eye_below_top < 0.5))
    return "head.eye_below_top: must be in [0, 0.5) metres";
  if (!(std::abs(eye_forward) < 0.5)) return "head.eye_forward: must be within +-0.5 metres";
  if (!(head_band > 0.0)) return "head.head_band: must be > 0 metres";
  if (!(max_head_offset > 0.0)) return "head.max_head_offset: must be > 0 metres";
  if (!(axis_band > 0.0 && axis_band <= head_band))
    return "head.axis_band: must be > 0 and at most head_band";
  if (!(min_radius > 0.0 && min_radius < max_radius))
    return "head.min_radius: must be > 0 and below max_radius";
  if (!(default_radius >= min_radius && default_radius <= max_radius))
    return "head.default_radius: must lie within [min_radius, max_radius]";
  if (min_head_points < 10) return "head.min_head_points: must be at least 10";
  if (!(max_residual_min > 0.0)) return "head.max_residual_min: must be > 0 metres";
  if (!(max_residual_sigmas >= 0.0)) return "head.max_residual_sigmas: must be >= 0";
  const std::string noise_reason = noise.invalidReason();
  if (!noise_reason.empty()) return "head." + noise_reason;
  if (iterations < 1 || iterations > 100) return "head.iterations: must be between 1 and 100";
  if (max_fit_points < min_head_points) return "head.max_fit_points: must be >= min_head_points";
  if (!(covariance_inflation >= 1.0)) return "head.covariance_inflation: must be >= 1";
  if (!(sigma_floor >= 0.0)) return "head.sigma_floor: must be >= 0 metres";
  return {};
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHuber = 1.5;         // residuals within 1.5 robust sigmas count fully
constexpr double kRejectSigmas = 4.0;  // beyond: not the head (flying pixels, the neck)

struct SphereFit {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();
  double scale = 0.0;  // robust sigma of the point-to-sphere distances
  bool ok = false;
};

double robustScale(std::vector<double>& abs_residuals) {
  if (abs_residuals.empty()) return 0.0;
  const auto mid = abs_residuals.begin() + static_cast<std::ptrdiff_t>(abs_residuals.size() / 2);
  std::nth_element(abs_residuals.begin(), mid, abs_residuals.end());
  return 1.4826 * *mid;
}

// Robust Gauss-Newton on the depth residual along each point's ray: e_i = t_i - t_hit(c, r),
// t_i the measured distance from the camera centre o along the ray through p_i, t_hit where that
// ray meets the sphere. Depth noise lies along the rays, so at the true sphere these residuals
// have zero mean; the point-to-sphere distance does not (its noise is curved around the sphere,
// which biases a cap seen at 3 m with 1.4 cm noise ~1 cm small). Rays that miss the current
// sphere count as grazing. With `fit_radius` false r stays fixed.
SphereFit fitSphere(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& index,
                    const Eigen::Vector3d& origin, Eigen::Vector3d centre, double radius,
                    bool fit_radius, int iterations) {
  SphereFit fit;
  std::vector<double> abs_e;
  abs_e.reserve(index.size());
  Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
  double scale = 0.0;
  struct Row {
    Eigen::Vector4d j;
    double e;
  };
  std::vector<Row> rows;
  rows.reserve(index.size());
  for (int it = 0; it <= iterations; ++it) {
    rows.clear();
    abs_e.clear();
    const Eigen::Vector3d m = centre - origin;
    const double m2 = m.squaredNorm();
    const double min_root = 0.05 * radius;  // grazing rays: the residual's slope blows up
    for (int i : index) {
      const Eigen::Vector3d q = points[static_cast<std::size_t>(i)].cast<double>() - origin;
      const double t = q.norm();
      if (t < 1e-9) continue;
      const Eigen::Vector3d d = q / t;
      const double b = d.dot(m);
      // Rays that (nearly) miss the current sphere are held at the grazing limit, so that the
      // set of points fitted does not depend on the estimate.
      const double root = std::sqrt(std::max(b * b - m2 + radius * radius, min_root * min_root));
      Row row;
      row.e = t - (b - root);
      row.j.head<3>() = -(d - (b * d - m) / root);
      row.j(3) = radius / root;
      rows.push_back(row);
      abs_e.push_back(std::abs(row.e));
    }
    if (rows.size() < 10) return fit;
    // A floor of 1 mm: below it the sensor's quantization, not the fit, limits.
    scale = std::max(robustScale(abs_e), 0.001);
    h.setZero();
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    const double inv_s2 = 1.0 / (scale * scale);
    for (const Row& row : rows) {
      const double ae = std::abs(row.e);
      if (ae > kRejectSigmas * scale) continue;
      const double w = (ae <= kHuber * scale ? 1.0 : kHuber * scale / ae) * inv_s2;
      h.noalias() += w * row.j * row.j.transpose();
      g.noalias() += w * row.j * row.e;
    }
    if (it == iterations) break;  // the last pass only evaluates h for the covariance
    Eigen::Vector4d step = Eigen::Vector4d::Zero();
    if (fit_radius) {
      const Eigen::LDLT<Eigen::Matrix4d> ldlt(h);
      if (ldlt.info() != Eigen::Success) return fit;
      step = -ldlt.solve(g);
    } else {
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(h.topLeftCorner<3, 3>());
      if (ldlt.info() != Eigen::Success) return fit;
      step.head<3>() = -ldlt.solve(g.head<3>());
    }
    if (!step.allFinite()) return fit;
    // Keep steps modest: a cap seen from one side is weakly constrained along the view ray.
    const double n = step.head<3>().norm();
    if (n > 0.05) step *= 0.05 / n;
    centre += step.head<3>();
    radius += step(3);
    if (!(radius > 0.01)) return fit;
    if (step.norm() < 1e-6) it = iterations - 1;  // converged: one more pass evaluates h
  }
  fit.centre = centre;
  fit.radius = radius;
  fit.scale = scale;
  if (fit_radius) {
    fit.covariance = h.inverse();
  } else {
    fit.covariance.setZero();
    fit.covariance.topLeftCorner<3, 3>() = h.topLeftCorner<3, 3>().inverse();
  }
  fit.ok = fit.covariance.allFinite();
  return fit;
}

// Keeps every k-th index so that at most `max_count` remain (a head at 1 m has ~2000 points;
// a fit needs far fewer, and its covariance is inflated for correlated noise anyway).
void thin(std::vector<int>& index, int max_count) {
  if (static_cast<int>(index.size()) <= max_count) return;
  const double stride = static_cast<double>(index.size()) / max_count;
  std::vector<int> kept;
  kept.reserve(static_cast<std::size_t>(max_count));
  for (int k = 0; k < max_count; ++k) kept.push_back(index[static_cast<std::size_t>(k * stride)]);
  index.swap(kept);
}

}  // namespace

HeadEstimator::HeadEstimator(cv::Size image_size, const Eigen::Vector3d& world_up,
                             const Eigen::Vector3d& camera_position, const HeadOptions& options)
    : image_size_(image_size), up_(world_up), camera_position_(camera_position), options_(options) {
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("head tracking options: " + reason);
}

std::optional<HeadMeasurement> HeadEstimator::estimate(const PersonBlob& blob) const {
  const std::size_t n = blob.points.size();
  if (n < static_cast<std::size_t>(options_.min_head_points)) return std::nullopt;
  const Eigen::Vector3f up = up_.cast<float>();

  // The top: a high percentile of the heights, robust to a few stray pixels.
  heights_.resize(n);
  for (std::size_t i = 0; i < n; ++i) heights_[i] = blob.points[i].dot(up);
  std::vector<float> sorted = heights_;
  const std::size_t k = std::max<std::size_t>(5, n / 200);
  const auto kth = sorted.begin() + static_cast<std::ptrdiff_t>(n - std::min(k, n));
  std::nth_element(sorted.begin(), kth, sorted.end());
  const float top = *kth;

  // The axis through the top region: its horizontal centroid.
  Eigen::Vector3f axis = Eigen::Vector3f::Zero();
  int axis_count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (heights_[i] > top - static_cast<float>(options_.axis_band)) {
      axis += blob.points[i];
      ++axis_count;
    }
  if (axis_count == 0) return std::nullopt;
  axis /= static_cast<float>(axis_count);
  // Only the camera's side of the head is seen, so that centroid lies in front of the axis:
  // move it back by half a radius, horizontally away from the camera.
  {
    Eigen::Vector3d away = axis.cast<double>() - camera_position_;
    away -= away.dot(up_) * up_;
    if (away.norm() > 1e-6)
      axis += (0.5 * options_.default_radius * away.normalized()).cast<float>();
  }

  // Head candidates: near the top and near that axis.
  const auto max_offset2 = static_cast<float>(options_.max_head_offset * options_.max_head_offset);
  const float band_floor = top - static_cast<float>(options_.head_band);
  selected_.clear();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (heights_[i] < band_floor) continue;
    const Eigen::Vector3f d = blob.points[i] - axis;
    if ((d - d.dot(up) * up).squaredNorm() > max_offset2) continue;
    selected_.push_back(static_cast<int>(i));
    mean += blob.points[i].cast<double>();
  }
  if (static_cast<int>(selected_.size()) < options_.min_head_points) return std::nullopt;
  mean /= static_cast<double>(selected_.size());
  thin(selected_, options_.max_fit_points);

  // Start behind the visible cap: its centroid lies about half a radius in front of the centre.
  const double r0 = options_.default_radius;
  const Eigen::Vector3d away = (mean - camera_position_).normalized();
  const Eigen::Vector3d start = mean + 0.5 * r0 * away;
  const int iters = options_.iterations;
  // The radius held at first: a free fit from a poor start can shrink onto part of the cap.
  SphereFit fit = fitSphere(blob.points, selected_, camera_position_, start, r0, false, 2);
  if (!fit.ok) return std::nullopt;
  fit = fitSphere(blob.points, selected_, camera_position_, fit.centre, r0, true, iters);
  // A sphere that wants a radius outside a head's is not a head (shoulders, a box, an arm).
  if (!fit.ok || fit.radius < options_.min_radius || fit.radius > options_.max_radius)
    return std::nullopt;

  // Second pass: the points on that sphere's upper part (the neck and shoulders are not), chosen
  // by where their RAYS meet the sphere, not by their noisy depths (a test on the depth keeps the
  // points whose noise happens to pull them one way, and biases the fit). Rays meeting the sphere
  // at a steep incidence (near the silhouette) are left out: there the sensor's lateral jitter
  // keeps only the rays that hit the head, so depths lie in front of the sphere.
  const double shell = std::max(4.0 * fit.scale, 0.02);
  const double centre_height = fit.centre.dot(up_);
  const double max_offset = fit.radius * std::sin(options_.max_incidence_deg * kPi / 180.0);
  const Eigen::Vector3d to_centre = fit.centre - camera_position_;
  selected_.clear();
  const auto lowest = static_cast<float>(centre_height - 1.5 * fit.radius);
  for (std::size_t i = 0; i < n; ++i) {
    if (heights_[i] < lowest) continue;  // cheap test first: most of a blob is below the head
    const Eigen::Vector3d q = blob.points[i].cast<double>() - camera_position_;
    const double t = q.norm();
    const Eigen::Vector3d d = q / t;
    const double b = d.dot(to_centre);
    const double off2 =
        to_centre.squaredNorm() - b * b;  // squared distance of the ray from the centre
    if (off2 > max_offset * max_offset) continue;
    const double t_hit = b - std::sqrt(fit.radius * fit.radius - off2);
    if (std::abs(t - t_hit) > shell) continue;
    if ((camera_position_ + t_hit * d).dot(up_) < centre_height - 0.7 * fit.radius) continue;
    selected_.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(selected_.size()) < options_.min_head_points) return std::nullopt;
  const int head_points = static_cast<int>(selected_.size());
  thin(selected_, options_.max_fit_points);
  fit = fitSphere(blob.points, selected_, camera_position_, fit.centre, fit.radius, true, iters);
  if (!fit.ok || fit.radius < options_.min_radius || fit.radius > options_.max_radius)
    return std::nullopt;
  if (!fit.ok) return std::nullopt;
  const double range = (fit.centre - camera_position_).norm();
  if (fit.scale >
      options_.max_residual_min + options_.max_residual_sigmas * options_.noise.sigma(range))
    return std::nullopt;

  // A head cut by the image border is not a whole head: its fit drifts.
  const int w = image_size_.width;
  const int h = image_size_.height;
  int u0 = w, v0 = h, u1 = -1, v1 = -1;
  for (int i : selected_) {
    const int pixel = blob.pixels[static_cast<std::size_t>(i)];
    const int u = pixel % w;
    const int v = pixel / w;
    if (u <= 0 || v <= 0 || u >= w - 1 || v >= h - 1) return std::nullopt;
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
    v0 = std::min(v0, v);
    v1 = std::max(v1, v);
  }

  HeadMeasurement m;
  m.centre = fit.centre;
  m.radius = fit.radius;
  m.top = fit.centre + up_ * fit.radius;
  Eigen::Vector3d forward = camera_position_ - fit.centre;
  forward -= forward.dot(up_) * up_;
  forward = forward.norm() > 1e-9 ? forward.normalized() : Eigen::Vector3d::Zero();
  m.eye = m.top - up_ * options_.eye_below_top + forward * options_.eye_forward;
  // eye = c + up (r - eye_below_top) + ...: its covariance from the centre's and radius'.
  Eigen::Matrix<double, 3, 4> a;
  a.leftCols<3>().setIdentity();
  a.col(3) = up_;
  m.eye_covariance = options_.covariance_inflation * (a * fit.covariance * a.transpose()) +
                     options_.sigma_floor * options_.sigma_floor * Eigen::Matrix3d::Identity();
  m.points = head_points;
  m.residual = fit.scale;
  m.head_bbox = cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
  return m;
}

}  // namespace air::tracking
