#include "tracking/head_estimator.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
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
  if (!(head_breadth_ratio >= 0.5 && head_breadth_ratio <= 1.5))
    return "head.head_breadth_ratio: must be in [0.5, 1.5]";
  if (!(head_height_ratio >= 0.5 && head_height_ratio <= 1.5))
    return "head.head_height_ratio: must be in [0.5, 1.5]";
  if (!(head_breadth_sigma > 0.0)) return "head.head_breadth_sigma: must be > 0";
  if (!(min_radius > 0.0 && min_radius < max_radius))
    return "head.min_radius: must be > 0 and below max_radius";
  if (!(default_radius >= min_radius && default_radius <= max_radius))
    return "head.default_radius: must lie within [min_radius, max_radius]";
  if (silhouette_margin_px < 0 || silhouette_margin_px > 16)
    return "head.silhouette_margin_px: must be between 0 and 16 pixels";
  if (min_head_points < 10) return "head.min_head_points: must be at least 10";
  if (!(max_residual_min > 0.0)) return "head.max_residual_min: must be > 0 metres";
  if (!(max_residual_sigmas >= 0.0)) return "head.max_residual_sigmas: must be >= 0";
  const std::string noise_reason = noise.invalidReason();
  if (!noise_reason.empty()) return "head." + noise_reason;
  if (iterations < 1 || iterations > 100) return "head.iterations: must be between 1 and 100";
  if (max_fit_points < min_head_points) return "head.max_fit_points: must be >= min_head_points";
  if (!(covariance_inflation >= 1.0)) return "head.covariance_inflation: must be >= 1";
  if (correlation_lag_px < 0 || correlation_lag_px > 64)
    return "head.correlation_lag_px: must be between 0 and 64";
  if (!(sigma_floor >= 0.0)) return "head.sigma_floor: must be >= 0 metres";
  return {};
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHuber = 1.5;         // residuals within 1.5 robust sigmas count fully
constexpr double kRejectSigmas = 4.0;  // beyond: not the head (flying pixels, the neck)

// The head model: an ellipsoid of half-axes (breadth r, height_ratio r, r) along (across, up,
// forward) about `centre`, in the head frame (those three axes, about a pivot near the head).
struct HeadParams {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.1;
  double breadth = 0.8;
};

// Where the ray o + t d (d unit) meets the model, in the frame where it is the unit sphere (a
// linear map keeps t): m = (o - c) / axes, e = d / axes, t = (-m.e - sqrt(disc)) / |e|^2. Rays
// that (nearly) miss it are held at a grazing limit (root >= 0.05 |e|, the sphere's 5 % of its
// radius), so that the set of points fitted does not depend on the estimate. `off2`: the ray's
// squared distance from the centre in unit-sphere units (1: grazing).
double hitDistance(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const HeadParams& p,
                   double height_ratio, double* off2 = nullptr) {
  const Eigen::Vector3d axes(p.breadth * p.radius, height_ratio * p.radius, p.radius);
  const Eigen::Vector3d m = (o - p.centre).cwiseQuotient(axes);
  const Eigen::Vector3d e = d.cwiseQuotient(axes);
  const double a = e.squaredNorm();
  const double b = m.dot(e);
  const double disc = b * b - a * (m.squaredNorm() - 1.0);
  if (off2 != nullptr) *off2 = m.squaredNorm() - b * b / a;
  const double root = std::sqrt(std::max(disc, 0.0025 * a));
  return (-b - root) / a;
}

struct HeadFit {
  HeadParams params;
  Eigen::Matrix<double, 5, 5> covariance = Eigen::Matrix<double, 5, 5>::Identity();
  double scale = 0.0;  // robust sigma of the depth residuals
  bool ok = false;
};

double robustScale(std::vector<double>& abs_residuals) {
  if (abs_residuals.empty()) return 0.0;
  const auto mid = abs_residuals.begin() + static_cast<std::ptrdiff_t>(abs_residuals.size() / 2);
  std::nth_element(abs_residuals.begin(), mid, abs_residuals.end());
  return 1.4826 * *mid;
}

