#include "sim/depth_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "sim/world.hpp"

namespace air::sim {

namespace {

DepthSensorModel withNoiseScale(DepthSensorModel m, double s) {
  m.axial_a *= s;
  m.axial_b *= s;
  m.axial_c *= s;
  m.axial_grazing_c *= s;
  m.lateral_px *= s;
  m.lateral_grazing *= s;
  m.dropout_base = std::min(1.0, m.dropout_base * s);
  m.flying_probability = std::min(1.0, m.flying_probability * s);
  m.edge_invalid_probability = std::min(1.0 - m.flying_probability, m.edge_invalid_probability * s);
  return m;
}

// Draw indices of NoiseStream, one per use, so the uses stay independent.
enum Draw : unsigned {
  kAxial = 0,
  kDropout = 1,
  kEdge = 3,
  kMix = 4,
  kJitter = 5,
  kCorrelated = 6,
  kInfrared = 9,
  // The unit's draws (NoiseStream of kUnitFrame).
  kPixelOffset = 7,
  kWigglingPhase = 8,
};

// Multipath: z̄ of DepthErrors is taken in inverse depth, 1 / mean(1 / z), over pairs of
// neighbours placed symmetrically about the pixel, both on its own surface (within kSurfaceGate
// of its depth; others belong to another object). 1 / z is linear across the image on a plane,
// so any plane, however steep, gets z̄ = z exactly and no bias, a convex surface none either
// (z̄ > z), and only a concave one a positive bias. It is computed on a grid of every
// kMultipathStride-th pixel and interpolated (in inverse depth too), and each pixel's own depth is
// compared with it.
constexpr int kMultipathStride = 4;
constexpr float kSurfaceGate = 0.2f;

// The multipath bias per pixel (metres) from the clean depths `z` (0 = none); empty when it is
// zero everywhere.
std::vector<float> multipathField(const std::vector<float>& z, int width, int height,
                                  const DepthSensorModel& m) {
  const int s = kMultipathStride;
  const int gw = (width + s - 1) / s;
  const int gh = (height + s - 1) / s;
  const int half = s / 2;
  const auto index = [](int w, int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
  };
  // Grid point (gx, gy) samples pixel (gx s + s/2, gy s + s/2).
  std::vector<float> gz(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh), 0.0f);
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx)
      gz[index(gw, gx, gy)] =
          z[index(width, std::min(width - 1, gx * s + half), std::min(height - 1, gy * s + half))];
  // Mean inverse depth of the window at each grid point, over symmetric pairs on its own surface
  // (0 = too few pairs).
  const int r = std::max(1, m.errors.multipath_window_px / (2 * s));
  const int pairs = ((2 * r + 1) * (2 * r + 1) - 1) / 2;
  const auto onSurface = [&](int x, int y, float zc) {
    if (x < 0 || y < 0 || x >= gw || y >= gh) return false;
    const float zn = gz[index(gw, x, y)];
    return zn > 0.0f && std::abs(zn - zc) < kSurfaceGate;
  };
  std::vector<float> inverse_mean(gz.size(), 0.0f);
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const float zc = gz[index(gw, gx, gy)];
      if (zc <= 0.0f) continue;
      double sum = 0.0;
      int count = 0;
      for (int dy = 0; dy <= r; ++dy)
        for (int dx = dy == 0 ? 1 : -r; dx <= r; ++dx) {
          if (!onSurface(gx + dx, gy + dy, zc) || !onSurface(gx - dx, gy - dy, zc)) continue;
          sum += 1.0 / static_cast<double>(gz[index(gw, gx + dx, gy + dy)]) +
                 1.0 / static_cast<double>(gz[index(gw, gx - dx, gy - dy)]);
          ++count;
        }
      if (4 * count >= pairs)
        inverse_mean[index(gw, gx, gy)] = static_cast<float>(sum / (2.0 * count));
    }
  // Each pixel: 1 / z̄ bilinear between the four grid points around it on its own surface.
  std::vector<float> out(z.size(), 0.0f);
  bool any = false;
  for (int v = 0; v < height; ++v) {
    const float fy = std::clamp(static_cast<float>(v - half) / static_cast<float>(s), 0.0f,
                                static_cast<float>(gh - 1));
    const int y0 = std::min(static_cast<int>(fy), gh - 1);
    const int y1 = std::min(y0 + 1, gh - 1);
    const float wy = fy - static_cast<float>(y0);
    for (int u = 0; u < width; ++u) {
      const float zp = z[index(width, u, v)];
      if (zp <= 0.0f) continue;
      const float fx = std::clamp(static_cast<float>(u - half) / static_cast<float>(s), 0.0f,
                                  static_cast<float>(gw - 1));
      const int x0 = std::min(static_cast<int>(fx), gw - 1);
      const int x1 = std::min(x0 + 1, gw - 1);
      const float wx = fx - static_cast<float>(x0);
      double sum = 0.0, weight = 0.0;
      const auto add = [&](int x, int y, float w) {
        const float im = inverse_mean[index(gw, x, y)];
        if (im > 0.0f && onSurface(x, y, zp)) {
          sum += static_cast<double>(w) * static_cast<double>(im);
          weight += static_cast<double>(w);
        }
      };
      add(x0, y0, (1.0f - wx) * (1.0f - wy));
      add(x1, y0, wx * (1.0f - wy));
      add(x0, y1, (1.0f - wx) * wy);
      add(x1, y1, wx * wy);
      if (weight < 1e-6) continue;
      const double b = m.multipathBias(static_cast<double>(zp) - weight / sum);
      out[index(width, u, v)] = static_cast<float>(b);
      any = any || b > 0.0;
    }
  }
  if (!any) return {};
  return out;
}

