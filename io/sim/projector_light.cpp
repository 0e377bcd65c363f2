#include "sim/projector_light.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>

#include "geometry/errors.hpp"

namespace air::sim {

namespace {

// Ratio between the sigmas of neighbouring levels of the defocus stack. The mixture of two
// levels has the exact variance wanted; a ratio of 1.6 keeps its shape close to a Gaussian's
// with 5 levels for the default sizes (0.6 to 3.65 px).
constexpr double kLevelRatio = 1.6;
// Nearest depth the stack covers (metres): nearer points take its last level (they are blurred
// less than a thin lens says). The depth cameras' minimum range: nothing measured is nearer.
constexpr double kNearestDepth = 0.5;

}  // namespace

ProjectorConfig projectorLightConfig(const SceneDescription& scene) {
  ProjectorConfig c = scene.projector;
  if (!scene.imperfections.projector_black_level) c.black_level = 0.0;
  if (!scene.imperfections.projector_falloff) c.falloff_reference_m = 0.0;
  if (!scene.imperfections.projector_defocus) c.aperture_mm = 0.0;
  return c;
}

ProjectorLight::ProjectorLight(const PinholeCamera& projector, const ProjectorConfig& config)
    : camera_(projector), lens_(projector), config_(config) {
  // The circle of confusion of a thin lens focused at s, for a point at depth z: aperture x
  // focal length x |1/z - 1/s| across (focal length in pixels gives pixels); sigma = that / 4.
  defocus_px_per_dioptre_ = static_cast<float>(0.25 * 1e-3 * config_.aperture_mm * camera_.fx);
  inverse_focus_ =
      config_.focus_distance_m > 0.0 ? static_cast<float>(1.0 / config_.focus_distance_m) : 0.0f;
  falloff_reference2_ =
      static_cast<float>(config_.falloff_reference_m * config_.falloff_reference_m);
  // The stack's sigmas: blur_px, then up by kLevelRatio until the largest blur at a depth of
  // kNearestDepth or beyond (at infinity |1/z - 1/s| = 1/s) is covered.
  std::vector<double> sigmas{std::max(0.0, config_.blur_px)};
  if (defocus_px_per_dioptre_ > 0.0f) {
    const double worst = std::max(blurSigmaAt(kNearestDepth), blurSigmaAt(1e9));
    // Up by kLevelRatio while that stays clear of `worst`, then `worst` itself.
    for (double s = std::max(sigmas.front() * kLevelRatio, 0.5); s * std::sqrt(kLevelRatio) < worst;
         s *= kLevelRatio)
      sigmas.push_back(s);
    if (worst > sigmas.back() * 1.05) sigmas.push_back(worst);
  }
  // Only the level in focus starts as an image (black, lightImage()); setImage makes the others.
  for (double s : sigmas) levels_.push_back({static_cast<float>(s * s), cv::Mat()});
  levels_.front().image = cv::Mat(projector.height, projector.width, CV_32FC3, cv::Scalar::all(0));
  // Ideal normalised bounds of the image: undistort points along its border.
  float x0 = std::numeric_limits<float>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  auto extend = [&](double u, double v) {
    const Eigen::Vector3d r = camera_.rayThrough(Eigen::Vector2d(u, v));
    x0 = std::min(x0, static_cast<float>(r.x()));
    x1 = std::max(x1, static_cast<float>(r.x()));
    y0 = std::min(y0, static_cast<float>(r.y()));
    y1 = std::max(y1, static_cast<float>(r.y()));
  };
  const double w = projector.width, h = projector.height;
  for (int k = 0; k <= 64; ++k) {
    const double s = k / 64.0;
    extend(-1.0 + s * (w + 1.0), -1.0);
    extend(-1.0 + s * (w + 1.0), h);
    extend(-1.0, -1.0 + s * (h + 1.0));
    extend(w, -1.0 + s * (h + 1.0));
  }
  const float mx = 0.05f * (x1 - x0), my = 0.05f * (y1 - y0);
  x_min_ = x0 - mx;
  x_max_ = x1 + mx;
  y_min_ = y0 - my;
  y_max_ = y1 + my;
}

void ProjectorLight::setImage(const cv::Mat& image) {
  if (image.cols != camera_.width || image.rows != camera_.height)
    throw InvalidInput("virtual projector: image is " + std::to_string(image.cols) + "x" +
                       std::to_string(image.rows) + ", the projector shows " +
                       std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1))
    throw InvalidInput("virtual projector: image must be 8-bit BGR or grey");
  // Projector response: linear = brightness * (black + (1 - black) (value / 255)^gamma), per
  // channel: a black pixel still emits black_level of white.
  const double black = std::min(std::max(config_.black_level, 0.0), 1.0);
  float lut[256];
  for (int i = 0; i < 256; ++i)
    lut[i] = static_cast<float>(config_.brightness *
                                (black + (1.0 - black) * std::pow(i / 255.0, config_.gamma)));
  cv::Mat light(image.rows, image.cols, CV_32FC3);
  bool any = black > 0.0;
  for (int v = 0; v < image.rows; ++v) {
    cv::Vec3f* dst = light.ptr<cv::Vec3f>(v);
    if (image.channels() == 3) {
      const cv::Vec3b* src = image.ptr<cv::Vec3b>(v);
      for (int u = 0; u < image.cols; ++u) {
        dst[u] = cv::Vec3f(lut[src[u][2]], lut[src[u][1]], lut[src[u][0]]);  // BGR -> RGB
        any = any || src[u][0] || src[u][1] || src[u][2];
      }
    } else {
      const std::uint8_t* src = image.ptr<std::uint8_t>(v);
      for (int u = 0; u < image.cols; ++u) {
        dst[u] = cv::Vec3f::all(lut[src[u]]);
        any = any || src[u];
      }
    }
  }
  dark_ = !any || config_.brightness <= 0.0;
  if (dark_) {  // irradiance() answers nothing: the other levels are not read
    levels_.front().image = light;
    return;
  }
  // Blur, in linear light (light adds linearly); nothing comes from beyond the image. Each level
  // blurs the one before by the difference of their variances.
  double previous = 0.0;
  for (Level& level : levels_) {
    const double add = std::sqrt(std::max(0.0, static_cast<double>(level.sigma2) - previous));
    if (add > 1e-3)
      cv::GaussianBlur(light, level.image, cv::Size(0, 0), add, add, cv::BORDER_CONSTANT);
    else
      light.copyTo(level.image);
    light = level.image;
    previous = static_cast<double>(level.sigma2);
  }
}

