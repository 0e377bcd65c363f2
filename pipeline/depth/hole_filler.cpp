#include "depth/hole_filler.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "depth/depth_checks.hpp"
#include "geometry/errors.hpp"

namespace air {

const char* toString(DiscontinuityFill f) {
  switch (f) {
    case DiscontinuityFill::Background:
      return "background";
    case DiscontinuityFill::Foreground:
      return "foreground";
    case DiscontinuityFill::LeaveEmpty:
      return "leave_empty";
  }
  return "?";
}

std::string HoleFillerOptions::invalidReason() const {
  if (max_hole_area < 1) return "max_hole_area: must be at least 1";
  if (!(max_hole_radius_px > 0.0)) return "max_hole_radius_px: must be positive";
  if (std::string r = edges.invalidReason(); !r.empty()) return "edges." + r;
  if (min_border_pixels < 1) return "min_border_pixels: must be at least 1";
  if (!(tolerance > 0.0)) return "tolerance: must be positive";
  if (max_iterations < 0) return "max_iterations: must not be negative";
  return {};
}

HoleFiller::HoleFiller(std::shared_ptr<const DepthRays> rays, HoleFillerOptions options)
    : rays_(std::move(rays)), options_(options) {
  if (!rays_) throw InvalidInput("HoleFiller: no depth camera rays");
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("HoleFillerOptions: " + reason);
}

HoleFiller::HoleFiller(const PinholeCamera& camera, HoleFillerOptions options)
    : HoleFiller(std::make_shared<const DepthRays>(camera), options) {}

namespace {

enum class Outcome : std::uint8_t { None, Filled, Empty, Local, Membrane };

constexpr int kMaxLocalRadius = 32;  ///< the largest window fillLocally() grows to
/// fillLocally()'s smallest window in a hole whose border spans two surfaces without a gap: 8
/// pixels each way reaches across the few dropouts between a grazing face's last measurements
/// and the background beside its silhouette.
constexpr int kSpanningMinRadius = 8;
/// How far apart (pixels, each way) two border pixels may lie for borderHasLocalJump() to see
/// them as neighbours across a hole: the few dropouts beside a silhouette, but not so far that a
/// steep single surface (a table 55 degrees from the camera changes ~3 mm a pixel at 1 m) spans
/// the threshold.
constexpr int kJumpReach = 6;

std::vector<std::vector<double>> gaussianTables() {
  std::vector<std::vector<double>> tables(kMaxLocalRadius + 1);
  for (int radius = 1; radius <= kMaxLocalRadius; ++radius) {
    std::vector<double>& g = tables[static_cast<std::size_t>(radius)];
    g.resize(2 * static_cast<std::size_t>(radius * radius) + 1);
    for (std::size_t d2 = 0; d2 < g.size(); ++d2)
      g[d2] = std::exp(-static_cast<double>(d2) / (0.5 * radius * radius));
  }
  return tables;
}

// The measurements a hole at a discontinuity is filled from (those of the side it is filled
// from), over its bounding box grown by the largest window: their count as a summed-area table,
// and the measurements themselves row by row. A pixel's window is then sized with four lookups
// per radius and gathered without visiting the pixels it does not use: on a slope most of a
// window is the other surface or more dropouts.
struct SideSamples {
  struct Sample {
    int index;  // v * image width + u
    float z;
    int u;
    int v;
  };
  int u0 = 0;  // the region in the image: columns u0 .. u0 + width, rows v0 .. v0 + height
  int v0 = 0;
  int width = 0;
  int height = 0;
  std::vector<int> counts;      // (height + 1) x (width + 1): the samples in rows < r, columns < c
  std::vector<Sample> samples;  // row by row, left to right

  int at(int r, int c) const {
    return counts[static_cast<std::size_t>(r) * static_cast<std::size_t>(width + 1) +
                  static_cast<std::size_t>(c)];
  }
  /// The samples in the region's rows [r0, r1) and columns [c0, c1).
  int count(int r0, int r1, int c0, int c1) const {
    return at(r1, c1) - at(r0, c1) - at(r1, c0) + at(r0, c0);
  }
  /// Row r's samples in columns [c0, c1), as [first, last) into `samples`.
  std::pair<int, int> rowRange(int r, int c0, int c1) const {
    const int before = at(r, width);
    return {before + at(r + 1, c0) - at(r, c0), before + at(r + 1, c1) - at(r, c1)};
  }

