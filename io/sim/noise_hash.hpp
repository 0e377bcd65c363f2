#pragma once
// Counter-based random numbers for the virtual rig's sensors: every draw is a pure function of
// (seed, stream, frame, index, draw), so a frame is the same whatever the number of threads or the
// order in which pixels are computed (design.md §6, "deterministic for a given seed").
#include <array>
#include <cmath>
#include <cstdint>

namespace air::sim {

/// SplitMix64's finaliser: a bijective 64-bit mixer with full avalanche.
inline std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

/// Inverse of the standard normal CDF (Acklam's rational approximation, relative error 1.2e-9).
double inverseNormalCdf(double p);

/// Standard normal quantiles at (i + 0.5) / 4096, rescaled to unit variance: one 12-bit uniform
/// becomes one Gaussian by a look-up in a table that stays in the L1 cache. Tails reach
/// +-3.5 sigma, which is all a sensor model needs, and it is an order of magnitude faster than
/// Box-Muller (a 1080p colour frame draws six million of them).
constexpr std::size_t kGaussianTableSize = 4096;
const std::array<float, kGaussianTableSize>& gaussianTable();

/// The random numbers of one (seed, stream, frame): stream names the sensor (front depth, rear
/// colour, ...), frame is the frame's sequence number, index the pixel.
class NoiseStream {
 public:
  NoiseStream(std::uint64_t seed, std::uint64_t stream, std::uint64_t frame)
      : base_(mix64(mix64(mix64(seed ^ 0x5851f42d4c957f2dULL) ^ stream) + frame)),
        table_(&gaussianTable()) {}

  /// 64 random bits for draw `draw` (0..15) of pixel `index`.
  std::uint64_t bits(std::uint64_t index, unsigned draw = 0) const {
    return mix64(base_ + (index * 16 + draw + 1) * 0x9e3779b97f4a7c15ULL);
  }
  /// Uniform in [0, 1).
  double uniform(std::uint64_t index, unsigned draw = 0) const {
    return static_cast<double>(bits(index, draw) >> 11) * (1.0 / 9007199254740992.0);
  }
  /// Standard normal, from 12 bits of one draw (see gaussianTable()).
  float gaussian(std::uint64_t index, unsigned draw = 0) const {
    return (*table_)[bits(index, draw) & 0xfffu];
  }
  /// Four independent standard normals from one draw.
  void gaussian4(std::uint64_t index, unsigned draw, float out[4]) const {
    const std::uint64_t b = bits(index, draw);
    for (int k = 0; k < 4; ++k) out[k] = (*table_)[(b >> (12 * k)) & 0xfffu];
  }

 private:
  std::uint64_t base_;
  const std::array<float, kGaussianTableSize>* table_;
};

}  // namespace air::sim
