#pragma once
// A depth camera's range-dependent bias: the depth it reads at a true depth z is z + bias(z).
// A time-of-flight camera's "wiggling" is such a bias: its depth error oscillates with distance
// by a few mm, because the modulation it measures phase with is not the pure sinusoid that
// four-phase demodulation assumes, and its odd harmonics fold onto a period of a quarter of the
// unambiguous range (Lindner & Kolb, ISVC 2006; Fürsattel et al., IEEE TCI 2016; for a
// Kinect v2's 80 MHz modulation, 1.87 m / 4 = 0.468 m). So the bias is a Fourier series in depth
// over that known period: bias(z) = sum_k a_k sin(k theta) + b_k cos(k theta), theta = 2 pi z /
// period. The depth-colour calibration estimates it from the boards' depth
// (calibration/depth_color_calibration.hpp) and every stage that reads a depth frame takes it out
// (apply). [z_min, z_max] are the depths the calibration's boards covered. The wiggling comes from
// the modulation's harmonics, so it repeats with the phase, that is with distance: the series
// holds for two periods beyond the boards (0.94 m for a Kinect v2: boards are held to about
// 2.4 m, the calibration room's wall is seen by the Kimura projector step at 2.6-3.2 m), then
// fades to zero over a quarter period, so a depth far from any the calibration saw is left as
// measured rather than corrected by an extrapolation.
#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace air {

struct DepthCorrection {
  /// At most this many coefficients (8 harmonics).
  static constexpr std::size_t kMaxTerms = 16;
  double period_m = 0.0;  ///< the series' fundamental period (metres)
  /// a_1, b_1, a_2, b_2, ... (mm): the sine and cosine of each harmonic. Empty: no correction.
  std::vector<double> harmonics_mm;
  double z_min = 0.0;  ///< the depths the boards covered (metres; see above)
  double z_max = 0.0;

  bool empty() const { return harmonics_mm.empty(); }
  /// The series' terms at z (sin theta, cos theta, sin 2 theta, ...), `terms` of them, without
  /// the fade: the estimator's basis.
  static void basis(double z, double period_m, int terms, double* out);
  /// The bias (metres) a measured depth z (metres) carries; 0 when empty.
  double biasAt(double z) const;
  /// Peak-to-peak of the bias over [z_min, z_max] (mm).
  double peakToPeakMm() const { return peakToPeakMm(z_min, z_max); }
  /// Peak-to-peak of the bias over [z0, z1] (mm; 0 when empty).
  double peakToPeakMm(double z0, double z1) const;
  /// The measured depth with the bias taken out (0 and non-finite stay as they are).
  float corrected(float z) const;
  /// `depth` (CV_32FC1 metres) with the bias taken out of every measured pixel, into `out`
  /// (which may be `depth` itself). A copy when empty. Throws InvalidInput for another type.
  void apply(const cv::Mat& depth, cv::Mat& out) const;

  /// Empty when valid; otherwise a reason naming the field.
  std::string invalidReason() const;
};

}  // namespace air
