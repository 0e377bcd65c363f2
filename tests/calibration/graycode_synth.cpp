#include "graycode_synth.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "calibration/graycode_patterns.hpp"
#include "geometry/pose.hpp"

namespace air::testing {

namespace {

constexpr int kLutSize = 1 << 16;

}  // namespace

GrayCodeRenderer::GrayCodeRenderer(GrayCodeScene scene) : scene_(std::move(scene)) {
  if (scene_.margin < 0.0) scene_.margin = scene_.board.square;
  patterns_ = graycodePatterns(scene_.projector.size());
  const int w = scene_.camera.width;
  const int h = scene_.camera.height;
  // Rays at pixel centres, with a one-pixel border so sub-samples interpolate between centres
  // (the distortion is smooth: over a pixel it is affine to far below a millipixel).
  rays_.create(h + 2, w + 2, CV_64FC3);
  cv::parallel_for_(cv::Range(0, h + 2), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      cv::Vec3d* r = rays_.ptr<cv::Vec3d>(y);
      for (int x = 0; x < w + 2; ++x) {
        const Eigen::Vector3d ray = scene_.camera.rayThrough({x - 1.0, y - 1.0});
        r[x] = cv::Vec3d(ray.x(), ray.y(), ray.z());
      }
    }
  });
  gamma_lut_.resize(kLutSize + 1);
  for (int i = 0; i <= kLutSize; ++i)
    gamma_lut_[static_cast<size_t>(i)] =
        static_cast<float>(255.0 * std::pow(static_cast<double>(i) / kLutSize, 1.0 / scene_.gamma));
}