  /// The measurements of `clean` in [keep_lo, keep_hi] within `radius` of the hole's pixels
  /// pix[0..n) (indices v * width + u).
  void build(const cv::Mat& clean, const int* pix, int n, int radius, float keep_lo,
             float keep_hi) {
    int u_min = clean.cols, u_max = -1, v_min = clean.rows, v_max = -1;
    for (int k = 0; k < n; ++k) {
      const int u = pix[k] % clean.cols;
      const int v = pix[k] / clean.cols;
      u_min = std::min(u_min, u);
      u_max = std::max(u_max, u);
      v_min = std::min(v_min, v);
      v_max = std::max(v_max, v);
    }
    u0 = std::max(0, u_min - radius);
    v0 = std::max(0, v_min - radius);
    width = std::max(0, std::min(clean.cols, u_max + radius + 1) - u0);
    height = std::max(0, std::min(clean.rows, v_max + radius + 1) - v0);
    const std::size_t stride = static_cast<std::size_t>(width) + 1;
    counts.assign(static_cast<std::size_t>(height + 1) * stride, 0);
    samples.clear();
    for (int r = 0; r < height; ++r) {
      const float* z = clean.ptr<float>(v0 + r) + u0;
      const int* above = counts.data() + static_cast<std::size_t>(r) * stride;
      int* here = counts.data() + static_cast<std::size_t>(r + 1) * stride;
      int in_row = 0;
      for (int c = 0; c < width; ++c) {
        const float zc = z[c];
        if (zc > 0.0f && zc >= keep_lo && zc <= keep_hi) {
          samples.push_back({(v0 + r) * clean.cols + u0 + c, zc, u0 + c, v0 + r});
          ++in_row;
        }
        here[c + 1] = above[c + 1] + in_row;
      }
    }
  }
};

// One hole's solve, with buffers reused from hole to hole.
struct HoleSolver {
  const DepthRays& rays;
  const HoleFillerOptions& options;
  const cv::Mat& clean;  // CV_32F input, 0 = no measurement
  const cv::Mat& local;  // CV_32S index of a hole pixel within its hole
  // exp(-d^2 / (r^2 / 2)) against the squared distance d^2, per window radius r (up to
  // kMaxLocalRadius): the local fits weigh the nearer measurements more, so that the fill
  // changes smoothly from pixel to pixel as the windows move. Tabulated once per filler.
  const std::vector<std::vector<double>>& gaussians;

  std::vector<float> sorted;
  std::vector<std::uint8_t> dirichlet;
  std::vector<double> residual;  // of the border pixels against the fitted plane of w
  std::vector<std::array<int, 4>> neighbours;
  std::vector<double> constant;
  std::vector<int> weight;
  std::vector<double> r;
  std::vector<int> colour[2];
  std::vector<SideSamples::Sample> taken;        // a pixel's window, fillLocally()
  cv::Mat jump_max, jump_min, jump_hi, jump_lo;  // borderHasLocalJump()'s scratch
  struct Result {
    Outcome outcome = Outcome::None;
    bool discontinuity = false;
    bool touches_image_border = false;
    // At a discontinuity: the depths of the side filled from, and what a fill must stay beyond
    // (the other side's nearest depth towards it).
    float keep_lo = 0.0f;
    float keep_hi = std::numeric_limits<float>::max();
    float bound_lo = 0.0f;
    float bound_hi = std::numeric_limits<float>::max();
    /// The smallest window fillLocally() fits (radius): 2, or wider for a hole whose border
    /// spans two surfaces without a gap of its own (`spans_surfaces` in classify()), so that a
    /// pixel beside the far surface sees the near one it belongs to.
    int min_radius = 2;
  };

