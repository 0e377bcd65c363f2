#include "depth/depth_filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <opencv2/core/hal/intrin.hpp>
#include <vector>

#include "depth/depth_checks.hpp"
#include "geometry/errors.hpp"

namespace air {

using depth_detail::measured;

std::string DepthNoise::invalidReason() const {
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c)) return "a/b/c: must be finite";
  // sigma must stay positive over the working range of depth sensors (0.2 to 10 m).
  for (double z : {0.2, 0.5, 1.0, 2.0, 5.0, 10.0})
    if (!(sigma(z) > 0.0)) return "a/b/c: sigma(z) must be positive for z in 0.2-10 m";
  return {};
}

std::string DepthFilterOptions::invalidReason() const {
  if (std::string r = noise.invalidReason(); !r.empty()) return "noise." + r;
  if (std::string r = edges.invalidReason(); !r.empty()) return "edges." + r;
  if (!(temporal_reset_sigmas > 0.0)) return "temporal_reset_sigmas: must be positive";
  if (temporal_frames < 1 || temporal_frames > 1000) return "temporal_frames: must be in 1-1000";
  if (hold_frames < 0 || hold_frames > 250) return "hold_frames: must be in 0-250";
  if (spatial_radius < 1 || spatial_radius > 5) return "spatial_radius: must be in 1-5";
  if (!(spatial_sigma_px > 0.0)) return "spatial_sigma_px: must be positive";
  if (!(range_sigmas > 0.0)) return "range_sigmas: must be positive";
  return {};
}

DepthFilter::DepthFilter(DepthFilterOptions options) : options_(options) {
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("DepthFilterOptions: " + reason);
}

void DepthFilter::reset() {
  mean_.release();
  count_.release();
  missing_.release();
}

namespace {

// Padded images: a border of zeros (no measurement) around the image, so that the neighbourhood
// loops need no bounds checks. The interior is a view; the border stays zero.
cv::Mat paddedView(cv::Mat& storage, cv::Size size, int border) {
  const cv::Size padded(size.width + 2 * border, size.height + 2 * border);
  if (storage.size() != padded || storage.type() != CV_32FC1)
    storage = cv::Mat(padded, CV_32FC1, cv::Scalar(0));
  return storage(cv::Rect(border, border, size.width, size.height));
}

// Row v of a view into a padded image, offset by dv rows (may lie in the border).
const float* row(const cv::Mat& view, int v, int dv) {
  return reinterpret_cast<const float*>(view.data + static_cast<std::ptrdiff_t>(v + dv) *
                                                        static_cast<std::ptrdiff_t>(view.step));
}

void sanitizeInto(const cv::Mat& depth, cv::Mat& out) {
  cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* in = depth.ptr<float>(v);
      float* o = out.ptr<float>(v);
      for (int u = 0; u < depth.cols; ++u) o[u] = measured(in[u]) ? in[u] : 0.0f;
    }
  });
}

}  // namespace

cv::Mat DepthFilter::apply(const cv::Mat& depth) {
  cv::Mat out;
  apply(depth, out);
  return out;
}

void DepthFilter::apply(const cv::Mat& depth, cv::Mat& out) {
  depth_detail::requireDepthImage(depth, "depth filter input");
  if (out.data == depth.data) out.release();   // never filter in place: the taps read around
  const int border = options_.spatial_radius;  // >= 1: also what the flying-pixel test needs
  cv::Mat a = paddedView(scratch_a_, depth.size(), border);
  if (options_.temporal) {
    temporalInto(depth, a);
  } else {
    sanitizeInto(depth, a);
  }
  if (options_.remove_flying_pixels) {
    cv::Mat b = paddedView(scratch_b_, depth.size(), border);
    flyingInto(a, b);
    a = b;
  }
  out.create(depth.size(), CV_32FC1);
  if (options_.spatial) {
    spatialInto(a, out);
  } else {
    a.copyTo(out);
  }
}

cv::Mat DepthFilter::temporalStep(const cv::Mat& depth) {
  depth_detail::requireDepthImage(depth, "depth filter input");
  cv::Mat out(depth.size(), CV_32FC1);
  temporalInto(depth, out);
  return out;
}