GrayCodeSyntheticPose GrayCodeRenderer::render(const Eigen::Isometry3d& camera_from_board,
                                               const std::string& name, unsigned seed) const {
  const int w = scene_.camera.width;
  const int h = scene_.camera.height;
  const BoardSpec& b = scene_.board;
  const double sq = b.square;
  const double x_lo = -sq - scene_.margin;
  const double x_hi = b.cols * sq + scene_.margin;
  const double y_lo = -sq - scene_.margin;
  const double y_hi = b.rows * sq + scene_.margin;
  const Eigen::Matrix3d r_cb = camera_from_board.linear();
  const Eigen::Vector3d t_cb = camera_from_board.translation();
  const Eigen::Vector3d normal = r_cb.col(2);
  const double plane_d = normal.dot(t_cb);
  const Eigen::Isometry3d projector_from_camera = scene_.camera_from_projector.inverse();
  const PinholeCamera& proj = scene_.projector;

  // Albedo: 1 where printed white... but as radiance factors, per board point.
  auto albedo_at = [&](double bx, double by, bool* on_board) {
    *on_board = bx >= x_lo && bx <= x_hi && by >= y_lo && by <= y_hi;
    if (!*on_board) return 0.0;
    if (bx < -sq || bx >= b.cols * sq || by < -sq || by >= b.rows * sq) return scene_.white_albedo;
    const long sx = static_cast<long>(std::floor(bx / sq));
    const long sy = static_cast<long>(std::floor(by / sq));
    return ((sx + sy) % 2 == 0) ? scene_.black_albedo : scene_.white_albedo;
  };
  auto hit = [&](const Eigen::Vector3d& ray, Eigen::Vector3d* p_cam) {
    const double den = normal.dot(ray);
    if (std::abs(den) < 1e-12) return false;
    const double s = plane_d / den;
    if (s <= 0.0) return false;
    *p_cam = s * ray;
    return true;
  };

  // A ray r (z = 1) meets the board at s r = R (qx, qy, 0) + t, so (qx, qy, 1) / s = H r with
  // H = [R.col(0) R.col(1) t]^-1; 1/s > 0 in front of the camera.
  Eigen::Matrix3d plane;
  plane << r_cb.col(0), r_cb.col(1), t_cb;
  const Eigen::Matrix3d board_from_ray = plane.inverse();

  // Per camera pixel: mean on-board albedo (area-filtered), off-board fraction, projector pixel.
  cv::Mat albedo(h, w, CV_32FC1);
  cv::Mat off(h, w, CV_32FC1);
  cv::Mat map(h, w, CV_32FC2);
  GrayCodeSyntheticPose out;
  out.pose.name = name;
  out.projector_xy.create(h, w, CV_32FC2);
  const int n = std::max(1, scene_.albedo_samples);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* a_row = albedo.ptr<float>(y);
      float* o_row = off.ptr<float>(y);
      cv::Vec2f* m_row = map.ptr<cv::Vec2f>(y);
      cv::Vec2f* gt_row = out.projector_xy.ptr<cv::Vec2f>(y);
      for (int x = 0; x < w; ++x) {
        double a_sum = 0.0;
        int n_off = 0;
        // Stratified, jittered sub-samples: a regular grid would quantise the coverage of an
        // edge aligned with the pixel grid to 1/n steps and bias the corners found on it.
        uint32_t hash =
            (static_cast<uint32_t>(y) * 73856093u ^ static_cast<uint32_t>(x) * 19349663u) | 1u;
        auto jitter = [&hash]() {
          hash ^= hash << 13;
          hash ^= hash >> 17;
          hash ^= hash << 5;
          return static_cast<double>(hash & 0xffffu) / 65536.0;
        };
        for (int j = 0; j < n; ++j) {
          for (int i = 0; i < n; ++i) {
            const double fy = y + (j + jitter()) / n - 0.5 + 1.0;  // rays_ row coordinate
            const int y0 = static_cast<int>(std::floor(fy));
            const double wy = fy - y0;
            const double fx = x + (i + jitter()) / n - 0.5 + 1.0;
            const int x0 = static_cast<int>(std::floor(fx));
            const double wx = fx - x0;
            const cv::Vec3d& r00 = rays_.at<cv::Vec3d>(y0, x0);
            const cv::Vec3d& r01 = rays_.at<cv::Vec3d>(y0, x0 + 1);
            const cv::Vec3d& r10 = rays_.at<cv::Vec3d>(y0 + 1, x0);
            const cv::Vec3d& r11 = rays_.at<cv::Vec3d>(y0 + 1, x0 + 1);
            // Rays have z = 1: interpolate x and y, then map to the board by the plane's
            // homography.
            const double rx = (1 - wy) * ((1 - wx) * r00[0] + wx * r01[0]) +
                              wy * ((1 - wx) * r10[0] + wx * r11[0]);
            const double ry = (1 - wy) * ((1 - wx) * r00[1] + wx * r01[1]) +
                              wy * ((1 - wx) * r10[1] + wx * r11[1]);
            const Eigen::Vector3d qh = board_from_ray * Eigen::Vector3d(rx, ry, 1.0);
            bool on = false;
            double a = 0.0;
            if (qh.z() > 1e-12) a = albedo_at(qh.x() / qh.z(), qh.y() / qh.z(), &on);
            if (on) {
              a_sum += a;
            } else {
              ++n_off;
            }
          }
        }
        a_row[x] = static_cast<float>(a_sum / (n * n));
        o_row[x] = static_cast<float>(static_cast<double>(n_off) / (n * n));
        // The projector light at the pixel centre's board point.
        m_row[x] = cv::Vec2f(-100.f, -100.f);
        gt_row[x] = cv::Vec2f(nan, nan);
        const cv::Vec3d& rc = rays_.at<cv::Vec3d>(y + 1, x + 1);
        Eigen::Vector3d p;
        if (!hit({rc[0], rc[1], rc[2]}, &p)) continue;
        const Eigen::Vector3d pp = projector_from_camera * p;
        if (pp.z() <= 0.0) continue;
        const Eigen::Vector2d uv = proj.project(pp);
        const cv::Vec2f uvf(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
        m_row[x] = uvf;
        bool on = false;
        const Eigen::Vector3d q = r_cb.transpose() * (p - t_cb);
        albedo_at(q.x(), q.y(), &on);
        if (on && uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() <= proj.width - 0.5 &&
            uv.y() <= proj.height - 0.5)
          gt_row[x] = uvf;
      }
    }
  });

  const float ambient = static_cast<float>(scene_.ambient);
  const float power = static_cast<float>(scene_.projector_power / 255.0);
  const float bg = static_cast<float>(scene_.background);
  const double sigma = scene_.noise_sigma;
  out.pose.images.resize(patterns_.size());
  for (size_t k = 0; k < patterns_.size(); ++k) {
    cv::Mat lit;
    cv::remap(patterns_[k], lit, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar(0));
    cv::Mat& image = out.pose.images[k];
    image.create(h, w, CV_8UC1);
    cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        // A generator per (seed, image, row): the same images whatever the thread split.
        cv::RNG rng((static_cast<uint64_t>(seed) << 32) ^ (static_cast<uint64_t>(k) << 20) ^
                    static_cast<uint64_t>(y) ^ 0x9E3779B97F4A7C15ull);
        const float* a = albedo.ptr<float>(y);
        const float* o = off.ptr<float>(y);
        const uchar* l = lit.ptr<uchar>(y);
        uchar* dst = image.ptr<uchar>(y);
        for (int x = 0; x < w; ++x) {
          const float radiance = a[x] * (ambient + power * l[x]) + bg * o[x];
          const float t = std::min(std::max(radiance, 0.f), 1.f) * kLutSize;
          const int i = std::min(static_cast<int>(t), kLutSize - 1);
          const float f = t - static_cast<float>(i);
          const float v = gamma_lut_[static_cast<size_t>(i)] * (1.f - f) +
                          gamma_lut_[static_cast<size_t>(i) + 1] * f;
          dst[x] = cv::saturate_cast<uchar>(v + static_cast<float>(rng.gaussian(sigma)));
        }
      }
    });
  }
  return out;
}