// Robust Gauss-Newton on the depth residual along each point's ray: e_i = t_i - t_hit(params),
// t_i the measured distance from the camera centre o along the ray through p_i. Depth noise lies
// along the rays, so at the true surface these residuals have zero mean; a point-to-surface
// distance does not (its noise is curved around the head, which biases a cap seen at 3 m with
// 1.4 cm noise ~1 cm small). `free`: which of (centre, radius, breadth) move; the breadth, when
// free, has a prior (breadth_prior, breadth_sigma): the population's spread, which a head seen
// from one side and at 3 m with centimetres of noise only narrows; the radius, when free, may have
// one too (a shape learned over frames). Points are in the head frame
// (rays[i] = unit direction, ranges[i] = measured distance from o).
struct FitModel {
  bool free_radius = false;
  bool free_breadth = false;
  double height_ratio = 1.15;
  double breadth_prior = 0.8;
  double breadth_sigma = 0.04;
  double radius_prior = 0.0;
  double radius_sigma = 0.0;  // 0: no prior on the radius
  int iterations = 6;
};

HeadFit fitHead(const std::vector<Eigen::Vector3d>& rays, const std::vector<double>& ranges,
                const std::vector<int>& index, const Eigen::Vector3d& o, HeadParams p,
                const FitModel& model) {
  const bool free_radius = model.free_radius;
  const bool free_breadth = model.free_breadth;
  const double height_ratio = model.height_ratio;
  const int iterations = model.iterations;
  HeadFit fit;
  std::vector<double> abs_e;
  abs_e.reserve(index.size());
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  const auto apply = [&](HeadParams q, const Vec5& step) {
    q.centre += step.head<3>();
    q.radius += step(3);
    q.breadth += step(4);
    return q;
  };
  struct Row {
    Vec5 j;
    double e;
  };
  std::vector<Row> rows;
  rows.reserve(index.size());
  Mat5 h = Mat5::Identity();
  double scale = 0.0;
  constexpr double kStep = 1e-6;
  for (int it = 0; it <= iterations; ++it) {
    rows.clear();
    abs_e.clear();
    for (int i : index) {
      const auto k = static_cast<std::size_t>(i);
      const Eigen::Vector3d& d = rays[k];
      const double t0 = hitDistance(o, d, p, height_ratio);
      Row row;
      row.e = ranges[k] - t0;
      row.j.setZero();
      for (int c = 0; c < 5; ++c) {
        if ((c == 3 && !free_radius) || (c == 4 && !free_breadth)) continue;
        Vec5 delta = Vec5::Zero();
        delta(c) = kStep;
        row.j(c) = -(hitDistance(o, d, apply(p, delta), height_ratio) - t0) / kStep;
      }
      rows.push_back(row);
      abs_e.push_back(std::abs(row.e));
    }
    if (rows.size() < 10) return fit;
    // A floor of 1 mm: below it the sensor's quantization, not the fit, limits.
    scale = std::max(robustScale(abs_e), 0.001);
    h.setZero();
    Vec5 g = Vec5::Zero();
    const double inv_s2 = 1.0 / (scale * scale);
    for (const Row& row : rows) {
      const double ae = std::abs(row.e);
      if (ae > kRejectSigmas * scale) continue;
      const double w = (ae <= kHuber * scale ? 1.0 : kHuber * scale / ae) * inv_s2;
      h.noalias() += w * row.j * row.j.transpose();
      g.noalias() += w * row.j * row.e;
    }
    if (free_breadth) {  // the priors, in the same chi-square units
      const double w = 1.0 / (model.breadth_sigma * model.breadth_sigma);
      h(4, 4) += w;
      g(4) += w * (p.breadth - model.breadth_prior);
    }
    if (free_radius && model.radius_sigma > 0.0) {
      const double w = 1.0 / (model.radius_sigma * model.radius_sigma);
      h(3, 3) += w;
      g(3) += w * (p.radius - model.radius_prior);
    }
    // Parameters held fixed: an identity block, no step.
    if (!free_radius) {
      h(3, 3) = 1.0;
      g(3) = 0.0;
    }
    if (!free_breadth) {
      h(4, 4) = 1.0;
      g(4) = 0.0;
    }
    if (it == iterations) break;  // the last pass only evaluates h for the covariance
    const Eigen::LDLT<Mat5> ldlt(h);
    if (ldlt.info() != Eigen::Success) return fit;
    Vec5 step = -ldlt.solve(g);
    if (!step.allFinite()) return fit;
    // Keep steps modest: a cap seen from one side is weakly constrained along the view ray.
    const double n = step.head<3>().norm();
    if (n > 0.05) step.head<4>() *= 0.05 / n;
    step(4) = std::clamp(step(4), -0.1, 0.1);
    p = apply(p, step);
    if (!(p.radius > 0.01) || !(p.breadth > 0.3 && p.breadth < 2.0)) return fit;
    if (step.norm() < 1e-6) it = iterations - 1;  // converged: one more pass evaluates h
  }
  fit.params = p;
  fit.scale = scale;
  fit.covariance = h.inverse();
  if (!free_radius) fit.covariance(3, 3) = 0.0;
  if (!free_breadth) fit.covariance(4, 4) = 0.0;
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

// The residuals of the head points (`points`, their rays and ranges in the head frame) after the
// fit, laid out on the image over their box, and their correlation along rows and columns up to
// `lag` pixels.
struct ResidualField {
  const std::vector<int>& points;
  const PersonBlob& blob;
  int image_width;
  const std::vector<Eigen::Vector3d>& rays;
  const std::vector<double>& ranges;
  int u0, v0, u1, v1;
};

double residualCorrelationArea(const ResidualField& f, const Eigen::Vector3d& origin,
                               const HeadParams& params, double height_ratio, double scale, int lag,
                               int min_points, std::vector<float>& grid) {
  if (lag <= 0 || f.points.empty()) return 1.0;
  const int u0 = f.u0, v0 = f.v0, u1 = f.u1, v1 = f.v1;
  const int gw = u1 - u0 + 1;
  const int gh = v1 - v0 + 1;
  const auto cell = [gw](int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(u);
  };
  grid.assign(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh),
              std::numeric_limits<float>::quiet_NaN());
  const int w = f.image_width;
  const double clip = 3.0 * scale;  // outliers (the nose, the rim) do not set the correlation
  for (int i : f.points) {
    const auto k = static_cast<std::size_t>(i);
    const int pixel = f.blob.pixels[k];
    const int u = pixel % w - u0;
    const int v = pixel / w - v0;
    if (u < 0 || v < 0 || u >= gw || v >= gh) continue;
    const double e = f.ranges[k] - hitDistance(origin, f.rays[k], params, height_ratio);
    grid[cell(u, v)] = static_cast<float>(std::clamp(e, -clip, clip));
  }
  // Zero-mean residuals: the correlation at each lag along rows and along columns.
  double sum = 0.0, sum2 = 0.0;
  int count = 0;
  for (const float e : grid)
    if (!std::isnan(e)) {
      sum += static_cast<double>(e);
      sum2 += static_cast<double>(e) * static_cast<double>(e);
      ++count;
    }
  if (count < min_points) return 1.0;
  const double mean = sum / count;
  const double variance = sum2 / count - mean * mean;
  if (!(variance > 0.0)) return 1.0;
  const auto correlationSum = [&](int du, int dv) {
    double total = 0.0;
    for (int d = 1; d <= lag; ++d) {
      double products = 0.0;
      int pairs = 0;
      for (int v = 0; v + d * dv < gh; ++v)
        for (int u = 0; u + d * du < gw; ++u) {
          const float a = grid[cell(u, v)];
          const float b = grid[cell(u + d * du, v + d * dv)];
          if (std::isnan(a) || std::isnan(b)) continue;
          products += (static_cast<double>(a) - mean) * (static_cast<double>(b) - mean);
          ++pairs;
        }
      if (pairs < 20) break;
      const double rho = products / pairs / variance;
      if (rho <= 0.0) break;  // the correlation has died out (or is noise from here on)
      total += rho;
    }
    return total;
  };
  // A separable estimate of the area (in pixels) over which errors move together: one pixel
  // for white noise, about the matcher's window for a block-matched field.
  return (1.0 + 2.0 * correlationSum(1, 0)) * (1.0 + 2.0 * correlationSum(0, 1));
}

}  // namespace