double ProjectorLight::blurSigmaAt(double z) const {
  const double base = std::max(0.0, config_.blur_px);
  if (defocus_px_per_dioptre_ <= 0.0f || !(z > 0.0)) return base;
  const double d = static_cast<double>(defocus_px_per_dioptre_) *
                   std::abs(1.0 / z - static_cast<double>(inverse_focus_));
  return std::sqrt(base * base + d * d);
}

void ProjectorLight::setPose(const Eigen::Isometry3d& world_from_projector) {
  world_from_projector_ = world_from_projector;
  const Eigen::Isometry3d inv = world_from_projector.inverse();
  projector_from_world_r_ = inv.rotation().cast<float>();
  projector_from_world_t_ = inv.translation().cast<float>();
  centre_ = world_from_projector.translation().cast<float>();
}

bool ProjectorLight::irradiance(const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                                Eigen::Vector3f& rgb) const {
  if (dark_) return false;
  const Eigen::Vector3f q = projector_from_world_r_ * p + projector_from_world_t_;
  if (q.z() <= 1e-6f) return false;
  const float x = q.x() / q.z();
  const float y = q.y() / q.z();
  if (x < x_min_ || x > x_max_ || y < y_min_ || y > y_max_) return false;
  const Eigen::Vector3f to_projector = centre_ - p;
  float cosine = n.dot(to_projector);
  if (cosine <= 0.0f) return false;  // the surface faces away from the projector
  const Eigen::Vector2d nd = lens_.apply(x, y);
  const double u = camera_.fx * nd.x() + camera_.cx;
  const double v = camera_.fy * nd.y() + camera_.cy;
  if (u < -1.0 || v < -1.0 || u >= camera_.width || v >= camera_.height) return false;
  Eigen::Vector3f sum;
  if (levels_.size() == 1) {
    sum = sample(levels_.front().image, u, v);
  } else {
    // The two levels around sigma(z)^2, mixed so that the mixture's variance is sigma(z)^2.
    const float d = defocus_px_per_dioptre_ * std::abs(1.0f / q.z() - inverse_focus_);
    const float s2 = levels_.front().sigma2 + d * d;
    std::size_t k = 1;
    while (k + 1 < levels_.size() && levels_[k].sigma2 < s2) ++k;
    const Level& a = levels_[k - 1];
    const Level& b = levels_[k];
    const float w = std::min(1.0f, std::max(0.0f, (s2 - a.sigma2) / (b.sigma2 - a.sigma2)));
    if (w <= 0.0f)
      sum = sample(a.image, u, v);
    else if (w >= 1.0f)
      sum = sample(b.image, u, v);
    else
      sum = (1.0f - w) * sample(a.image, u, v) + w * sample(b.image, u, v);
  }
  if (!(sum.x() > 0.0f || sum.y() > 0.0f || sum.z() > 0.0f)) return false;
  const float distance2 = to_projector.squaredNorm();
  if (cosine_falloff_) sum *= cosine / std::sqrt(distance2);
  // Inverse square, normalised at the reference distance.
  if (falloff_reference2_ > 0.0f) sum *= falloff_reference2_ / std::max(distance2, 1e-8f);
  rgb = sum;
  return true;
}

Eigen::Vector3f ProjectorLight::sample(const cv::Mat& image, double u, double v) const {
  // Bilinear, pixel centres at integer coordinates, black beyond the image.
  const double fu = std::floor(u), fv = std::floor(v);
  const int u0 = static_cast<int>(fu), v0 = static_cast<int>(fv);
  const float au = static_cast<float>(u - fu), av = static_cast<float>(v - fv);
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  auto add = [&](int uu, int vv, float w) {
    if (uu < 0 || vv < 0 || uu >= camera_.width || vv >= camera_.height || w <= 0.0f) return;
    const cv::Vec3f& c = image.at<cv::Vec3f>(vv, uu);
    sum += w * Eigen::Vector3f(c[0], c[1], c[2]);
  };
  add(u0, v0, (1 - au) * (1 - av));
  add(u0 + 1, v0, au * (1 - av));
  add(u0, v0 + 1, (1 - au) * av);
  add(u0 + 1, v0 + 1, au * av);
  return sum;
}

}  // namespace air::sim
