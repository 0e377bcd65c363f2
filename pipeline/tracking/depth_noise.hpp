#pragma once
// Axial depth noise against distance, σ(z) = a + b (z − z0)², which sets the segmentation margin
// and the depth-continuity threshold. The default is the Kinect 360 fit of Nguyen, Izadi & Lovell
// (3DIMPVT 2012), the rear sensor of the paper's rig; it overestimates a Kinect v2 (1–3 mm at
// 1–3 m), which only makes the margins conservative.
#include <string>

namespace air::tracking {

struct DepthNoise {
  double a = 0.0012;  ///< metres
  double b = 0.0019;  ///< metres per metre²
  double z0 = 0.4;    ///< metres

  double sigma(double z) const { return a + b * (z - z0) * (z - z0); }
  /// Empty when valid; otherwise a reason naming the field.
  std::string invalidReason() const;
};

}  // namespace air::tracking