  // A hole at an occlusion edge, pixel by pixel: the plane of w fitted to the measurements
  // around the pixel on the side at_discontinuity names (the hole's border split at its depth
  // gap), the window growing until it holds enough of them, nearer ones weighing more. A
  // slope's dropouts are thus filled from the slope's own surviving pixels around each one, and
  // a shadow beside an object from the background around it. Inside the window the same split
  // is made again, for a third surface the hole's border did not show. `side`: that side's
  // measurements around the hole.
  bool fillLocally(int p, int max_radius, const Result& hole, const SideSamples& side,
                   cv::Mat& depth_out, cv::Mat& filled_out) {
    const int width = clean.cols;
    float* out = depth_out.ptr<float>();
    std::uint8_t* filled = filled_out.ptr<std::uint8_t>();
    const bool foreground = options.at_discontinuity == DiscontinuityFill::Foreground;
    constexpr int kEnough = 8;  // samples on the chosen side: a plane and some averaging
    const int u = p % width;
    const int v = p / width;
    const int su = u - side.u0;  // the pixel in the region
    const int sv = v - side.v0;
    // From radius 2: a plane through fewer rings is all but extrapolated.
    for (int radius = std::min(hole.min_radius, max_radius); radius <= max_radius; ++radius) {
      const int r0 = std::max(0, sv - radius);
      const int r1 = std::min(side.height, sv + radius + 1);
      const int c0 = std::max(0, su - radius);
      const int c1 = std::min(side.width, su + radius + 1);
      const int in_window = side.count(r0, r1, c0, c1);
      if (in_window < kEnough) continue;
      taken.resize(static_cast<std::size_t>(in_window));
      SideSamples::Sample* into = taken.data();
      for (int row = r0; row < r1; ++row) {
        const std::pair<int, int> range = side.rowRange(row, c0, c1);
        for (int k = range.first; k < range.second; ++k)
          *into++ = side.samples[static_cast<std::size_t>(k)];
      }
      // The chosen side: below the first separating gap, or above the last (looking for one
      // only when the window's depth range could hold a gap at all).
      float lo = taken.front().z;
      float hi = lo;
      for (const SideSamples::Sample& sample : taken) {
        lo = std::min(lo, sample.z);
        hi = std::max(hi, sample.z);
      }
      float bound_lo = hole.bound_lo;
      float bound_hi = hole.bound_hi;
      if (options.edges.separates(lo, hi)) {
        sorted.resize(taken.size());
        for (std::size_t i = 0; i < taken.size(); ++i) sorted[i] = taken[i].z;
        float below = 0.0f;
        float above = 0.0f;
        if (options.edges.findGap(sorted.data(), sorted.size(), lo, hi, foreground, below, above)) {
          if (foreground) {
            hi = below;
            bound_hi = above;
          } else {
            lo = above;
            bound_lo = below;
          }
        }
      }
      // Weighted least squares of w = w0 + a (x - xp) + b (y - yp), about the pixel itself
      // (well conditioned, and w0 is the answer).
      const auto i = static_cast<std::size_t>(p);
      const auto xp = static_cast<double>(rays.x(i));
      const auto yp = static_cast<double>(rays.y(i));
      double s0 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, sw = 0, sxw = 0, syw = 0;
      int used = 0;
      const std::vector<double>& gauss = gaussians[static_cast<std::size_t>(radius)];
      for (const SideSamples::Sample& s : taken) {
        if (s.z < lo || s.z > hi) continue;
        ++used;
        const auto qi = static_cast<std::size_t>(s.index);
        const int du = s.u - u;
        const int dv = s.v - v;
        const int d2 = du * du + dv * dv;  // at most 2 kMaxLocalRadius^2
        const double g = gauss[static_cast<std::size_t>(d2)];
        const double x = static_cast<double>(rays.x(qi)) - xp;
        const double y = static_cast<double>(rays.y(qi)) - yp;
        const double w = 1.0 / static_cast<double>(s.z);
        s0 += g;
        sx += g * x;
        sy += g * y;
        sxx += g * x * x;
        sxy += g * x * y;
        syy += g * y * y;
        sw += g * w;
        sxw += g * x * w;
        syw += g * y * w;
      }
      if (used < kEnough && radius < max_radius) continue;
      if (used < 3) return false;
      // A tiny ridge on the slopes: samples on one line leave the slope across it open, and
      // flat is the least surprising guess there.
      const double ridge = 1e-9 * s0;
      const double mxx = sxx + ridge;
      const double myy = syy + ridge;
      // w0 of the 3x3 normal equations by Cramer's rule (the slopes are not needed).
      const double det =
          s0 * (mxx * myy - sxy * sxy) - sx * (sx * myy - sxy * sy) + sy * (sx * sxy - mxx * sy);
      const double det0 = sw * (mxx * myy - sxy * sxy) - sx * (sxw * myy - sxy * syw) +
                          sy * (sxw * sxy - mxx * syw);
      const double w = det > 1e-30 ? det0 / det : sw / s0;
      if (!(w > 1e-3)) return false;
      const auto zf = static_cast<float>(1.0 / w);
      if (!(zf > bound_lo && zf < bound_hi)) return false;
      out[p] = zf;
      filled[p] = 1;
      return true;
    }
    return false;
  }

  /// The window radius fillLocally() may grow to for a hole whose farthest pixel is max_dist
  /// from a measurement.
  static int localRadius(double max_dist) {
    return std::min(kMaxLocalRadius, static_cast<int>(std::ceil(2.0 * max_dist)) + 2);
  }

  static void uniqueBorder(std::vector<int>& border) {
    std::sort(border.begin(), border.end());
    border.erase(std::unique(border.begin(), border.end()), border.end());
  }

