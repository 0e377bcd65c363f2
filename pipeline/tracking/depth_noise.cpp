#include "tracking/depth_noise.hpp"

namespace air::tracking {

std::string DepthNoise::invalidReason() const {
  if (!(a >= 0.0)) return "noise.a: must be >= 0 metres";
  if (!(b >= 0.0)) return "noise.b: must be >= 0";
  if (!(z0 >= 0.0)) return "noise.z0: must be >= 0 metres";
  return {};
}

}  // namespace air::tracking
