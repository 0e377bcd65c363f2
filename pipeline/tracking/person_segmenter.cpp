#include "tracking/person_segmenter.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "geometry/errors.hpp"

namespace air::tracking {

std::string SegmentationOptions::invalidReason() const {
  if (open_radius_px < 0 || open_radius_px > 10)
    return "segmentation.open_radius_px: must be between 0 and 10 pixels";
  if (!(depth_jump > 0.0)) return "segmentation.depth_jump: must be > 0 metres";
  if (!(jump_sigmas >= 0.0)) return "segmentation.jump_sigmas: must be >= 0";
  if (min_pixels < 1) return "segmentation.min_pixels: must be at least 1";
  if (!(min_height_extent >= 0.0)) return "segmentation.min_height_extent: must be >= 0 metres";
  if (!(max_width > 0.0)) return "segmentation.max_width: must be > 0 metres";
  const std::string noise_reason = noise.invalidReason();
  if (!noise_reason.empty()) return "segmentation." + noise_reason;
  return {};
}

PersonSegmenter::PersonSegmenter(const PinholeCamera& depth_camera,
                                 const Eigen::Isometry3d& world_from_depth,
                                 const Eigen::Vector3d& world_up,
                                 const SegmentationOptions& options)
    : camera_(depth_camera), world_from_depth_(world_from_depth), up_(world_up), options_(options) {
  const std::string camera_reason = camera_.invalidReason();
  if (!camera_reason.empty())
    throw InvalidInput("head tracking: rear depth camera: " + camera_reason);
  if (!(std::abs(up_.norm() - 1.0) < 1e-3))
    throw InvalidInput("head tracking: world_up must be a unit vector");
  if (!world_from_depth_.matrix().allFinite())
    throw InvalidInput("head tracking: world_from_rear is not finite");
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("head tracking options: " + reason);
  rays_.resize(static_cast<std::size_t>(camera_.width) * static_cast<std::size_t>(camera_.height));
  for (int v = 0; v < camera_.height; ++v)
    for (int u = 0; u < camera_.width; ++u) {
      const Eigen::Vector3d r = camera_.rayThrough(Eigen::Vector2d(u, v));
      rays_[static_cast<std::size_t>(v) * static_cast<std::size_t>(camera_.width) +
            static_cast<std::size_t>(u)] = r.head<2>().cast<float>();
    }
  rotation_ = world_from_depth_.linear().cast<float>();
  translation_ = world_from_depth_.translation().cast<float>();
}

namespace {

// Separable min (erode) or max (dilate) over a (2r+1)^2 square, borders clamped. Single-threaded
// on purpose: on a busy 2-core machine OpenCV's parallel morphology waits longer for its workers
// than the work takes.
template <bool kMin>
void filterRows(const cv::Mat& in, int r, cv::Mat& out) {
  out.create(in.size(), CV_8UC1);
  const int w = in.cols;
  for (int v = 0; v < in.rows; ++v) {
    const std::uint8_t* a = in.ptr<std::uint8_t>(v);
    std::uint8_t* b = out.ptr<std::uint8_t>(v);
    std::copy(a, a + w, b);
    // Whole-row shifts, so that the inner loops vectorize.
    for (int d = 1; d <= r && d < w; ++d) {
      for (int u = 0; u < w - d; ++u)
        b[u] = kMin ? std::min(b[u], a[u + d]) : std::max(b[u], a[u + d]);
      for (int u = d; u < w; ++u) b[u] = kMin ? std::min(b[u], a[u - d]) : std::max(b[u], a[u - d]);
    }
  }
}

template <bool kMin>
void filterColumns(const cv::Mat& in, int r, cv::Mat& out) {
  out.create(in.size(), CV_8UC1);
  const int w = in.cols;
  for (int v = 0; v < in.rows; ++v) {
    std::uint8_t* b = out.ptr<std::uint8_t>(v);
    std::copy(in.ptr<std::uint8_t>(v), in.ptr<std::uint8_t>(v) + w, b);
    for (int k = std::max(0, v - r); k <= std::min(in.rows - 1, v + r); ++k) {
      const std::uint8_t* a = in.ptr<std::uint8_t>(k);
      for (int u = 0; u < w; ++u) b[u] = kMin ? std::min(b[u], a[u]) : std::max(b[u], a[u]);
    }
  }
}

}  // namespace

void PersonSegmenter::open(const cv::Mat& in, int r, cv::Mat& out, cv::Mat& scratch) {
  filterRows<true>(in, r, scratch);
  filterColumns<true>(scratch, r, out);
  filterRows<false>(out, r, scratch);
  filterColumns<false>(scratch, r, out);
}

Eigen::Vector3f PersonSegmenter::worldPoint(int u, int v, float z) const {
  const Eigen::Vector2f& r =
      rays_[static_cast<std::size_t>(v) * static_cast<std::size_t>(camera_.width) +
            static_cast<std::size_t>(u)];
  return rotation_ * Eigen::Vector3f(r.x() * z, r.y() * z, z) + translation_;
}

std::vector<PersonBlob> PersonSegmenter::segment(const cv::Mat& depth, const cv::Mat& foreground,
                                                 cv::Mat* labels) const {
  if (depth.type() != CV_32FC1 || depth.cols != camera_.width || depth.rows != camera_.height)
    throw InvalidInput("rear depth frame: expected a CV_32FC1 depth image of " +
                       std::to_string(camera_.width) + "x" + std::to_string(camera_.height) +
                       " (the rear depth camera), got " + std::to_string(depth.cols) + "x" +
                       std::to_string(depth.rows) + " of type " + std::to_string(depth.type()));
  if (foreground.type() != CV_8UC1 || foreground.size() != depth.size())
    throw InvalidInput("segmentation: the foreground mask must be CV_8UC1 of the depth's size");

  // The flood fill clears what it visits, so it works on its own copy of the mask.
  if (options_.open_radius_px > 0) {
    open(foreground, options_.open_radius_px, opened_, scratch_);
  } else {
    foreground.copyTo(opened_);
  }

  const int w = depth.cols;
  const int h = depth.rows;
  const auto* z = depth.ptr<float>(0);
  std::uint8_t* m = opened_.ptr<std::uint8_t>(0);
  const auto jump0 =
      static_cast<float>(options_.depth_jump + options_.jump_sigmas * options_.noise.a);
  const auto jump_b = static_cast<float>(options_.jump_sigmas * options_.noise.b);
  const auto z0 = static_cast<float>(options_.noise.z0);
  const Eigen::Vector3f up = up_.cast<float>();

  std::vector<PersonBlob> blobs;
  for (int start = 0; start < w * h; ++start) {
    if (m[start] == 0) continue;
    // Flood fill over 4-neighbours that are foreground and continuous in depth.
    queue_.clear();
    queue_.push_back(start);
    m[start] = 0;
    for (std::size_t q = 0; q < queue_.size(); ++q) {
      const int i = queue_[q];
      const int u = i % w;
      const float zi = z[i];
      const float limit = jump0 + jump_b * (zi - z0) * (zi - z0);
      const auto visit = [&](int j) {
        if (m[j] == 0 || std::abs(z[j] - zi) > limit) return;
        m[j] = 0;
        queue_.push_back(j);
      };
      if (u > 0) visit(i - 1);
      if (u + 1 < w) visit(i + 1);
      if (i >= w) visit(i - w);
      if (i + w < w * h) visit(i + w);
    }
    if (static_cast<int>(queue_.size()) < options_.min_pixels) continue;

    PersonBlob blob;
    blob.points.resize(queue_.size());
    int u0 = w, v0 = h, u1 = -1, v1 = -1;
    float top = -1e9f, bottom = 1e9f;
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (std::size_t k = 0; k < queue_.size(); ++k) {
      const int i = queue_[k];
      const int u = i % w;
      const int v = i / w;
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
      const Eigen::Vector2f& r = rays_[static_cast<std::size_t>(i)];
      const Eigen::Vector3f p =
          rotation_ * Eigen::Vector3f(r.x() * z[i], r.y() * z[i], z[i]) + translation_;
      const float height = up.dot(p);
      top = std::max(top, height);
      bottom = std::min(bottom, height);
      sum += p;
      blob.points[k] = p;
    }
    if (static_cast<double>(top - bottom) < options_.min_height_extent) continue;
    // Horizontal size: the largest distance from the blob's centre, perpendicular to up.
    const Eigen::Vector3f centre = sum / static_cast<float>(queue_.size());
    float radius2 = 0.0f;
    for (const Eigen::Vector3f& p : blob.points) {
      const Eigen::Vector3f d = p - centre;
      radius2 = std::max(radius2, (d - d.dot(up) * up).squaredNorm());
    }
    if (2.0f * std::sqrt(radius2) > static_cast<float>(options_.max_width)) continue;
    blob.pixels = queue_;
    blob.bbox = cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
    blob.top_height = top;
    blob.bottom_height = bottom;
    blobs.push_back(std::move(blob));
  }

  // Largest first, so the caller can stop early.
  std::vector<std::size_t> order(blobs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return blobs[a].points.size() > blobs[b].points.size();
  });
  std::vector<PersonBlob> sorted;
  sorted.reserve(blobs.size());
  for (std::size_t i : order) sorted.push_back(std::move(blobs[i]));

  if (labels != nullptr) {
    labels->create(depth.size(), CV_32SC1);
    labels->setTo(0);
    for (std::size_t k = 0; k < order.size(); ++k) {
      const int value = static_cast<int>(k) + 1;
      for (int i : sorted[k].pixels) labels->ptr<int>(0)[i] = value;
    }
  }
  return sorted;
}

}  // namespace air::tracking
