#pragma once
// What a Gray-code projector calibration produced: both lenses, camera_from_projector, the
// residuals, and per-pose figures; written as OpenCV FileStorage YAML (so OpenCV tools read the
// matrices) and summarised in the fixed set of figures scripts read (see GrayCodeSummary).
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.hpp"

namespace air {

struct GrayCodePoseReport {
  std::string name;
  bool used = false;      ///< in the projector and stereo calibration
  std::string reason;     ///< why not used; empty when used
  int corners_found = 0;  ///< board corners found in the white image
  int corners_used = 0;   ///< of those, mapped into the projector
  int corners_rejected = 0;
  std::string rejection;        ///< why corners were rejected, with counts
  double decoded_fraction = 0;  ///< decoded pixels / pixels of the corner windows
  double contrast = 0;          ///< median white - black on the board, grey levels
  double camera_rms = 0;        ///< pixels; 0 when the pose did not take part
  double projector_rms = 0;     ///< pixels; 0 when not used
};

struct GrayCodeCalibration {
  PinholeCamera camera;
  PinholeCamera projector;
  /// p_camera = camera_from_projector * p_projector, translation in the board's unit.
  Eigen::Isometry3d camera_from_projector = Eigen::Isometry3d::Identity();
  bool camera_fixed = false;  ///< camera intrinsics given, not calibrated
  double camera_rms = 0;      ///< pixels, camera intrinsics (or board poses for fixed ones)
  double projector_rms = 0;   ///< pixels, projector intrinsics
  double stereo_rms = 0;      ///< pixels, over camera and projector points of the stereo fit
  std::vector<GrayCodePoseReport> poses;
  double seconds = 0;  ///< decoding and calibration, wall clock
};

/// The figures scripts rely on. As JSON the keys are exactly these member names:
/// {"camera": {"fx","fy","cx","cy","dist": [...]}, "projector": {...},
///  "camera_from_projector": {"R": [9 numbers, row-major], "t": [3]},
///  "rms": {"camera","projector","stereo"}, "seconds"}.
struct GrayCodeSummary {
  struct Lens {
    double fx = 0, fy = 0, cx = 0, cy = 0;
    std::vector<double> dist;
  };
  struct Transform {
    std::array<double, 9> R{};
    std::array<double, 3> t{};
  };
  struct Rms {
    double camera = 0, projector = 0, stereo = 0;
  };
  Lens camera;
  Lens projector;
  Transform camera_from_projector;
  Rms rms;
  double seconds = 0;
};

GrayCodeSummary summarizeGrayCodeCalibration(const GrayCodeCalibration& result);

/// Writes `camera` and `projector` blocks (camera_matrix, distortion_coefficients, image_width,
/// image_height, rms), R and T (camera_from_projector, board units), rms (stereo), seconds and
/// the per-pose figures. Atomic: a temp file, then rename. Throws FileError.
void saveGrayCodeCalibration(const std::string& path, const GrayCodeCalibration& result);

/// Reads what saveGrayCodeCalibration wrote (per-pose figures included). Throws FileError naming
/// the field that is missing or malformed.
GrayCodeCalibration loadGrayCodeCalibration(const std::string& path);

}  // namespace air