constexpr std::size_t kChunk = 4096;
constexpr int kBandRows = 8;

// Per-thread scratch buffers reused from chunk to chunk (see color_renderer.cpp).
struct Scratch {
  std::vector<std::uint32_t> pixels;
  std::vector<Ray> rays;
  std::vector<Hit> hits;
  std::vector<Ray> shadow_rays;
  std::vector<std::uint32_t> shadow_of;
  std::vector<std::uint8_t> blocked;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

}  // namespace

DepthCorrection DepthRenderer::trueRangeBias() const {
  DepthCorrection c;
  if (!model_.timeOfFlight() || model_.errors.wiggling_mm <= 0.0) return c;
  // A sin(theta + phi) = A cos(phi) sin(theta) + A sin(phi) cos(theta).
  c.period_m = model_.errors.wiggling_period_m;
  c.harmonics_mm = {model_.errors.wiggling_mm * std::cos(wiggling_phase_),
                    model_.errors.wiggling_mm * std::sin(wiggling_phase_)};
  c.z_min = 0.3;
  c.z_max = 10.0;
  return c;
}

DepthRenderer::DepthRenderer(const DepthSensorModel& model, const PinholeCamera& camera,
                             double noise_scale, const NoiseStream& unit)
    : model_(model), scaled_(withNoiseScale(model, std::max(0.0, noise_scale))), rays_(camera) {
  // The unit's own draws: the same in every frame of this camera.
  wiggling_phase_ = 2.0 * 3.14159265358979323846 * unit.uniform(0, kWigglingPhase);
  if (model_.timeOfFlight() && model_.errors.pixel_offset_mm > 0.0) {
    const std::size_t pixels =
        static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
    pixel_offsets_.resize(pixels);
    const float sigma = static_cast<float>(1e-3 * model_.errors.pixel_offset_mm);
    for (std::size_t i = 0; i < pixels; ++i)
      pixel_offsets_[i] = sigma * unit.gaussian(i, kPixelOffset);
  }
  const std::size_t n = kCosBins + 1;
  cos_factor_.resize(n);
  grazing_ratio2_.resize(n);
  angle_dropout_.resize(n);
  // As the model clamps θ in axialSigma.
  const double max_incidence =
      std::min(0.5 * 3.14159265358979323846 - 1e-3, scaled_.axial_max_incidence);
  for (std::size_t k = 0; k < n; ++k) {
    const double c = static_cast<double>(k) / kCosBins;
    const double theta = std::min(std::acos(c), max_incidence);
    cos_factor_[k] = static_cast<float>(
        scaled_.axial_cos_falloff ? 1.0 / std::sqrt(std::max(std::cos(theta), 0.1)) : 1.0);
    const double r = theta / (0.5 * 3.14159265358979323846 - theta);
    grazing_ratio2_[k] = static_cast<float>(r * r);
    angle_dropout_[k] = static_cast<float>(scaled_.dropoutProbability(std::acos(c)));
  }
}