cv::Mat DepthFilter::removeFlyingPixels(const cv::Mat& depth) const {
  depth_detail::requireDepthImage(depth, "depth filter input");
  cv::Mat storage;
  cv::Mat padded = paddedView(storage, depth.size(), 1);
  sanitizeInto(depth, padded);
  cv::Mat out(depth.size(), CV_32FC1);
  flyingInto(padded, out);
  return out;
}

cv::Mat DepthFilter::spatialStep(const cv::Mat& depth) {
  depth_detail::requireDepthImage(depth, "depth filter input");
  cv::Mat storage;
  cv::Mat padded = paddedView(storage, depth.size(), options_.spatial_radius);
  sanitizeInto(depth, padded);
  cv::Mat out(depth.size(), CV_32FC1);
  spatialInto(padded, out);
  return out;
}

void DepthFilter::temporalInto(const cv::Mat& depth, cv::Mat& out) {
  if (!mean_.empty() && mean_.size() != depth.size())
    throw InvalidInput("depth filter input: the depth image changed size from " +
                       std::to_string(mean_.cols) + "x" + std::to_string(mean_.rows) +
                       " without a reset");
  if (mean_.empty()) {
    mean_ = cv::Mat(depth.size(), CV_32FC1, cv::Scalar(0));
    count_ = cv::Mat(depth.size(), CV_32FC1, cv::Scalar(0));
    missing_ = cv::Mat(depth.size(), CV_32FC1, cv::Scalar(0));
  }
  const float k = static_cast<float>(options_.temporal_reset_sigmas);
  const auto a = static_cast<float>(options_.noise.a);
  const auto b = static_cast<float>(options_.noise.b);
  const auto c = static_cast<float>(options_.noise.c);
  const auto max_count = static_cast<float>(options_.temporal_frames);
  const auto hold = static_cast<float>(options_.hold_frames);
  cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* in = depth.ptr<float>(v);
      float* mean = mean_.ptr<float>(v);
      float* count = count_.ptr<float>(v);
      float* missing = missing_.ptr<float>(v);
      float* o = out.ptr<float>(v);
      const int cols = depth.cols;
      int u = 0;
#if CV_SIMD
      // The same steps as the loop below, lane by lane (the compiler does not vectorise that
      // loop itself: it keeps the division under the condition that uses it). Bit for bit the
      // same results.
      {
        using V = cv::v_float32;
        const V zero = cv::vx_setzero_f32();
        const V one = cv::vx_setall_f32(1.0f);
        const V huge = cv::vx_setall_f32(1e30f);
        const V va = cv::vx_setall_f32(a), vb = cv::vx_setall_f32(b), vc = cv::vx_setall_f32(c);
        const V vk = cv::vx_setall_f32(k);
        const V vmax = cv::vx_setall_f32(max_count);
        const V vhold = cv::vx_setall_f32(hold);
        for (; u + V::nlanes <= cols; u += V::nlanes) {
          const V z = cv::vx_load(in + u);
          const V m = cv::vx_load(mean + u);
          const V n = cv::vx_load(count + u);
          const V gone = cv::vx_load(missing + u);
          const V valid = (z > zero) & (z < huge);
          const V zv = cv::v_select(valid, z, zero);
          const V sigma = va + (vb + vc * m) * m;
          const V diff = zv - m;
          const V seen = n > zero;
          const V keep = valid & seen & (cv::v_abs(diff) <= vk * sigma);
          const V n_next = cv::v_select(keep, cv::v_min(n + one, vmax), one);
          const V m_next = cv::v_select(keep, m + diff / n_next, zv);
          const V held = ~valid & seen & (gone < vhold);
          const V m_out = cv::v_select(valid, m_next, cv::v_select(held, m, zero));
          cv::v_store(mean + u, m_out);
          cv::v_store(count + u, cv::v_select(valid, n_next, cv::v_select(held, n, zero)));
          cv::v_store(missing + u, cv::v_select(held, gone + one, zero));
          cv::v_store(o + u, m_out);
        }
      }
#endif
      // Selects, no branches; the state is float for the same reason (counts are small
      // integers, exact in float).
      for (; u < cols; ++u) {
        const float z = in[u];
        const float m = mean[u];
        const float n = count[u];
        // 0/1 masks as integers (bools would be turned back into branches).
        const std::uint32_t valid = static_cast<std::uint32_t>(z > 0.0f) &
                                    static_cast<std::uint32_t>(z < 1e30f);  // not NaN, inf, <= 0
        const float zv = valid ? z : 0.0f;
        const float sigma = a + (b + c * m) * m;
        const float diff = zv - m;
        const float spread = diff < 0.0f ? -diff : diff;
        // Go on averaging: the sample lies within k sigma of the running mean.
        const std::uint32_t keep = valid & static_cast<std::uint32_t>(n > 0.0f) &
                                   static_cast<std::uint32_t>(spread <= k * sigma);
        const float n_up = n + 1.0f < max_count ? n + 1.0f : max_count;
        const float n_next = keep ? n_up : 1.0f;
        const float step = diff / n_next;  // unconditionally: n_next >= 1
        const float m_next = keep ? m + step : zv;
        // Nothing measured: show the mean for up to `hold` frames, then forget it.
        const float gone = missing[u];
        const std::uint32_t held = (valid ^ 1u) & static_cast<std::uint32_t>(n > 0.0f) &
                                   static_cast<std::uint32_t>(gone < hold);
        const float m_kept = held ? m : 0.0f;
        const float n_kept = held ? n : 0.0f;
        mean[u] = valid ? m_next : m_kept;
        count[u] = valid ? n_next : n_kept;
        missing[u] = held ? gone + 1.0f : 0.0f;
        o[u] = mean[u];
      }
    }
  });
}

