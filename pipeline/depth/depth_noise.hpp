#pragma once
// The axial noise of a depth sensor against depth, as the surface stage needs it: the scale
// against which "the depth jumped" (temporal filter) and "the neighbour is on the same surface"
// (bilateral filter) are judged. sigma(z) = a + b z + c z^2, metres.
#include <string>

namespace air {

struct DepthNoise {
  double a = 0.0005;  ///< metres
  double b = 0.0007;  ///< metres per metre
  double c = 0.0;     ///< metres per metre squared

  double sigma(double z) const { return a + (b + c * z) * z; }
  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;

  /// Kinect v2 (time of flight), Sarbolandi et al. (CVIU 2015): 1.2 mm at 1 m, 1.9 mm at 2 m,
  /// facing the camera (sensors.md). The default.
  static DepthNoise kinectV2() { return {0.0005, 0.0007, 0.0}; }
  /// Kinect 360 (structured light), Nguyen et al. (3DIMPVT 2012):
  /// 0.0012 + 0.0019 (z - 0.4)^2 m, expanded.
  static DepthNoise kinect360() { return {0.0012 + 0.0019 * 0.16, -0.0019 * 0.8, 0.0019}; }
};

}  // namespace air
