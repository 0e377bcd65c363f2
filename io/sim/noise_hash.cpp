#include "sim/noise_hash.hpp"

namespace air::sim {

double inverseNormalCdf(double p) {
  // Peter J. Acklam's algorithm: rational approximations in a central and two tail regions.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double p_low = 0.02425;
  if (p <= 0.0) return -INFINITY;
  if (p >= 1.0) return INFINITY;
  if (p < p_low) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - p_low) {
    const double q = std::sqrt(-2.0 * std::log(1.0 - p));
    return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  const double q = p - 0.5;
  const double r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

const std::array<float, kGaussianTableSize>& gaussianTable() {
  static const std::array<float, kGaussianTableSize> table = [] {
    std::array<float, kGaussianTableSize> t{};
    // Quantiles at bin centres; then rescale so the table's variance is exactly 1 (the binning
    // alone loses about 0.2% of it in the tails).
    double sum2 = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double x = inverseNormalCdf((static_cast<double>(i) + 0.5) / kGaussianTableSize);
      t[i] = static_cast<float>(x);
      sum2 += x * x;
    }
    const double scale = 1.0 / std::sqrt(sum2 / kGaussianTableSize);
    for (float& v : t) v = static_cast<float>(static_cast<double>(v) * scale);
    return t;
  }();
  return table;
}

}  // namespace air::sim
