#pragma once
// Projector lens pre-distortion (design.md §5, the last step of the correction): the passes
// render an ideal (distortion-free) pinhole image; the panel pixel u then shows the ideal image
// at the ideal pixel of u's ray, so that after the lens every ray carries what the ideal image
// meant it to. The ideal image is a canvas slightly larger than the panel when the lens bends the
// panel's border outwards, so no panel pixel samples outside it.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/pinhole_camera.hpp"

namespace air {

class PredistortionMap {
 public:
  /// Map coordinates of a panel pixel whose ray has no ideal pixel (the distortion polynomial
  /// does not invert there): the renderers show the background.
  static constexpr float kInvalid = -1.0e6f;

  PredistortionMap() = default;
  /// Builds the table for `projector` (its distortion and intrinsics); an undistorted projector
  /// gives the identity. Throws InvalidInput when the camera is invalid. A fraction of a second
  /// at 1080p; the renderers keep it while the projector model stays the same.
  explicit PredistortionMap(const PinholeCamera& projector);

  /// The camera the passes render: the projector's focal lengths, no distortion, principal point
  /// moved by the canvas offset, size covering every panel pixel's ideal position.
  const PinholeCamera& idealCamera() const { return ideal_; }
  /// CV_32FC2 at the panel's size: for each panel pixel the ideal canvas pixel (x, y) it shows,
  /// pixel centres at integers, or (kInvalid, kInvalid).
  const cv::Mat& map() const { return map_; }
  /// True when the projector has no distortion and the map is the identity.
  bool identity() const { return identity_; }
  /// Whether this map was built for `projector` (same size, intrinsics and coefficients).
  bool builtFor(const PinholeCamera& projector) const;

  /// output(u) = bilinear(ideal, map(u)), `background` (BGR) where the map is invalid. `ideal`
  /// must be CV_8UC3 at idealCamera()'s size. The bilinear weights are precomputed in 1/256
  /// steps, as GPUs filter (the position error is below 1/512 pixel).
  cv::Mat apply(const cv::Mat& ideal, const cv::Scalar& background) const;
  /// The same into `out` (reallocated only when its size or type differ).
  void apply(const cv::Mat& ideal, const cv::Scalar& background, cv::Mat& out) const;

 private:
  // One bilinear lookup per panel pixel: the top-left source pixel and 8-bit fractions.
  struct Tap {
    std::int32_t offset = -1;  // y0 * width + x0 in the ideal canvas; -1: invalid
    std::uint16_t wx = 0;      // 0..256
    std::uint16_t wy = 0;
  };

  PinholeCamera projector_;
  PinholeCamera ideal_;
  cv::Mat map_;
  std::vector<Tap> taps_;
  bool identity_ = true;
};

}  // namespace air