void DepthFilter::flyingInto(const cv::Mat& padded, cv::Mat& out) const {
  const auto rel = static_cast<float>(options_.edges.relative);
  const auto abs_term = static_cast<float>(options_.edges.absolute);
  const int width = padded.cols;
  struct Neighbour {
    int du;
    int dv;
    float pixels;
  };
  constexpr float kDiagonal = 1.41421356f;
  const Neighbour neighbours[8] = {{-1, 0, 1.0f},      {1, 0, 1.0f},        {0, -1, 1.0f},
                                   {0, 1, 1.0f},       {-1, -1, kDiagonal}, {1, -1, kDiagonal},
                                   {-1, 1, kDiagonal}, {1, 1, kDiagonal}};
  cv::parallel_for_(cv::Range(0, padded.rows), [&](const cv::Range& rows) {
    std::vector<float> consistent(static_cast<std::size_t>(width));
    std::vector<float> inconsistent(static_cast<std::size_t>(width));
    float* cons = consistent.data();
    float* inc = inconsistent.data();
    for (int v = rows.start; v < rows.end; ++v) {
      const float* mid = row(padded, v, 0);
      std::fill(consistent.begin(), consistent.end(), 0.0f);
      std::fill(inconsistent.begin(), inconsistent.end(), 0.0f);
      for (const Neighbour& nb : neighbours) {
        const float* n = row(padded, v, nb.dv) + nb.du;
        const float step = rel * nb.pixels;
        // Branch-free (vectorises): 1 or 0 per test.
        for (int u = 0; u < width; ++u) {
          const float z = mid[u];
          const float zn = n[u];
          const float valid = static_cast<float>(zn > 0.0f);
          const float apart =
              static_cast<float>(std::abs(zn - z) > step * std::min(z, zn) + abs_term);
          inc[u] += valid * apart;
          cons[u] += valid * (1.0f - apart);
        }
      }
      float* o = out.ptr<float>(v);
      // Fewer than 3 neighbours on its surface and more on another: a mixed sample. A corner of
      // a silhouette keeps 3 neighbours on its own side, an edge 5.
      for (int u = 0; u < width; ++u) o[u] = (cons[u] < 2.5f && inc[u] > cons[u]) ? 0.0f : mid[u];
    }
  });
}