HeadEstimator::HeadEstimator(cv::Size image_size, const Eigen::Vector3d& world_up,
                             const Eigen::Vector3d& camera_position, const HeadOptions& options)
    : image_size_(image_size), up_(world_up), camera_position_(camera_position), options_(options) {
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("head tracking options: " + reason);
}

std::optional<HeadMeasurement> HeadEstimator::estimate(const PersonBlob& blob) const {
  return estimate(blob, ShapeLookup());
}

std::optional<HeadMeasurement> HeadEstimator::estimate(const PersonBlob& blob,
                                                       const ShapeLookup& shape_of) const {
  const std::size_t n = blob.points.size();
  if (n < static_cast<std::size_t>(options_.min_head_points)) return std::nullopt;
  const Eigen::Vector3f up = up_.cast<float>();

  // The blob's inner points: those further than the margin from its silhouette (its mask eroded
  // by a square of 2 margin + 1 pixels; outside the blob's box counts as outside the blob).
  inner_.assign(n, 1);
  if (const int r = options_.silhouette_margin_px; r > 0) {
    const int w = image_size_.width;
    const cv::Rect box = blob.bbox;
    mask_.create(box.height + 2 * r, box.width + 2 * r, CV_8UC1);
    mask_.setTo(0);
    for (const int pixel : blob.pixels)
      mask_.at<unsigned char>(pixel / w - box.y + r, pixel % w - box.x + r) = 255;
    cv::erode(mask_, eroded_, cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}),
              {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    for (std::size_t i = 0; i < n; ++i) {
      const int pixel = blob.pixels[i];
      inner_[i] = eroded_.at<unsigned char>(pixel / w - box.y + r, pixel % w - box.x + r);
    }
  }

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
    if (heights_[i] < band_floor || inner_[i] == 0) continue;
    const Eigen::Vector3f d = blob.points[i] - axis;
    if ((d - d.dot(up) * up).squaredNorm() > max_offset2) continue;
    selected_.push_back(static_cast<int>(i));
    mean += blob.points[i].cast<double>();
  }
  if (static_cast<int>(selected_.size()) < options_.min_head_points) return std::nullopt;
  mean /= static_cast<double>(selected_.size());
  thin(selected_, options_.max_fit_points);

  // The head frame: across, up and forward (horizontally towards the camera) about the head
  // region's mean; each point as its ray from the camera and its measured distance along it.
  Eigen::Vector3d forward = camera_position_ - mean;
  forward -= forward.dot(up_) * up_;
  forward = forward.norm() > 1e-9 ? forward.normalized() : up_.unitOrthogonal();
  Eigen::Matrix3d basis;  // columns: across, up, forward (world)
  basis << up_.cross(forward), up_, forward;
  const Eigen::Vector3d pivot = mean;
  const Eigen::Vector3d origin = basis.transpose() * (camera_position_ - pivot);
  rays_.resize(n);
  ranges_.resize(n);
  const Eigen::Matrix3d to_head = basis.transpose();
  const auto prepare = [&](int i) {
    const auto j = static_cast<std::size_t>(i);
    const Eigen::Vector3d q = to_head * (blob.points[j].cast<double>() - pivot) - origin;
    ranges_[j] = q.norm();
    rays_[j] = ranges_[j] > 1e-9 ? Eigen::Vector3d(q / ranges_[j]) : Eigen::Vector3d::UnitZ();
  };
  for (int i : selected_) prepare(i);
  const double hr = options_.head_height_ratio;
  // The size held at first (a free fit from a poor start can shrink onto part of the cap), then
  // free, the breadth under the population's prior.
  FitModel held;
  held.height_ratio = hr;
  held.breadth_prior = options_.head_breadth_ratio;
  held.breadth_sigma = options_.head_breadth_sigma;
  held.iterations = 2;
  FitModel free = held;
  free.free_radius = true;
  free.free_breadth = options_.fit_breadth;
  free.iterations = options_.iterations;

  // Start behind the visible cap: its centroid lies about half a radius in front of the centre.
  HeadParams start;
  start.radius = options_.default_radius;
  start.breadth = options_.head_breadth_ratio;
  start.centre = 0.5 * start.radius * (-origin).normalized();
  HeadFit fit = fitHead(rays_, ranges_, selected_, origin, start, held);
  if (!fit.ok) return std::nullopt;
  fit = fitHead(rays_, ranges_, selected_, origin, fit.params, free);
  // A head that wants a size outside a head's is not a head (shoulders, a box, an arm).
  const auto sized = [&](const HeadFit& f) {
    return f.ok && f.params.radius >= options_.min_radius && f.params.radius <= options_.max_radius;
  };
  if (!sized(fit)) return std::nullopt;

  // Second pass: the points on that head's upper part (the neck and shoulders are not), chosen
  // by where their RAYS meet it, not by their noisy depths (a test on the depth keeps the
  // points whose noise happens to pull them one way, and biases the fit). Rays meeting it at a
  // steep incidence (near the silhouette) are left out: there the sensor's lateral jitter keeps
  // only the rays that hit the head, so depths lie in front of it.
  const double shell = std::max(4.0 * fit.scale, 0.02);
  const double max_off = std::sin(options_.max_incidence_deg * kPi / 180.0);
  const double world_centre_height = (pivot + basis * fit.params.centre).dot(up_);
  const double hit_floor = fit.params.centre.y() - 0.7 * hr * fit.params.radius;
  selected_.clear();
  const auto lowest = static_cast<float>(world_centre_height - 1.5 * hr * fit.params.radius);
  for (std::size_t i = 0; i < n; ++i) {
    // Cheap tests first: most of a blob is below the head.
    if (heights_[i] < lowest || inner_[i] == 0) continue;
    prepare(static_cast<int>(i));
    double off2 = 0.0;
    const double t_hit = hitDistance(origin, rays_[i], fit.params, hr, &off2);
    if (off2 > max_off * max_off) continue;
    if (std::abs(ranges_[i] - t_hit) > shell) continue;
    if ((origin + t_hit * rays_[i]).y() < hit_floor) continue;
    selected_.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(selected_.size()) < options_.min_head_points) return std::nullopt;
  const int head_points = static_cast<int>(selected_.size());
  all_head_ = selected_;
  thin(selected_, options_.max_fit_points);
  fit = fitHead(rays_, ranges_, selected_, origin, fit.params, free);
  if (!sized(fit)) return std::nullopt;
  const Eigen::Vector3d centre = pivot + basis * fit.params.centre;
  const double range = (centre - camera_position_).norm();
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
  const auto describe = [&](const HeadFit& f) {
    m.centre = pivot + basis * f.params.centre;
    m.radius = f.params.radius;
    m.breadth_ratio = f.params.breadth;
    m.top = m.centre + up_ * (hr * f.params.radius);
    Eigen::Vector3d ahead = camera_position_ - m.centre;
    ahead -= ahead.dot(up_) * up_;
    ahead = ahead.norm() > 1e-9 ? ahead.normalized() : Eigen::Vector3d::Zero();
    m.eye = m.top - up_ * options_.eye_below_top + ahead * options_.eye_forward;
  };
  describe(fit);
  m.frame_radius = m.radius;
  m.frame_breadth_ratio = m.breadth_ratio;
  // A learned shape for this head: the same points fitted again with it as the prior of the
  // size and breadth (from where this frame's own fit ended).
  if (shape_of) {
    if (const std::optional<HeadShape> shape = shape_of(m)) {
      if (!(shape->radius_sigma > 0.0 && shape->breadth_sigma > 0.0))
        throw InvalidInput("head shape: radius_sigma and breadth_sigma must be > 0");
      FitModel learned = free;
      learned.free_breadth = true;
      learned.breadth_prior = shape->breadth_ratio;
      learned.breadth_sigma = shape->breadth_sigma;
      learned.radius_prior = shape->radius;
      learned.radius_sigma = shape->radius_sigma;
      const HeadFit shaped = fitHead(rays_, ranges_, selected_, origin, fit.params, learned);
      if (sized(shaped)) {
        fit = shaped;
        describe(fit);
        m.shape_prior = true;
      }
    }
  }
  // eye = pivot + basis c + up (hr r - eye_below_top) + ...: its covariance from the centre's
  // and the radius' (the breadth does not move it).
  Eigen::Matrix<double, 3, 5> a = Eigen::Matrix<double, 3, 5>::Zero();
  a.leftCols<3>() = basis;
  a.col(3) = hr * up_;
  // The fit's covariance assumes independent pixels. Depth noise that is correlated over the
  // head (a structured-light camera's block matcher, quantization terraces) averages away far
  // less: the residuals' own correlation over the image says by how much.
  m.noise_correlation_area = residualCorrelationArea(
      ResidualField{all_head_, blob, w, rays_, ranges_, u0, v0, u1, v1}, origin, fit.params, hr,
      fit.scale, options_.correlation_lag_px, options_.min_head_points, grid_);
  const double inflation = std::max(options_.covariance_inflation, m.noise_correlation_area);
  m.eye_covariance = inflation * (a * fit.covariance * a.transpose()) +
                     options_.sigma_floor * options_.sigma_floor * Eigen::Matrix3d::Identity();
  m.points = head_points;
  m.residual = fit.scale;
  m.head_bbox = cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
  return m;
}

}  // namespace air::tracking
