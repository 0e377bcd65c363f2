#include "depth/surface_fusion.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "depth/depth_checks.hpp"
#include "geometry/errors.hpp"

namespace air {

std::string SurfaceFusionOptions::invalidReason() const {
  if (!(pose_bin_deg > 0.0)) return "pose_bin_deg: must be positive";
  if (subsample < 1 || subsample > 16) return "subsample: must be in 1-16";
  if (max_keyframes < 1) return "max_keyframes: must be at least 1";
  if (!(max_age_s > 0.0)) return "max_age_s: must be positive";
  if (!(min_keyframe_interval_s >= 0.0)) return "min_keyframe_interval_s: must not be negative";
  if (splat_radius_px < 0 || splat_radius_px > 8) return "splat_radius_px: must be in 0-8";
  if (!(merge_relative >= 0.0 && merge_relative < 1.0)) return "merge_relative: must be in 0-1";
  if (std::string r = edges.invalidReason(); !r.empty()) return "edges." + r;
  return {};
}

SurfaceFusion::SurfaceFusion(std::shared_ptr<const DepthRays> rays, SurfaceFusionOptions options)
    : rays_(std::move(rays)), options_(options) {
  if (!rays_) throw InvalidInput("SurfaceFusion: no depth camera rays");
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("SurfaceFusionOptions: " + reason);
  // How far the lens moves a pixel from its ideal pinhole place (over every pixel: a lens with
  // k2 < 0 need not be worst at the border).
  const PinholeCamera& c = rays_->camera();
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const double ui = c.fx * static_cast<double>(rays_->x(u, v)) + c.cx;
      const double vi = c.fy * static_cast<double>(rays_->y(u, v)) + c.cy;
      max_distortion_px_ = std::max(max_distortion_px_, std::hypot(ui - u, vi - v));
    }
}

void SurfaceFusion::expire(Timestamp now) {
  const Timestamp max_age = fromSeconds(options_.max_age_s);
  keyframes_.erase(std::remove_if(keyframes_.begin(), keyframes_.end(),
                                  [&](const Keyframe& k) { return now - k.time > max_age; }),
                   keyframes_.end());
}

bool SurfaceFusion::insert(const cv::Mat& measured_depth,
                           const Eigen::Isometry3d& world_from_camera, const PanTilt& angles,
                           Timestamp now) {
  const DepthRays& rays = *rays_;
  depth_detail::requireDepthImage(measured_depth, "fusion keyframe depth", rays.camera().size());
  expire(now);
  const double bin = options_.pose_bin_deg * 3.14159265358979323846 / 180.0;
  const int pan_bin = static_cast<int>(std::lround(angles.pan / bin));
  const int tilt_bin = static_cast<int>(std::lround(angles.tilt / bin));
  auto same = std::find_if(keyframes_.begin(), keyframes_.end(), [&](const Keyframe& k) {
    return k.pan_bin == pan_bin && k.tilt_bin == tilt_bin;
  });
  if (same != keyframes_.end()) {
    if (now - same->time < fromSeconds(options_.min_keyframe_interval_s)) return false;
    keyframes_.erase(same);
  }
  Keyframe k;
  k.pan_bin = pan_bin;
  k.tilt_bin = tilt_bin;
  k.time = now;
  const int s = options_.subsample;
  const int width = measured_depth.cols;
  const int height = measured_depth.rows;
  const Eigen::Matrix3f rotation = world_from_camera.rotation().cast<float>();
  const Eigen::Vector3f translation = world_from_camera.translation().cast<float>();
  auto sampleAt = [&](int u, int v, Eigen::Vector3f& p) {
    if (u < 0 || v < 0 || u >= width || v >= height) return false;
    const float z = measured_depth.at<float>(v, u);
    if (!depth_detail::measured(z)) return false;
    p = rays.point(u, v, z);
    return true;
  };
  for (int v = 0; v < height; v += s)
    for (int u = 0; u < width; u += s) {
      Eigen::Vector3f p;
      if (!sampleAt(u, v, p)) continue;
      // The tangent plane from the neighbours n pixels away on the same surface, one side or the
      // other; facing the camera when there is none.
      Eigen::Vector3f tangent[2];
      bool found[2] = {false, false};
      const int offsets[2][2] = {{s, 0}, {0, s}};
      for (int axis = 0; axis < 2; ++axis)
        for (int sign : {1, -1}) {
          Eigen::Vector3f q;
          if (found[axis] || !sampleAt(u + sign * offsets[axis][0], v + sign * offsets[axis][1], q))
            continue;
          if (options_.edges.separates(p.z(), q.z(), s)) continue;
          tangent[axis] = (q - p) * static_cast<float>(sign);
          found[axis] = true;
        }
      Eigen::Vector3f normal = -p.normalized();
      if (found[0] && found[1]) {
        const Eigen::Vector3f n = tangent[1].cross(tangent[0]);
        if (n.norm() > 0.0f) normal = n.normalized();
        if (normal.dot(p) > 0.0f) normal = -normal;
      }
      k.points.emplace_back(rotation * p + translation);
      k.normals.emplace_back(rotation * normal);
    }
  keyframes_.push_back(std::move(k));
  while (keyframes_.size() > options_.max_keyframes) keyframes_.erase(keyframes_.begin());
  return true;
}