  // Whether two of the border's pixels within kJumpReach of each other lie on two surfaces
  // (separates() as if kJumpReach apart: 24% of the nearer depth): the border's local depth
  // range, by a min and a max filter over its bounding box. A single surface keeps its local
  // range within that, even 85 degrees from the camera (a plane at 7.7 m changing 12 cm a
  // pixel: 19%); a silhouette 0.5 m before its background at 1.5 m (30%) does not.
  bool borderHasLocalJump(const std::vector<int>& border) {
    const int width = clean.cols;
    const float* z = clean.ptr<float>();
    int u0 = width, v0 = clean.rows, u1 = -1, v1 = -1;
    for (int q : border) {
      u0 = std::min(u0, q % width);
      u1 = std::max(u1, q % width);
      v0 = std::min(v0, q / width);
      v1 = std::max(v1, q / width);
    }
    if (u1 < u0) return false;
    const cv::Size size(u1 - u0 + 1, v1 - v0 + 1);
    jump_max.create(size, CV_32FC1);
    jump_max.setTo(cv::Scalar(0.0));
    jump_min.create(size, CV_32FC1);
    constexpr auto kFar = static_cast<double>(std::numeric_limits<float>::max());
    jump_min.setTo(cv::Scalar(kFar));
    for (int q : border) {
      const float zq = z[static_cast<std::size_t>(q)];
      jump_max.at<float>(q / width - v0, q % width - u0) = zq;
      jump_min.at<float>(q / width - v0, q % width - u0) = zq;
    }
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * kJumpReach + 1, 2 * kJumpReach + 1));
    cv::dilate(jump_max, jump_hi, kernel);
    cv::erode(jump_min, jump_lo, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
              cv::Scalar(kFar));
    for (int q : border) {
      const int row = q / width - v0, col = q % width - u0;
      if (options.edges.separates(jump_lo.at<float>(row, col), jump_hi.at<float>(row, col),
                                  kJumpReach))
        return true;
    }
    return false;
  }

  // What becomes of the hole of pixels pix[0..n) (indices v * width + u): Empty (too little
  // border), Local (two surfaces on its border: fillLocally(), pixel by pixel) or Membrane
  // (membrane()). Its border into `border` (the measured 4-neighbours of its pixels, each
  // possibly more than once).
  Result classify(const int* pix, int n, std::vector<int>& border) {
    Result result;
    const int width = clean.cols;
    const int height = clean.rows;
    const float* z = clean.ptr<float>();

    border.clear();
    bool touches_image_border = false;
    for (int k = 0; k < n; ++k) {
      const int p = pix[k];
      const int u = p % width;
      const int v = p / width;
      auto consider = [&](int uu, int vv) {
        if (uu < 0 || vv < 0 || uu >= width || vv >= height) {
          touches_image_border = true;
          return;
        }
        const int q = vv * width + uu;
        if (z[q] > 0.0f) border.push_back(q);
      };
      consider(u - 1, v);
      consider(u + 1, v);
      consider(u, v - 1);
      consider(u, v + 1);
    }
    // A border pixel is met once from each of its neighbours in the hole (up to 4). The depth
    // gap is the same with the repeats; only the count below and membrane() need each once.
    if (border.size() < 4 * static_cast<std::size_t>(options.min_border_pixels))
      uniqueBorder(border);
    if (static_cast<int>(border.size()) < options.min_border_pixels) {
      result.outcome = Outcome::Empty;
      return result;
    }

    // Two surfaces on the border: a gap in its sorted depths that separates them. The side
    // filled from: the border below the first gap (foreground) or above the last.
    sorted.resize(border.size());
    float lo = std::numeric_limits<float>::max();
    float hi = 0.0f;
    for (std::size_t b = 0; b < border.size(); ++b) {
      sorted[b] = z[static_cast<std::size_t>(border[b])];
      lo = std::min(lo, sorted[b]);
      hi = std::max(hi, sorted[b]);
    }
    float below = 0.0f;
    float above = 0.0f;
    const bool background = options.at_discontinuity == DiscontinuityFill::Background;
    if (options.edges.findGap(sorted.data(), sorted.size(), lo, hi, !background, below, above)) {
      result.discontinuity = true;
      if (options.at_discontinuity == DiscontinuityFill::Foreground) {
        result.keep_hi = below;
        result.bound_hi = above;
      }
      if (background) {
        result.keep_lo = above;
        result.bound_lo = below;
      }
    }
    // No gap in the whole border, yet its depths span more than one surface could at a single
    // pixel step: a large hole along a silhouette whose near surface recedes towards the far one
    // (a time-of-flight camera's grazing face, its dropouts joined along the whole face), so
    // that the face's own depths fill the gap between its near end and the background. The
    // membrane would bridge face and background there (a ramp 0.1-0.26 m off beside the tilted
    // box's silhouette); pixel by pixel each window splits at its own gap instead, and a window
    // on one surface alone is the plane of that surface.
    const bool spans_surfaces = !result.discontinuity && options.edges.separates(lo, hi) &&
                                options.at_discontinuity != DiscontinuityFill::LeaveEmpty &&
                                borderHasLocalJump(border);
    if (spans_surfaces) {
      result.discontinuity = true;  // counted in holes_at_discontinuity; no bounds to keep
      result.outcome = Outcome::Local;
      result.min_radius = kSpanningMinRadius;
      return result;
    }
    if (result.discontinuity) {
      if (options.at_discontinuity == DiscontinuityFill::LeaveEmpty) {
        result.outcome = Outcome::Empty;
        return result;
      }
      result.outcome = Outcome::Local;  // pixel by pixel, see fillLocally()
      return result;
    }
    result.outcome = Outcome::Membrane;
    result.touches_image_border = touches_image_border;
    return result;
  }