void DepthFilter::spatialInto(const cv::Mat& padded, cv::Mat& out) {
  // Separable: along the rows into a padded intermediate, then along the columns (Pham & van
  // Vliet, ICME 2005): 2 (2r) taps a pixel instead of (2r + 1)^2 - 1, the same smoothing of a
  // surface, and each pass has the range kernel, so neither mixes across a step.
  const int r = options_.spatial_radius;
  std::vector<float> weights;  // for offsets 1..r
  const double inv2s2 = 1.0 / (2.0 * options_.spatial_sigma_px * options_.spatial_sigma_px);
  for (int d = 1; d <= r; ++d) weights.push_back(static_cast<float>(std::exp(-(d * d) * inv2s2)));
  const auto a = static_cast<float>(options_.noise.a);
  const auto b = static_cast<float>(options_.noise.b);
  const auto c = static_cast<float>(options_.noise.c);
  const auto support = static_cast<float>(options_.range_sigmas);
  const int width = padded.cols;
  cv::Mat mid = paddedView(scratch_c_, padded.size(), r);
  // One pass: each output pixel from `centre` and its neighbours at the given row offsets
  // (steps: -r..r, 0 excluded, times `stride` floats).
  auto pass = [&](const cv::Mat& in, cv::Mat& result, bool along_rows) {
    cv::parallel_for_(cv::Range(0, in.rows), [&](const cv::Range& rows) {
      // Locals: a store through a row pointer could alias anything captured by reference.
      const float la = a, lb = b, lc = c, lsupport = support;
      const int taps = 2 * r;
      std::vector<const float*> neighbour(static_cast<std::size_t>(taps));
      std::vector<float> tap_weight(static_cast<std::size_t>(taps));
      for (int d = -r, t = 0; d <= r; ++d) {
        if (d == 0) continue;
        tap_weight[static_cast<std::size_t>(t++)] =
            weights[static_cast<std::size_t>(std::abs(d) - 1)];
      }
      for (int v = rows.start; v < rows.end; ++v) {
        const float* centre = row(in, v, 0);
        for (int d = -r, t = 0; d <= r; ++d)
          if (d != 0)
            neighbour[static_cast<std::size_t>(t++)] = along_rows ? centre + d : row(in, v, d);
        float* o = result.ptr<float>(v);
        int u = 0;
#if CV_SIMD
        // The loop below, lane by lane, bit for bit (the compiler keeps its divisions scalar).
        using V = cv::v_float32;
        const V zero = cv::vx_setzero_f32();
        const V one = cv::vx_setall_f32(1.0f);
        const V va = cv::vx_setall_f32(la), vb = cv::vx_setall_f32(lb), vc = cv::vx_setall_f32(lc);
        const V vsupport = cv::vx_setall_f32(lsupport);
        for (; u + V::nlanes <= width; u += V::nlanes) {
          const V z = cv::vx_load(centre + u);
          const V spread = vsupport * (va + (vb + vc * z) * z);
          const V valid = z > zero;
          const V inv_support2 = cv::v_select(valid, one / (spread * spread), zero);
          V sum = z;  // the centre's own weight is 1
          V wsum = one;
          for (int t = 0; t < taps; ++t) {
            const V zn = cv::vx_load(neighbour[static_cast<std::size_t>(t)] + u);
            const V diff = zn - z;
            const V tent = cv::v_max(one - diff * diff * inv_support2, zero);
            const V w = cv::vx_setall_f32(tap_weight[static_cast<std::size_t>(t)]) * tent * tent;
            sum = sum + w * zn;
            wsum = wsum + w;
          }
          cv::v_store(o + u, cv::v_select(valid, sum / wsum, zero));
        }
#endif
        for (; u < width; ++u) {
          const float z = centre[u];
          const float spread = lsupport * (la + (lb + lc * z) * z);
          const float inv_support2 = z > 0.0f ? 1.0f / (spread * spread) : 0.0f;
          float sum = z;  // the centre's own weight is 1
          float wsum = 1.0f;
          // An invalid neighbour (0) is further from the centre than the support (z >
          // range_sigmas sigma(z) for any real sensor): weight 0.
          for (int t = 0; t < taps; ++t) {
            const float zn = neighbour[static_cast<std::size_t>(t)][u];
            const float diff = zn - z;
            const float tent = std::max(1.0f - diff * diff * inv_support2, 0.0f);
            const float w = tap_weight[static_cast<std::size_t>(t)] * tent * tent;
            sum += w * zn;
            wsum += w;
          }
          o[u] = z > 0.0f ? sum / wsum : 0.0f;
        }
      }
    });
  };
  pass(padded, mid, true);
  pass(mid, out, false);
}

}  // namespace air