float DepthRenderer::angular(const std::vector<float>& table, float cosine) const {
  const float x = std::clamp(cosine, 0.0f, 1.0f) * static_cast<float>(kCosBins);
  const int i = std::min(static_cast<int>(x), kCosBins - 1);
  const float f = x - static_cast<float>(i);
  return table[static_cast<std::size_t>(i)] * (1.0f - f) +
         table[static_cast<std::size_t>(i) + 1] * f;
}

double DepthRenderer::infraredLevel(double albedo, double range, double cosine,
                                    double off_axis_cos) {
  if (!(range > 0.0)) return 0.0;
  const double white_at_1m = 200.0 / 0.85;
  return white_at_1m * std::clamp(albedo, 0.0, 1.0) * std::max(0.0, cosine) * off_axis_cos *
         off_axis_cos / (range * range);
}

double DepthRenderer::infraredSigma(double level) {
  return std::sqrt(0.5 * std::max(0.0, level) + 1.0);
}

cv::Mat DepthRenderer::render(const World& world, const Eigen::Isometry3d& world_from_camera,
                              const NoiseStream& noise, double time_s, cv::Mat* infrared) const {
  const PinholeCamera& cam = rays_.camera();
  const int width = cam.width;
  const int height = cam.height;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const DepthSensorModel& m = scaled_;

  // Pass 1: the geometry. Clean z and the cosine of the incidence angle per pixel; 0 = no return.
  std::vector<float> z_clean(n, 0.0f);
  std::vector<float> cos_incidence(n, 1.0f);
  const DepthErrors& errors = m.errors;
  const bool tof = m.timeOfFlight();
  // The albedo only where a time-of-flight camera's bias or its infrared image depends on it
  // (materials cost time).
  const bool want_ir = infrared != nullptr && tof;
  if (infrared != nullptr) infrared->release();
  const bool with_albedo = tof && (errors.albedo_bias_mm > 0.0 || want_ir);
  std::vector<float> albedo(with_albedo ? n : 0, 0.0f);
  const float spread = rays_.pixelSpread();
  const Eigen::Matrix3f rotation = world_from_camera.rotation().cast<float>();
  const Eigen::Vector3f centre = world_from_camera.translation().cast<float>();
  const Eigen::Vector3f emitter = (world_from_camera * m.emitter_offset).cast<float>();
  const float jitter_u = static_cast<float>(m.lateral_px / cam.fx);
  const float jitter_v = static_cast<float>(m.lateral_px / cam.fy);
  const float tfar = static_cast<float>(m.max_range * 1.5 + 1.0);
  // Bands of 8 rows, cast in 4 x 4 pixel blocks (see blockOrder).
  const std::size_t bands = static_cast<std::size_t>((height + kBandRows - 1) / kBandRows);
  parallelChunks(bands, 1, [&](std::size_t band, std::size_t /*end*/) {
    Scratch& sc = scratch();
    const int row_begin = static_cast<int>(band) * kBandRows;
    blockOrder(width, row_begin, std::min(height, row_begin + kBandRows), sc.pixels);
    const std::size_t count = sc.pixels.size();
    sc.rays.resize(count);
    sc.hits.resize(count);
    std::vector<Ray>& rays = sc.rays;
    std::vector<Hit>& hits = sc.hits;
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = sc.pixels[k];
      const int u = static_cast<int>(i % static_cast<std::size_t>(width));
      const int v = static_cast<int>(i / static_cast<std::size_t>(width));
      Eigen::Vector3f d = rays_.direction(u, v);
      if (m.lateral_px > 0.0) {
        float g[4];
        noise.gaussian4(i, kJitter, g);
        d.x() += jitter_u * g[0];
        d.y() += jitter_v * g[1];
      }
      Ray& r = rays[k];
      r.origin = centre;
      r.direction = rotation * d;  // camera z of the direction is 1, so t is the depth z
      r.tnear = 0.01f;
      r.tfar = tfar;
      r.spread = spread;  // the albedo over the pixel's footprint (a checker's edge mixes)
    }
    if (with_albedo)
      world.intersect(rays.data(), hits.data(), count, 1);
    else
      world.intersectGeometry(rays.data(), hits.data(), count, 1);  // no materials needed

    std::vector<Ray>& shadow_rays = sc.shadow_rays;
    std::vector<std::uint32_t>& shadow_of = sc.shadow_of;
    shadow_rays.clear();
    shadow_of.clear();
    for (std::size_t k = 0; k < count; ++k) {
      const Hit& h = hits[k];
      if (!h.valid) continue;
      const std::size_t i = sc.pixels[k];
      z_clean[i] = h.t;
      cos_incidence[i] = std::abs(h.normal.dot(rays[k].direction)) / rays[k].direction.norm();
      if (with_albedo) albedo[i] = (h.albedo.x() + h.albedo.y() + h.albedo.z()) / 3.0f;
      if (m.emitter_shadow) {
        const Eigen::Vector3f to_emitter = emitter - h.point;
        if (h.normal.dot(to_emitter) <= 0.0f) {  // the emitter sees the back of the surface
          z_clean[i] = 0.0f;
          continue;
        }
        Ray s;
        s.origin = h.point + h.normal * 2e-4f;
        s.direction = emitter - s.origin;
        s.tnear = 0.0f;
        s.tfar = 0.999f;
        shadow_rays.push_back(s);
        shadow_of.push_back(static_cast<std::uint32_t>(i));
      }
    }
    if (!shadow_rays.empty()) {
      std::vector<std::uint8_t>& blocked = sc.blocked;
      blocked.assign(shadow_rays.size(), 0);
      world.occluded(shadow_rays.data(), blocked.data(), shadow_rays.size(), 1);
      for (std::size_t s = 0; s < shadow_rays.size(); ++s)
        if (blocked[s]) z_clean[shadow_of[s]] = 0.0f;
    }
  });

  // Time of flight, the amplitude image: from the clean geometry, every pixel with a return.
  if (want_ir) {
    *infrared = cv::Mat(height, width, CV_8UC1, cv::Scalar(0));
    std::uint8_t* ir = infrared->ptr<std::uint8_t>();
    parallelChunks(n, kChunk, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        if (!(z_clean[i] > 0.0f)) continue;
        const int u = static_cast<int>(i % static_cast<std::size_t>(width));
        const int v = static_cast<int>(i / static_cast<std::size_t>(width));
        const double norm = static_cast<double>(rays_.direction(u, v).norm());  // its z is 1
        const double level =
            infraredLevel(static_cast<double>(albedo[i]), static_cast<double>(z_clean[i]) * norm,
                          static_cast<double>(cos_incidence[i]), 1.0 / norm);
        const double noisy =
            level + infraredSigma(level) * static_cast<double>(noise.gaussian(i, kInfrared));
        ir[i] = static_cast<std::uint8_t>(std::clamp(std::lround(noisy), 0L, 255L));
      }
    });
  }

  // Structured light, edge fattening: the block matcher's window straddling a depth edge matches
  // the nearer surface, so a pixel within edge_fattening_px of a surface nearer by more than
  // flying_edge_threshold reads that surface's depth (the minimum over the window).
  if (m.structuredLight() && errors.edge_fattening_px > 0) {
    cv::Mat z(height, width, CV_32FC1, z_clean.data());
    cv::Mat far;
    cv::Mat invalid = z <= 0.0;
    z.copyTo(far);
    far.setTo(1e6, invalid);
    cv::Mat nearest;
    const int size = 2 * errors.edge_fattening_px + 1;
    cv::erode(far, nearest, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(size, size)),
              cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    const float threshold = static_cast<float>(m.flying_edge_threshold);
    const float* near_z = nearest.ptr<float>();
    for (std::size_t i = 0; i < n; ++i)
      if (z_clean[i] > 0.0f && z_clean[i] - near_z[i] > threshold) z_clean[i] = near_z[i];
  }
  // Time of flight, multipath: from the clean depths around each pixel.
  const std::vector<float> multipath =
      tof && errors.multipath_gain > 0.0 && errors.multipath_max_mm > 0.0
          ? multipathField(z_clean, width, height, m)
          : std::vector<float>();
  // Structured light, correlated noise: white noise box-averaged over the correlation window and
  // scaled back to unit variance (a box of w x w averages w² draws: σ / w).
  cv::Mat correlated;
  const double correlated_fraction =
      m.structuredLight() ? std::clamp(errors.correlated_fraction, 0.0, 1.0) : 0.0;
  if (correlated_fraction > 0.0) {
    cv::Mat white(height, width, CV_32FC1);
    float* w = white.ptr<float>();
    for (std::size_t i = 0; i < n; ++i) w[i] = noise.gaussian(i, kCorrelated);
    const int size = std::max(1, errors.correlation_window_px);
    cv::boxFilter(white, correlated, CV_32F, cv::Size(size, size), cv::Point(-1, -1), true,
                  cv::BORDER_REFLECT_101);
    correlated *= static_cast<double>(size);
  }
  const float* correlated_at = correlated.empty() ? nullptr : correlated.ptr<float>();
  const double drift = m.warmupDrift(errors.warmup_elapsed_s + time_s);
  const bool wiggling = tof && errors.wiggling_mm > 0.0;

  // Pass 2: the sensor. Each pixel independently, from its own random numbers.
  cv::Mat depth(height, width, CV_32FC1, cv::Scalar(0));
  float* out = depth.ptr<float>();
  const double focal = cam.fx;
  const bool edges = m.flying_probability > 0.0 || m.edge_invalid_probability > 0.0;
  parallelChunks(n, kChunk, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      double z = static_cast<double>(z_clean[i]);
      if (z <= 0.0) continue;
      const float cosine = cos_incidence[i];
      if (edges) {
        // The neighbour across the largest depth step, if that step is an edge.
        const int u = static_cast<int>(i % static_cast<std::size_t>(width));
        const int v = static_cast<int>(i / static_cast<std::size_t>(width));
        double other = 0.0;
        double step = m.flying_edge_threshold;
        auto consider = [&](int uu, int vv) {
          if (uu < 0 || vv < 0 || uu >= width || vv >= height) return;
          const auto zn = static_cast<double>(
              z_clean[static_cast<std::size_t>(vv) * static_cast<std::size_t>(width) +
                      static_cast<std::size_t>(uu)]);
          if (zn > 0.0 && std::abs(zn - z) > step) {
            step = std::abs(zn - z);
            other = zn;
          }
        };
        consider(u - 1, v);
        consider(u + 1, v);
        consider(u, v - 1);
        consider(u, v + 1);
        if (other > 0.0) {
          const double e = noise.uniform(i, kEdge);
          if (e < m.flying_probability) {
            z += (0.1 + 0.8 * noise.uniform(i, kMix)) * (other - z);
          } else if (e < m.flying_probability + m.edge_invalid_probability) {
            continue;
          }
        }
      }
      // The systematic errors, from the depth (with its flying-pixel mix) before the noise.
      double bias = drift;
      if (wiggling) bias += m.wigglingBias(z, wiggling_phase_);
      if (!pixel_offsets_.empty()) bias += static_cast<double>(pixel_offsets_[i]);
      if (with_albedo) bias += m.albedoBias(static_cast<double>(albedo[i]));
      if (!multipath.empty()) bias += static_cast<double>(multipath[i]);
      // m.axialSigma(z, θ), with its angular terms from the tables.
      const double dz = z - m.axial_z0;
      double sigma = (m.axial_a + m.axial_b * dz * dz + m.axial_c * z) *
                     static_cast<double>(angular(cos_factor_, cosine));
      if (m.axial_grazing_c > 0.0)
        sigma += m.axial_grazing_c / std::sqrt(z) *
                 static_cast<double>(angular(grazing_ratio2_, cosine));
      const double q = m.quantizationStep(z, focal);
      const double pre_var = sigma * sigma - q * q / 12.0;
      if (pre_var > 0.0) {
        // The correlated share of the variance from the field, the rest per pixel: σ is kept.
        double g = static_cast<double>(noise.gaussian(i, kAxial));
        if (correlated_at != nullptr)
          g = std::sqrt(1.0 - correlated_fraction) * g +
              std::sqrt(correlated_fraction) * static_cast<double>(correlated_at[i]);
        z += std::sqrt(pre_var) * g;
      }
      z += bias;
      z = m.quantize(z, focal);
      // m.dropoutProbability(θ, z); the near-range term only where it is not negligible.
      double p_drop = static_cast<double>(angular(angle_dropout_, cosine));
      if (m.near_width > 0.0 && z < m.near_mid + 25.0 * m.near_width)
        p_drop = 1.0 - (1.0 - p_drop) * (1.0 - m.nearRangeDropout(z));
      if (noise.uniform(i, kDropout) < p_drop) continue;
      if (!m.inRange(z)) continue;
      out[i] = static_cast<float>(z);
    }
  });
  return depth;
}

}  // namespace air::sim