std::vector<cv::Point2f> projectBoardIntoProjector(const GrayCodeScene& scene,
                                                   const Eigen::Isometry3d& camera_from_board) {
  const Eigen::Isometry3d projector_from_board =
      scene.camera_from_projector.inverse() * camera_from_board;
  std::vector<cv::Point2f> out;
  for (const cv::Point3f& o : scene.board.objectPoints()) {
    const Eigen::Vector2d uv =
        scene.projector.project(projector_from_board * Eigen::Vector3d(o.x, o.y, o.z));
    out.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
  }
  return out;
}

GrayCodeScene airLikeGrayCodeScene(cv::Size camera_size, cv::Size projector_size) {
  GrayCodeScene s;
  s.camera = PinholeCamera::fromFov(camera_size.width, camera_size.height, 60.0);
  s.camera.cx += 0.004 * camera_size.width;  // an off-centre principal point, as real ones are
  s.camera.cy -= 0.003 * camera_size.height;
  s.camera.fy = s.camera.fx * 1.001;
  s.camera.dist = {-0.12, 0.09, 0.0006, -0.0004, 0.0};
  PinholeCamera& p = s.projector;
  p.width = projector_size.width;
  p.height = projector_size.height;
  p.fx = 1.5 * p.width;
  p.fy = p.fx * 1.002;
  p.cx = 0.5 * p.width + 0.01 * p.width;
  p.cy = 0.95 * p.height;
  p.dist = {0.04, -0.03, 0.0, 0.0, 0.0};
  // Pitch the projector down so that the centre of its (shifted) image meets the camera's axis.
  const double mid_v = 0.5 * p.height;
  const double up = std::atan((mid_v - p.cy) / p.fy);  // negative: above the optical axis
  s.camera_from_projector.linear() = (Eigen::AngleAxisd(degToRad(1.5), Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(up, Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(degToRad(0.8), Eigen::Vector3d::UnitZ()))
                                         .toRotationMatrix();
  s.camera_from_projector.translation() = Eigen::Vector3d(0.12, -0.03, 0.01);
  s.board.kind = BoardSpec::Kind::Chessboard;
  s.board.cols = 9;
  s.board.rows = 6;
  s.board.square = 0.03;
  return s;
}

std::vector<Eigen::Isometry3d> graycodeBoardPoses(const GrayCodeScene& scene, int count) {
  // Rotations (degrees about x, y, z), where the board's centre sits in the projector image
  // (fractions of its width and height) and how far along that projector ray: spread over the
  // projector's image, distances and tilts so that both lenses' focal lengths, principal points
  // and distortion are observable.
  struct Spec {
    Eigen::Vector3d rot_deg;
    double u, v, distance;
  };
  static const Spec kSpecs[] = {
      {{4, -3, 6}, 0.50, 0.50, 0.75},      {{40, 0, 5}, 0.50, 0.30, 0.75},
      {{-40, 8, -4}, 0.50, 0.70, 0.75},    {{0, 40, 3}, 0.30, 0.50, 0.75},
      {{5, -40, -6}, 0.70, 0.50, 0.75},    {{28, 28, 12}, 0.30, 0.70, 0.80},
      {{-28, -28, -10}, 0.70, 0.30, 0.80}, {{28, -28, 25}, 0.70, 0.70, 0.80},
  };
  const BoardSpec& b = scene.board;
  const PinholeCamera& p = scene.projector;
  const Eigen::Vector3d board_centre(0.5 * (b.cols - 1) * b.square, 0.5 * (b.rows - 1) * b.square,
                                     0.0);
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < count && i < 8; ++i) {
    const Spec& sp = kSpecs[i];
    const Eigen::Vector3d ray = p.rayThrough({sp.u * p.width, sp.v * p.height});
    const Eigen::Vector3d centre = scene.camera_from_projector * (sp.distance * ray.normalized());
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = rotationFromEulerDegrees(sp.rot_deg);
    t.translation() = centre - t.linear() * board_centre;
    out.push_back(t);
  }
  return out;
}

}  // namespace air::testing
