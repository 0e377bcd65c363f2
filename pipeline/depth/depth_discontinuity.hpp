#pragma once
// When two depth samples a few pixels apart are on different surfaces: the one rule the filter
// (flying pixels), the hole filler (holes between two surfaces) and the mesher (triangles that
// would bridge an occlusion edge) share. Two samples `pixels` apart, the nearer at depth z, are
// on different surfaces when they differ by more than relative * z * pixels + absolute. The
// relative term is a slope: a surface at grazing angle g (between surface and ray) changes depth
// by z / (f tan g) per pixel, so 0.04 per pixel is g ~ 4 degrees for f = 365 px (Kinect v2) and
// ~ 3 degrees for f = 525 px (Kinect 360); that close to grazing a depth sensor returns nothing
// anyway (Sarbolandi et al.: almost all pixels lost below 10 degrees). The absolute term keeps
// noise at close range from breaking surfaces apart.
#include <cstddef>
#include <string>

namespace air {

struct DepthDiscontinuity {
  double relative = 0.04;   ///< per pixel of image distance, times the nearer depth
  double absolute = 0.005;  ///< metres

  double threshold(double z_near, double pixels = 1.0) const {
    return relative * z_near * pixels + absolute;
  }
  bool separates(double z1, double z2, double pixels = 1.0) const {
    const double d = z1 > z2 ? z1 - z2 : z2 - z1;
    return d > threshold(z1 < z2 ? z1 : z2, pixels);
  }
  bool separates(float z1, float z2, double pixels = 1.0) const {
    return separates(static_cast<double>(z1), static_cast<double>(z2), pixels);
  }
  /// A separating gap among depths[0..n), which all lie in [lo, hi] (lo > 0): two values,
  /// consecutive in sorted order, that separates() (one pixel apart); the first from the
  /// nearest when `first`, else the last, as `below` < `above`. False when there is none. May
  /// reorder `depths`.
  bool findGap(float* depths, std::size_t n, float lo, float hi, bool first, float& below,
               float& above) const;
  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

}  // namespace air
