#include "projection/triangle_rasterizer.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace air {

namespace {

constexpr int kSubBits = 8;  // vertices snap to 1/256 pixel, as GPUs do
constexpr std::int64_t kSub = 1 << kSubBits;
// Triangles reaching beyond +-4 NDC are clipped to it: keeps snapped coordinates and edge
// products well inside 64 bits for images up to 16k pixels wide.
constexpr double kGuard = 4.0;
constexpr int kBandRows = 32;           // rows per parallel band
constexpr int kChunkTriangles = 16384;  // triangles per binning chunk

enum Code : std::uint8_t {
  kLeft = 1,
  kRight = 2,
  kBottom = 4,
  kTop = 8,
  kNear = 16,
  kFar = 32,
  kGuardBand = 64,  // beyond the guard band or w <= 0: must be clipped before snapping
  kViewport = kLeft | kRight | kBottom | kTop | kNear | kFar,
  kNeedsClip = kNear | kFar | kGuardBand,
};

std::uint8_t outcode(const Eigen::Vector4d& c) {
  std::uint8_t code = 0;
  const double w = c.w();
  if (c.x() < -w) code |= kLeft;
  if (c.x() > w) code |= kRight;
  if (c.y() < -w) code |= kBottom;
  if (c.y() > w) code |= kTop;
  if (c.z() < -w) code |= kNear;
  if (c.z() > w) code |= kFar;
  if (!(w > 0.0) || std::abs(c.x()) > kGuard * w || std::abs(c.y()) > kGuard * w)
    code |= kGuardBand;
  return code;
}

// Round half away from zero to 1/256 pixel, as llround (a libm call, slow here) does.
std::int32_t snap(double p) {
  const double v = p * kSub;
  return static_cast<std::int32_t>(v >= 0.0 ? v + 0.5 : v - 0.5);
}

std::int64_t floorDiv(std::int64_t a, std::int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
std::int64_t ceilDiv(std::int64_t a, std::int64_t b) {
  return -floorDiv(-a, b);
}

}  // namespace

void TriangleRasterizer::rasterize(const std::vector<Eigen::Vector4d>& clip,
                                   const std::vector<Eigen::Vector3i>& triangles, int width,
                                   int height, VisibilityBuffer& out) {
  out.inv_w.create(height, width, CV_32F);
  out.triangle.create(height, width, CV_32S);
  out.inv_w.setTo(0.0);
  out.triangle.setTo(-1);
  if (width <= 0 || height <= 0) return;

  const double half_w = 0.5 * width, half_h = 0.5 * height;
  auto toScreen = [&](const Eigen::Vector4d& c) {
    ScreenVertex s;
    const double iw = 1.0 / c.w();
    const double px = (c.x() * iw + 1.0) * half_w - 0.5;
    const double py = (1.0 - c.y() * iw) * half_h - 0.5;
    s.x = snap(px);
    s.y = snap(py);
    s.px = px;
    s.py = py;
    s.inv_w = iw;
    return s;
  };

  // Vertices: outcodes and, where no clipping is needed, snapped screen positions.
  const std::size_t nv = clip.size();
  screen_.resize(nv);
  codes_.resize(nv);
  cv::parallel_for_(cv::Range(0, static_cast<int>((nv + 4095) / 4096)), [&](const cv::Range& r) {
    for (std::size_t i = static_cast<std::size_t>(r.start) * 4096;
         i < std::min(nv, static_cast<std::size_t>(r.end) * 4096); ++i) {
      codes_[i] = outcode(clip[i]);
      if ((codes_[i] & kNeedsClip) == 0) screen_[i] = toScreen(clip[i]);
    }
  });

  const int bands = (height + kBandRows - 1) / kBandRows;
  const int nt = static_cast<int>(triangles.size());
  const int chunks = (nt + kChunkTriangles - 1) / kChunkTriangles;
  bins_.resize(static_cast<std::size_t>(chunks) * bands);
  clip_list_.resize(chunks);
  for (auto& b : bins_) b.clear();
  for (auto& c : clip_list_) c.clear();

  auto bandsOf = [&](std::int32_t y0, std::int32_t y1, std::int32_t y2, int& first, int& last) {
    const std::int64_t lo = ceilDiv(std::min({y0, y1, y2}), kSub);
    const std::int64_t hi = floorDiv(std::max({y0, y1, y2}), kSub);
    if (hi < 0 || lo >= height || lo > hi) return false;
    first = static_cast<int>(std::max<std::int64_t>(lo, 0)) / kBandRows;
    last = static_cast<int>(std::min<std::int64_t>(hi, height - 1)) / kBandRows;
    return true;
  };

  // Binning: each chunk of triangles, in order, into the bands its rows touch.
  cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& r) {
    for (int c = r.start; c < r.end; ++c) {
      const int t_end = std::min(nt, (c + 1) * kChunkTriangles);
      for (int t = c * kChunkTriangles; t < t_end; ++t) {
        const Eigen::Vector3i& tri = triangles[t];
        const std::uint8_t c0 = codes_[tri[0]], c1 = codes_[tri[1]], c2 = codes_[tri[2]];
        if ((c0 & c1 & c2 & kViewport) != 0) continue;
        if (((c0 | c1 | c2) & kNeedsClip) != 0) {
          clip_list_[c].push_back(t);
          continue;
        }
        int first = 0, last = 0;
        if (!bandsOf(screen_[tri[0]].y, screen_[tri[1]].y, screen_[tri[2]].y, first, last))
          continue;
        for (int b = first; b <= last; ++b)
          bins_[static_cast<std::size_t>(c) * bands + b].push_back(t);
      }
    }
  });

  // Triangles that cross the near, far or guard planes: clipped in homogeneous coordinates
  // (Sutherland-Hodgman), fanned into triangles that keep their source index.
  extra_.clear();
  extra_bins_.resize(bands);
  for (auto& b : extra_bins_) b.clear();
  static const std::array<Eigen::Vector4d, 6> kPlanes = {
      Eigen::Vector4d(0, 0, 1, 1),       Eigen::Vector4d(0, 0, -1, 1),
      Eigen::Vector4d(-1, 0, 0, kGuard), Eigen::Vector4d(1, 0, 0, kGuard),
      Eigen::Vector4d(0, -1, 0, kGuard), Eigen::Vector4d(0, 1, 0, kGuard)};
  std::vector<Eigen::Vector4d> poly, next;
  for (int c = 0; c < chunks; ++c) {
    for (const std::int32_t t : clip_list_[c]) {
      const Eigen::Vector3i& tri = triangles[t];
      poly = {clip[tri[0]], clip[tri[1]], clip[tri[2]]};
      for (const Eigen::Vector4d& plane : kPlanes) {
        next.clear();
        for (std::size_t i = 0; i < poly.size(); ++i) {
          const Eigen::Vector4d& a = poly[i];
          const Eigen::Vector4d& b = poly[(i + 1) % poly.size()];
          const double da = plane.dot(a), db = plane.dot(b);
          if (da >= 0.0) next.push_back(a);
          if ((da >= 0.0) != (db >= 0.0)) next.emplace_back(a + (da / (da - db)) * (b - a));
        }
        poly.swap(next);
        if (poly.size() < 3) break;
      }
      if (poly.size() < 3) continue;
      bool usable = true;
      for (const Eigen::Vector4d& p : poly) usable = usable && p.w() > 0.0;
      if (!usable) continue;
      const ScreenVertex s0 = toScreen(poly[0]);
      ScreenVertex prev = toScreen(poly[1]);
      for (std::size_t i = 2; i < poly.size(); ++i) {
        const ScreenVertex cur = toScreen(poly[i]);
        Extra e;
        e.v[0] = s0;
        e.v[1] = prev;
        e.v[2] = cur;
        e.source = t;
        int first = 0, last = 0;
        if (bandsOf(s0.y, prev.y, cur.y, first, last)) {
          for (int b = first; b <= last; ++b)
            extra_bins_[b].push_back(static_cast<std::int32_t>(extra_.size()));
          extra_.push_back(e);
        }
        prev = cur;
      }
    }
  }

  // Rasterisation, band by band; within a band triangles come in input order, then the clipped.
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b) {
      const int row0 = b * kBandRows;
      const int row1 = std::min(height, row0 + kBandRows) - 1;
      auto draw = [&](ScreenVertex v0, ScreenVertex v1, ScreenVertex v2, std::int32_t id) {
        std::int64_t area = static_cast<std::int64_t>(v1.x - v0.x) * (v2.y - v0.y) -
                            static_cast<std::int64_t>(v1.y - v0.y) * (v2.x - v0.x);
        if (area == 0) return;
        if (area < 0) {
          std::swap(v1, v2);
          area = -area;
        }
        const std::int64_t min_x = std::min({v0.x, v1.x, v2.x});
        const std::int64_t max_x = std::max({v0.x, v1.x, v2.x});
        const std::int64_t min_y = std::min({v0.y, v1.y, v2.y});
        const std::int64_t max_y = std::max({v0.y, v1.y, v2.y});
        const int x_lo = static_cast<int>(std::max<std::int64_t>(ceilDiv(min_x, kSub), 0));
        const int x_hi = static_cast<int>(std::min<std::int64_t>(floorDiv(max_x, kSub), width - 1));
        const int y_lo = static_cast<int>(std::max<std::int64_t>(ceilDiv(min_y, kSub), row0));
        const int y_hi = static_cast<int>(std::min<std::int64_t>(floorDiv(max_y, kSub), row1));
        if (x_lo > x_hi || y_lo > y_hi) return;

        // Edge a->b: E(p) = (bx - ax)(py - ay) - (by - ay)(px - ax) >= 0 inside. Pixels on a
        // top edge (horizontal, interior below) or a left edge (dy < 0) belong to the
        // triangle; on other edges they do not (E > 0 needed, as E - 1 >= 0).
        const ScreenVertex* a[3] = {&v0, &v1, &v2};
        const ScreenVertex* bv[3] = {&v1, &v2, &v0};
        std::int64_t step_x[3], row_start[3], step_y[3];
        for (int k = 0; k < 3; ++k) {
          const std::int64_t dx = bv[k]->x - a[k]->x, dy = bv[k]->y - a[k]->y;
          const bool top_left = (dy == 0 && dx > 0) || dy < 0;
          step_x[k] = -dy * kSub;
          step_y[k] = dx * kSub;
          row_start[k] = dx * (static_cast<std::int64_t>(y_lo) * kSub - a[k]->y) -
                         dy * (static_cast<std::int64_t>(x_lo) * kSub - a[k]->x) -
                         (top_left ? 0 : 1);
        }
        // 1/w is affine in the pixel coordinates; its plane comes from the exact positions
        // (snapping moves vertices by up to 1/512 px, which at grazing angles would tilt it).
        const double x0 = v0.px, y0 = v0.py;
        const double dx1 = v1.px - v0.px, dy1 = v1.py - v0.py;
        const double dx2 = v2.px - v0.px, dy2 = v2.py - v0.py;
        const double d = dx1 * dy2 - dx2 * dy1;
        if (d == 0.0) return;
        const double d1 = v1.inv_w - v0.inv_w, d2 = v2.inv_w - v0.inv_w;
        const double ga = (d1 * dy2 - d2 * dy1) / d;
        const double gb = (d2 * dx1 - d1 * dx2) / d;
        const double gc = v0.inv_w - ga * x0 - gb * y0;
        // Snapped coverage may reach 1/512 px beyond the exact triangle: keep the plane's
        // extrapolation there within the vertices' range (slivers have steep planes).
        const auto iw_lo = static_cast<float>(std::min({v0.inv_w, v1.inv_w, v2.inv_w}));
        const auto iw_hi = static_cast<float>(std::max({v0.inv_w, v1.inv_w, v2.inv_w}));
        for (int y = y_lo; y <= y_hi; ++y) {
          std::int64_t e0 = row_start[0], e1 = row_start[1], e2 = row_start[2];
          row_start[0] += step_y[0];
          row_start[1] += step_y[1];
          row_start[2] += step_y[2];
          float* depth = out.inv_w.ptr<float>(y);
          std::int32_t* ids = out.triangle.ptr<std::int32_t>(y);
          double iw = ga * x_lo + gb * y + gc;
          for (int x = x_lo; x <= x_hi; ++x) {
            if ((e0 | e1 | e2) >= 0) {
              const float z = std::clamp(static_cast<float>(iw), iw_lo, iw_hi);
              if (z > depth[x]) {
                depth[x] = z;
                ids[x] = id;
              }
            }
            e0 += step_x[0];
            e1 += step_x[1];
            e2 += step_x[2];
            iw += ga;
          }
        }
      };
      for (int c = 0; c < chunks; ++c)
        for (const std::int32_t t : bins_[static_cast<std::size_t>(c) * bands + b]) {
          const Eigen::Vector3i& tri = triangles[t];
          draw(screen_[tri[0]], screen_[tri[1]], screen_[tri[2]], t);
        }
      for (const std::int32_t e : extra_bins_[b])
        draw(extra_[e].v[0], extra_[e].v[1], extra_[e].v[2], extra_[e].source);
    }
  });
}

}  // namespace air
