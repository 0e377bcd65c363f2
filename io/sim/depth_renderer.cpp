#include "sim/depth_renderer.hpp"

#include <algorithm>
#include <cmath>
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
enum Draw : unsigned { kAxial = 0, kDropout = 1, kEdge = 3, kMix = 4, kJitter = 5 };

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

DepthRenderer::DepthRenderer(const DepthSensorModel& model, const PinholeCamera& camera,
                             double noise_scale)
    : model_(model), scaled_(withNoiseScale(model, std::max(0.0, noise_scale))), rays_(camera) {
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

cv::Mat DepthRenderer::render(const World& world, const Eigen::Isometry3d& world_from_camera,
                              const NoiseStream& noise) const {
  const PinholeCamera& cam = rays_.camera();
  const int width = cam.width;
  const int height = cam.height;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const DepthSensorModel& m = scaled_;

  // Pass 1: the geometry. Clean z and the cosine of the incidence angle per pixel; 0 = no return.
  std::vector<float> z_clean(n, 0.0f);
  std::vector<float> cos_incidence(n, 1.0f);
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
    }
    world.intersectGeometry(rays.data(), hits.data(), count, 1);  // depth needs no materials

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

  // Pass 2: the sensor. Each pixel independently, from its own random numbers.
  cv::Mat depth(height, width, CV_32FC1, cv::Scalar(0));
  float* out = depth.ptr<float>();
  const double focal = cam.fx;
  const bool edges = m.flying_probability > 0.0 || m.edge_invalid_probability > 0.0;
  parallelChunks(n, kChunk, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      double z = z_clean[i];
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
          const double zn = z_clean[static_cast<std::size_t>(vv) * static_cast<std::size_t>(width) +
                                    static_cast<std::size_t>(uu)];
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
      // m.axialSigma(z, θ), with its angular terms from the tables.
      const double dz = z - m.axial_z0;
      double sigma = (m.axial_a + m.axial_b * dz * dz + m.axial_c * z) *
                     static_cast<double>(angular(cos_factor_, cosine));
      if (m.axial_grazing_c > 0.0)
        sigma += m.axial_grazing_c / std::sqrt(z) *
                 static_cast<double>(angular(grazing_ratio2_, cosine));
      const double q = m.quantizationStep(z, focal);
      const double pre_var = sigma * sigma - q * q / 12.0;
      if (pre_var > 0.0) z += std::sqrt(pre_var) * static_cast<double>(noise.gaussian(i, kAxial));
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