namespace {

// Positive floats order as their bit patterns: an atomic minimum by compare-and-swap, whose
// result does not depend on the order the threads reach it.
void atomicMin(std::int32_t* slot, float value) {
  std::int32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  std::int32_t current = __atomic_load_n(slot, __ATOMIC_RELAXED);
  while (bits < current && !__atomic_compare_exchange_n(slot, &current, bits, true,
                                                        __ATOMIC_RELAXED, __ATOMIC_RELAXED)) {
  }
}

}  // namespace

FusionStats SurfaceFusion::fuse(const Eigen::Isometry3d& world_from_camera, Timestamp now,
                                cv::Mat& depth, cv::Mat& filled, const cv::Mat& measured,
                                cv::Mat& fused) {
  const DepthRays& rays = *rays_;
  const PinholeCamera& camera = rays.camera();
  const cv::Size size = camera.size();
  depth_detail::requireDepthImage(depth, "fusion depth", size);
  depth_detail::requireMask(filled, "fusion filled mask", size);
  depth_detail::requireMask(measured, "fusion measured mask", size);
  expire(now);
  FusionStats stats;
  stats.keyframes = static_cast<int>(keyframes_.size());
  fused = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  if (keyframes_.empty()) return stats;

  // Where samples can matter: blocks of 8x8 pixels with a hole worth fusing (a pixel nothing
  // filled, or at least kWorthFusing pixels not measured: not the odd random dropout, which the
  // filler closes as well as any sample would), grown by the most the lens distortion moves a
  // pixel from where an ideal pinhole puts it, plus the splat. A sample is looked up there by
  // its ideal pinhole pixel, cheaply, before the projection with distortion; in a frame with few
  // holes most samples stop at that look-up.
  const std::size_t pixels = static_cast<std::size_t>(size.area());
  constexpr int kBlock = 8;
  constexpr int kWorthFusing = 4;
  const int bw = (size.width + kBlock - 1) / kBlock;
  const int bh = (size.height + kBlock - 1) / kBlock;
  const std::uint8_t* measured_now = measured.ptr<std::uint8_t>();
  const std::uint8_t* filled_now = filled.ptr<std::uint8_t>();
  auto blockOf = [&](int u, int v) {
    return static_cast<std::size_t>(v / kBlock) * static_cast<std::size_t>(bw) +
           static_cast<std::size_t>(u / kBlock);
  };
  std::vector<int> unmeasured(static_cast<std::size_t>(bw * bh), 0);
  std::vector<std::uint8_t> open_block(static_cast<std::size_t>(bw * bh), 0);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      const std::size_t q = static_cast<std::size_t>(v) * static_cast<std::size_t>(size.width) +
                            static_cast<std::size_t>(u);
      if (measured_now[q]) continue;
      const std::size_t b = blockOf(u, v);
      if (!filled_now[q] || ++unmeasured[b] >= kWorthFusing) open_block[b] = 1;
    }
  std::vector<std::uint8_t> candidate(pixels, 0);  // unmeasured pixels of open blocks
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      const std::size_t q = static_cast<std::size_t>(v) * static_cast<std::size_t>(size.width) +
                            static_cast<std::size_t>(u);
      candidate[q] = !measured_now[q] && open_block[blockOf(u, v)];
    }
  const int grow =
      (static_cast<int>(std::ceil(max_distortion_px_)) + options_.splat_radius_px + kBlock) /
      kBlock;
  // Grown by `grow` blocks, with a margin of `grow` blocks outside the image.
  const int gw = bw + 2 * grow;
  const int gh = bh + 2 * grow;
  std::vector<std::uint8_t> near_hole(static_cast<std::size_t>(gw * gh), 0);
  for (int j = 0; j < bh; ++j)
    for (int i = 0; i < bw; ++i) {
      if (!open_block[static_cast<std::size_t>(j) * static_cast<std::size_t>(bw) +
                      static_cast<std::size_t>(i)])
        continue;
      for (int dj = 0; dj <= 2 * grow; ++dj)
        for (int di = 0; di <= 2 * grow; ++di)
          near_hole[static_cast<std::size_t>(j + dj) * static_cast<std::size_t>(gw) +
                    static_cast<std::size_t>(i + di)] = 1;
    }
  const auto fx = static_cast<float>(camera.fx);
  const auto fy = static_cast<float>(camera.fy);
  const auto cx = static_cast<float>(camera.cx);
  const auto cy = static_cast<float>(camera.cy);
  auto mayMatter = [&](float xn, float yn) {
    const float ui = fx * xn + cx;
    const float vi = fy * yn + cy;
    if (!(ui > -kBlock * grow && vi > -kBlock * grow && ui < size.width + kBlock * grow &&
          vi < size.height + kBlock * grow))
      return false;
    const int i = static_cast<int>(std::floor(ui / kBlock)) + grow;
    const int j = static_cast<int>(std::floor(vi / kBlock)) + grow;
    if (i < 0 || j < 0 || i >= gw || j >= gh) return false;
    return near_hole[static_cast<std::size_t>(j) * static_cast<std::size_t>(gw) +
                     static_cast<std::size_t>(i)] != 0;
  };

  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  const Eigen::Matrix3f rotation = camera_from_world.rotation().cast<float>();
  const Eigen::Vector3f translation = camera_from_world.translation().cast<float>();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<std::int32_t> zbuffer(pixels);
  {
    std::int32_t inf_bits;
    std::memcpy(&inf_bits, &inf, sizeof inf_bits);
    std::fill(zbuffer.begin(), zbuffer.end(), inf_bits);
  }
  // Fixed-point sums (2^-20 m, 2^-20): integer additions give the same total in any order, so
  // the parallel splatting stays deterministic.
  constexpr double kFixed = 1048576.0;
  std::vector<std::int64_t> sum_zw(pixels, 0);
  std::vector<std::int64_t> sum_w(pixels, 0);
  const int r = options_.splat_radius_px;
  const float reach = static_cast<float>(r) + 1.0f;  // tent weights reach 0 one pixel beyond r
  const auto merge = static_cast<float>(options_.merge_relative);

  // Each sample's splat: the pixels around where it lands, the depth where each pixel's ray
  // meets the sample's tangent plane (its own depth when that plane is seen too close to
  // edge-on to be stable), and a tent weight falling with the distance from where it landed.
  // Pass 0 keeps the nearest depth per pixel, pass 1 averages the samples within merge_relative
  // of it: overlapping splats of one surface are averaged (a minimum alone would pick the
  // noisiest nearer one), a surface behind it is not mixed in.
  for (int pass = 0; pass < 2; ++pass) {
    for (const Keyframe& k : keyframes_) {
      std::atomic<bool> used{false};
      const int n = static_cast<int>(k.points.size());
      cv::parallel_for_(cv::Range(0, (n + 4095) / 4096), [&](const cv::Range& chunks) {
        bool landed = false;
        for (int i = chunks.start * 4096; i < std::min(n, chunks.end * 4096); ++i) {
          const Eigen::Vector3f p = rotation * k.points[static_cast<std::size_t>(i)] + translation;
          if (!(p.z() > 0.05f)) continue;
          if (!mayMatter(p.x() / p.z(), p.y() / p.z())) continue;
          const Eigen::Vector2d pixel = camera.project(p.cast<double>());
          const int uc = static_cast<int>(std::lround(pixel.x()));
          const int vc = static_cast<int>(std::lround(pixel.y()));
          if (uc < -r || vc < -r || uc >= size.width + r || vc >= size.height + r) continue;
          landed = true;
          const Eigen::Vector3f normal = rotation * k.normals[static_cast<std::size_t>(i)];
          const float plane = normal.dot(p);
          for (int dv = -r; dv <= r; ++dv)
            for (int du = -r; du <= r; ++du) {
              const int u = uc + du;
              const int v = vc + dv;
              if (u < 0 || v < 0 || u >= size.width || v >= size.height) continue;
              const std::size_t q =
                  static_cast<std::size_t>(v) * static_cast<std::size_t>(size.width) +
                  static_cast<std::size_t>(u);
              if (!candidate[q]) continue;
              const Eigen::Vector3f ray(rays.x(q), rays.y(q), 1.0f);
              const float facing = normal.dot(ray);
              float z = p.z();
              if (std::abs(facing) > 0.2f * ray.norm()) {
                const float zp = plane / facing;
                if (std::abs(zp - p.z()) < 0.05f * p.z()) z = zp;
              }
              if (!(z > 0.0f)) continue;
              if (pass == 0) {
                atomicMin(&zbuffer[q], z);
                continue;
              }
              float nearest;
              std::memcpy(&nearest, &zbuffer[q], sizeof nearest);
              if (z > nearest * (1.0f + merge)) continue;
              const double w =
                  (1.0 -
                   std::abs(static_cast<double>(u) - pixel.x()) / static_cast<double>(reach)) *
                  (1.0 - std::abs(static_cast<double>(v) - pixel.y()) / static_cast<double>(reach));
              if (!(w > 0.0)) continue;
              const auto wi = static_cast<std::int64_t>(std::llround(w * kFixed));
              __atomic_fetch_add(&sum_w[q], wi, __ATOMIC_RELAXED);
              __atomic_fetch_add(
                  &sum_zw[q],
                  static_cast<std::int64_t>(std::llround(w * static_cast<double>(z) * kFixed)),
                  __ATOMIC_RELAXED);
            }
        }
        if (landed) used = true;
      });
      if (pass == 0) stats.keyframes_used += used ? 1 : 0;
    }
  }

  float* d = depth.ptr<float>();
  std::uint8_t* f = filled.ptr<std::uint8_t>();
  std::uint8_t* out = fused.ptr<std::uint8_t>();
  for (std::size_t q = 0; q < pixels; ++q) {
    if (sum_w[q] <= 0 || !candidate[q]) continue;
    const auto z =
        static_cast<float>(static_cast<double>(sum_zw[q]) / static_cast<double>(sum_w[q]));
    if (f[q] && depth_detail::measured(d[q]) &&
        static_cast<double>(z) >
            static_cast<double>(d[q]) + options_.edges.threshold(static_cast<double>(d[q]))) {
      ++stats.pixels_rejected;  // behind what the filler found: hidden from here
      continue;
    }
    d[q] = z;
    f[q] = 0;
    out[q] = 1;
    ++stats.pixels_fused;
  }
  return stats;
}

}  // namespace air
