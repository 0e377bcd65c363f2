#include "depth/depth_discontinuity.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace air {

std::string DepthDiscontinuity::invalidReason() const {
  if (!(relative > 0.0) || !std::isfinite(relative)) return "relative: must be positive";
  if (!(absolute >= 0.0) || !std::isfinite(absolute)) return "absolute: must not be negative";
  return {};
}

// Without sorting: in buckets narrower than half the smallest distance that can separate (the
// threshold at lo), two values in one bucket or in neighbouring ones are never separated, so a
// separating pair has empty buckets between them, and the consecutive values across a run of
// empty buckets are the largest below it and the smallest above. A window of the hole filler
// holds ten or so depths over a few buckets; sorting them was most of its time.
bool DepthDiscontinuity::findGap(float* depths, std::size_t n, float lo, float hi, bool first,
                                 float& below, float& above) const {
  if (n < 2) return false;
  constexpr int kBuckets = 64;
  const double bucket = 0.45 * threshold(static_cast<double>(lo));
  bool found = false;
  if (bucket > 0.0 && static_cast<double>(hi - lo) < bucket * (kBuckets - 1)) {
    const double per_bucket = 1.0 / bucket;  // the 10% margin covers its rounding
    std::uint64_t occupied = 0;
    // Only the occupied buckets are ever read: not initialised (it was a fifth of the time).
    std::array<float, kBuckets> nearest;   // NOLINT(cppcoreguidelines-pro-type-member-init)
    std::array<float, kBuckets> farthest;  // NOLINT(cppcoreguidelines-pro-type-member-init)
    for (std::size_t i = 0; i < n; ++i) {
      const float z = depths[i];
      const int b =
          std::clamp(static_cast<int>(static_cast<double>(z - lo) * per_bucket), 0, kBuckets - 1);
      const std::uint64_t bit = std::uint64_t{1} << b;
      const auto bs = static_cast<std::size_t>(b);
      if (!(occupied & bit)) {
        occupied |= bit;
        nearest[bs] = farthest[bs] = z;
      } else {
        nearest[bs] = std::min(nearest[bs], z);
        farthest[bs] = std::max(farthest[bs], z);
      }
    }
    int previous = __builtin_ctzll(occupied);
    for (std::uint64_t rest = occupied & (occupied - 1); rest != 0; rest &= rest - 1) {
      const int b = __builtin_ctzll(rest);
      const auto ps = static_cast<std::size_t>(previous);
      const auto bs = static_cast<std::size_t>(b);
      if (b > previous + 1 && separates(farthest[ps], nearest[bs])) {
        below = farthest[ps];
        above = nearest[bs];
        found = true;
        if (first) return true;
      }
      previous = b;
    }
    return found;
  }
  std::sort(depths, depths + n);
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (separates(depths[i], depths[i + 1])) {
      below = depths[i];
      above = depths[i + 1];
      found = true;
      if (first) return true;
    }
  return found;
}

}  // namespace air