  // Fills a hole of one surface (classify() said Membrane; `border` is what it gathered) into
  // depth_out / filled_out: Filled, or Empty when no pixel could be.
  Outcome membrane(const int* pix, int n, double max_dist, std::vector<int>& border,
                   bool touches_image_border, cv::Mat& depth_out, cv::Mat& filled_out) {
    uniqueBorder(border);  // sorted: looked up below
    const int width = clean.cols;
    const int height = clean.rows;
    const float* z = clean.ptr<float>();
    const int* loc = local.ptr<int>();
    // The plane of w = 1/z over the border pixels kept: w = a x + b y + c.
    dirichlet.assign(border.size(), 0);
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    int kept = 0;
    double z_max = 0.0;
    for (std::size_t b = 0; b < border.size(); ++b) {
      const float zb = z[static_cast<std::size_t>(border[b])];
      dirichlet[b] = 1;
      ++kept;
      z_max = std::max(z_max, static_cast<double>(zb));
      const auto i = static_cast<std::size_t>(border[b]);
      const Eigen::Vector3d row(static_cast<double>(rays.x(i)), static_cast<double>(rays.y(i)),
                                1.0);
      normal += row * row.transpose();
      rhs += row / static_cast<double>(zb);
    }
    if (kept < options.min_border_pixels) return Outcome::Empty;
    // A tiny ridge on the slopes: a border on one line (a hole along the image border) leaves
    // the slope across it undetermined, and flat is the least surprising guess.
    const double ridge = 1e-9 * kept;
    normal(0, 0) += ridge;
    normal(1, 1) += ridge;
    const Eigen::Vector3d plane = normal.ldlt().solve(rhs);
    auto planeAt = [&](std::size_t i) {
      return plane(0) * static_cast<double>(rays.x(i)) + plane(1) * static_cast<double>(rays.y(i)) +
             plane(2);
    };
    residual.assign(border.size(), 0.0);
    for (std::size_t b = 0; b < border.size(); ++b)
      if (dirichlet[b]) {
        const auto i = static_cast<std::size_t>(border[b]);
        residual[b] = 1.0 / static_cast<double>(z[i]) - planeAt(i);
      }

    // The membrane of the residuals: each hole pixel the mean of its 4 neighbours, kept border
    // pixels fixed, other neighbours (the other surface, outside the image) free edges.
    // A missing neighbour reads slot n of r, which stays 0 (no branch in the sweeps).
    neighbours.assign(static_cast<std::size_t>(n), {n, n, n, n});
    constant.assign(static_cast<std::size_t>(n), 0.0);
    weight.assign(static_cast<std::size_t>(n), 0);
    colour[0].clear();
    colour[1].clear();
    bool free_edges = touches_image_border;
    for (int k = 0; k < n; ++k) {
      const int p = pix[k];
      const int u = p % width;
      const int v = p / width;
      int slot = 0;
      auto link = [&](int uu, int vv) {
        if (uu < 0 || vv < 0 || uu >= width || vv >= height) return;
        const int q = vv * width + uu;
        if (z[q] <= 0.0f) {  // unmeasured: 4-connected, so part of this hole
          neighbours[static_cast<std::size_t>(k)][static_cast<std::size_t>(slot++)] = loc[q];
          ++weight[static_cast<std::size_t>(k)];
          return;
        }
        const auto it = std::lower_bound(border.begin(), border.end(), q);
        const auto b = static_cast<std::size_t>(it - border.begin());
        if (dirichlet[b]) {
          constant[static_cast<std::size_t>(k)] += residual[b];
          ++weight[static_cast<std::size_t>(k)];
        } else {
          free_edges = true;
        }
      };
      link(u - 1, v);
      link(u + 1, v);
      link(u, v - 1);
      link(u, v + 1);
      colour[(u + v) & 1].push_back(k);
    }
    // Over-relaxation for a strip as wide as the hole (twice that with free edges): the slowest
    // mode of the Jacobi iteration there has spectral radius cos(pi / W).
    const double strip = (free_edges ? 4.0 : 2.0) * std::max(1.0, max_dist) + 1.0;
    const double omega = 2.0 / (1.0 + std::sin(3.14159265358979323846 / strip));
    const double tolerance_w = options.tolerance / (z_max * z_max);
    r.assign(static_cast<std::size_t>(n) + 1, 0.0);
    for (int it = 0; it < options.max_iterations; ++it) {
      double largest = 0.0;
      for (const std::vector<int>& list : colour)
        for (int k : list) {
          const auto ks = static_cast<std::size_t>(k);
          if (weight[ks] == 0) continue;
          double s = constant[ks];
          for (int j : neighbours[ks]) s += r[static_cast<std::size_t>(j)];
          const double step = omega * (s / weight[ks] - r[ks]);
          r[ks] += step;
          largest = std::max(largest, std::abs(step));
        }
      if (largest < tolerance_w) break;
    }

    float* out = depth_out.ptr<float>();
    std::uint8_t* filled = filled_out.ptr<std::uint8_t>();
    int written = 0;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(pix[k]);
      const double w = planeAt(i) + r[static_cast<std::size_t>(k)];
      if (!(w > 1e-3)) continue;  // behind the camera or beyond 1 km: the plane is useless here
      out[i] = static_cast<float>(1.0 / w);
      filled[i] = 1;
      ++written;
    }
    return written > 0 ? Outcome::Filled : Outcome::Empty;
  }
};

}  // namespace

HoleFillResult HoleFiller::fill(const cv::Mat& depth) {
  HoleFillResult result;
  fill(depth, result);
  return result;
}

void HoleFiller::fill(const cv::Mat& depth, HoleFillResult& result) {
  depth_detail::requireDepthImage(depth, "hole filler input", rays_->camera().size());
  const int width = depth.cols;
  const int height = depth.rows;
  result.holes = result.holes_filled = result.holes_too_large = 0;
  result.holes_at_discontinuity = result.pixels_filled = 0;
  cv::Mat& clean = clean_;
  cv::Mat& invalid = invalid_;
  clean.create(depth.size(), CV_32FC1);
  invalid.create(depth.size(), CV_8UC1);
  result.depth.create(depth.size(), CV_32FC1);
  result.filled.create(depth.size(), CV_8UC1);
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    const int cols = width;  // a local: the stores below could alias a capture
    for (int v = rows.start; v < rows.end; ++v) {
      const float* in = depth.ptr<float>(v);
      float* c = clean.ptr<float>(v);
      float* o = result.depth.ptr<float>(v);
      std::uint8_t* m = invalid.ptr<std::uint8_t>(v);
      std::uint8_t* f = result.filled.ptr<std::uint8_t>(v);
      // 0/1 masks as integers, no branches (bools would be turned back into branches, and the
      // loop would not vectorise).
      for (int u = 0; u < cols; ++u) {
        const float z = in[u];
        const std::uint32_t ok =
            static_cast<std::uint32_t>(z > 0.0f) & static_cast<std::uint32_t>(z < 1e30f);
        const float kept = ok ? z : 0.0f;  // depth_detail::measured(), spelled out
        c[u] = kept;
        o[u] = kept;
        m[u] = static_cast<std::uint8_t>((ok - 1u) & 255u);  // 255 where not measured
      }
      std::fill(f, f + cols, std::uint8_t{0});
    }
  });

  std::vector<int>& hole_of_run = hole_of_run_;
  std::vector<int> area;                // per hole
  std::vector<std::uint8_t> at_border;  // per hole: touches the image border
  auto label = [&] {
    // The holes: runs of unmeasured pixels per row, joined with the overlapping runs of the row
    // above (4-connectivity) by union-find. Holes are few and small next to the image, so this
    // touches far less memory than labelling every pixel.
    runs_.clear();
    std::vector<int>& row_start = row_start_;
    row_start.assign(static_cast<std::size_t>(height) + 1, 0);
    for (int v = 0; v < height; ++v) {
      row_start[static_cast<std::size_t>(v)] = static_cast<int>(runs_.size());
      const std::uint8_t* m = invalid.ptr<std::uint8_t>(v);
      for (int u = 0; u < width;) {
        if (!m[u]) {
          ++u;
          continue;
        }
        const int u0 = u;
        while (u < width && m[u]) ++u;
        runs_.push_back({v, u0, u, static_cast<int>(runs_.size())});
      }
    }
    row_start[static_cast<std::size_t>(height)] = static_cast<int>(runs_.size());
    auto root = [&](int i) {
      while (runs_[static_cast<std::size_t>(i)].parent != i) {
        Run& r = runs_[static_cast<std::size_t>(i)];
        r.parent = runs_[static_cast<std::size_t>(r.parent)].parent;  // path halving
        i = r.parent;
      }
      return i;
    };
    for (int v = 1; v < height; ++v) {
      int above = row_start[static_cast<std::size_t>(v) - 1];
      const int above_end = row_start[static_cast<std::size_t>(v)];
      for (int i = row_start[static_cast<std::size_t>(v)];
           i < row_start[static_cast<std::size_t>(v) + 1]; ++i) {
        const Run& run = runs_[static_cast<std::size_t>(i)];
        while (above < above_end && runs_[static_cast<std::size_t>(above)].u1 <= run.u0) ++above;
        for (int j = above; j < above_end && runs_[static_cast<std::size_t>(j)].u0 < run.u1; ++j) {
          const int ri = root(i);
          const int rj = root(j);
          if (ri != rj) runs_[static_cast<std::size_t>(std::max(ri, rj))].parent = std::min(ri, rj);
        }
      }
    }
    // Holes numbered by their first run (scan order), with area and whether they touch the image
    // border.
    hole_of_run.resize(runs_.size());
    for (std::size_t i = 0; i < runs_.size(); ++i) {
      const int r = root(static_cast<int>(i));
      int hole;
      if (r == static_cast<int>(i)) {
        hole = static_cast<int>(area.size());
        area.push_back(0);
        at_border.push_back(0);
      } else {
        hole = hole_of_run[static_cast<std::size_t>(r)];
      }
      hole_of_run[i] = hole;
      const Run& run = runs_[i];
      area[static_cast<std::size_t>(hole)] += run.u1 - run.u0;
      if (run.u0 == 0 || run.u1 == width || run.v == 0 || run.v == height - 1)
        at_border[static_cast<std::size_t>(hole)] = 1;
    }
  };
  // The distance of each unmeasured pixel to the nearest measurement (the holes' radii), beside
  // the labelling: both only read `invalid`, and OpenCV's transform is one sequential pass.
  cv::Mat& distance = distance_;
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& tasks) {
    for (int t = tasks.start; t < tasks.end; ++t) {
      if (t == 0) {
        cv::distanceTransform(invalid, distance, cv::DIST_L2, cv::DIST_MASK_3);
      } else {
        label();
      }
    }
  });
  const int count = static_cast<int>(area.size());
  result.holes = count;
  if (count == 0) return;

  // Candidates by area and by the image border, then their pixels bucketed by hole.
  std::vector<int> start(static_cast<std::size_t>(count) + 1, 0);
  std::vector<std::uint8_t> candidate(static_cast<std::size_t>(count), 0);
  bool any = false;
  for (int l = 0; l < count; ++l) {
    const auto ls = static_cast<std::size_t>(l);
    if (area[ls] > options_.max_hole_area) {
      ++result.holes_too_large;
    } else if (!at_border[ls] || options_.fill_at_image_border) {
      candidate[ls] = 1;
      any = true;
    }
    start[ls + 1] = start[ls] + (candidate[ls] ? area[ls] : 0);
  }
  if (!any) return;
  std::vector<int> pixels(static_cast<std::size_t>(start.back()));
  std::vector<int> next(start.begin(), start.end() - 1);
  std::vector<float> max_dist(static_cast<std::size_t>(count), 0.0f);
  // Only hole pixels' entries are written and read.
  cv::Mat& local = local_;
  local.create(depth.size(), CV_32SC1);
  for (std::size_t i = 0; i < runs_.size(); ++i) {
    const auto l = static_cast<std::size_t>(hole_of_run[i]);
    if (!candidate[l]) continue;
    const Run& run = runs_[i];
    const float* dist = distance.ptr<float>(run.v);
    int* loc = local.ptr<int>(run.v);
    for (int u = run.u0; u < run.u1; ++u) {
      const int slot = next[l]++;
      pixels[static_cast<std::size_t>(slot)] = run.v * width + u;
      loc[u] = slot - start[l];
      max_dist[l] = std::max(max_dist[l], dist[u]);
    }
  }
  std::vector<int> accepted;
  for (int l = 0; l < count; ++l) {
    const auto ls = static_cast<std::size_t>(l);
    if (!candidate[ls]) continue;
    if (static_cast<double>(max_dist[ls]) > options_.max_hole_radius_px) {
      ++result.holes_too_large;
    } else {
      accepted.push_back(l);
    }
  }

  static const std::vector<std::vector<double>> gaussians = gaussianTables();
  auto holePixels = [&](std::size_t a) {
    return pixels.data() + start[static_cast<std::size_t>(accepted[a])];
  };
  auto holeSize = [&](std::size_t a) {
    const auto ls = static_cast<std::size_t>(accepted[a]);
    return start[ls + 1] - start[ls];
  };
  auto holeDistance = [&](std::size_t a) {
    return static_cast<double>(max_dist[static_cast<std::size_t>(accepted[a])]);
  };
  // Holes are independent (each writes its own pixels, reads only measured ones), so they are
  // solved in parallel, and the image is the same whatever the split. First what becomes of
  // each: one surface on its border or two.
  std::vector<HoleSolver::Result> outcomes(accepted.size());
  std::vector<std::vector<int>>& borders = borders_;
  if (borders.size() < accepted.size()) borders.resize(accepted.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(accepted.size())), [&](const cv::Range& range) {
    HoleSolver solver{*rays_, options_, clean, local, gaussians, {}, {}, {}, {},
                      {},     {},       {},    {},    {},        {}, {}, {}, {}};
    for (int a = range.start; a < range.end; ++a) {
      const auto as = static_cast<std::size_t>(a);
      outcomes[as] = solver.classify(holePixels(as), holeSize(as), borders[as]);
    }
  });
  // Then the work, in one pool so that a large membrane (a slope's dropouts joined into one
  // region of one surface) runs beside the rest instead of after it: the membranes, largest
  // first, then the pixels of the holes at a discontinuity, in runs of kRun, each filled from a
  // plane fitted around it (fillLocally(), from that hole's side of it: `sides`).
  std::vector<int> membranes;
  std::vector<SideSamples> sides(accepted.size());
  std::vector<int> local_holes;
  struct LocalRun {
    int hole;   // index into accepted / outcomes / sides
    int first;  // its pixels first .. first + count
    int count;
  };
  constexpr int kRun = 64;
  std::vector<LocalRun> local_runs;
  for (std::size_t a = 0; a < accepted.size(); ++a) {
    if (outcomes[a].outcome == Outcome::Membrane) membranes.push_back(static_cast<int>(a));
    if (outcomes[a].outcome != Outcome::Local) continue;
    local_holes.push_back(static_cast<int>(a));
    for (int k = 0; k < holeSize(a); k += kRun)
      local_runs.push_back({static_cast<int>(a), k, std::min(kRun, holeSize(a) - k)});
  }
  std::sort(membranes.begin(), membranes.end(), [&](int x, int y) {
    const int nx = holeSize(static_cast<std::size_t>(x));
    const int ny = holeSize(static_cast<std::size_t>(y));
    return nx != ny ? nx > ny : x < y;
  });
  cv::parallel_for_(
      cv::Range(0, static_cast<int>(local_holes.size())), [&](const cv::Range& range) {
        for (int h = range.start; h < range.end; ++h) {
          const auto a = static_cast<std::size_t>(local_holes[static_cast<std::size_t>(h)]);
          sides[a].build(clean, holePixels(a), holeSize(a),
                         HoleSolver::localRadius(holeDistance(a)), outcomes[a].keep_lo,
                         outcomes[a].keep_hi);
        }
      });
  const int tasks = static_cast<int>(membranes.size() + local_runs.size());
  cv::parallel_for_(cv::Range(0, tasks), [&](const cv::Range& range) {
    HoleSolver solver{*rays_, options_, clean, local, gaussians, {}, {}, {}, {},
                      {},     {},       {},    {},    {},        {}, {}, {}, {}};
    for (int t = range.start; t < range.end; ++t) {
      const auto ts = static_cast<std::size_t>(t);
      if (ts < membranes.size()) {
        const auto a = static_cast<std::size_t>(membranes[ts]);
        outcomes[a].outcome =
            solver.membrane(holePixels(a), holeSize(a), holeDistance(a), borders[a],
                            outcomes[a].touches_image_border, result.depth, result.filled);
        continue;
      }
      const LocalRun& run = local_runs[ts - membranes.size()];
      const auto a = static_cast<std::size_t>(run.hole);
      const int radius = HoleSolver::localRadius(holeDistance(a));
      const int* pix = holePixels(a) + run.first;
      for (int k = 0; k < run.count; ++k)
        solver.fillLocally(pix[k], radius, outcomes[a], sides[a], result.depth, result.filled);
    }
  });
  const std::uint8_t* filled = result.filled.ptr<std::uint8_t>();
  for (std::size_t a = 0; a < accepted.size(); ++a) {
    HoleSolver::Result& o = outcomes[a];
    if (o.outcome == Outcome::Local) {
      const auto ls = static_cast<std::size_t>(accepted[a]);
      o.outcome = Outcome::Empty;
      for (int k = start[ls]; k < start[ls + 1]; ++k)
        if (filled[pixels[static_cast<std::size_t>(k)]]) {
          o.outcome = Outcome::Filled;
          break;
        }
    }
    result.holes_filled += o.outcome == Outcome::Filled;
    result.holes_at_discontinuity += o.discontinuity;
  }
  result.pixels_filled = cv::countNonZero(result.filled);
}

}  // namespace air
