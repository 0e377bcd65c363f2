#pragma once
// Projector-camera calibration from Gray-code captures of a printed chessboard (Moreno & Taubin):
// the camera's intrinsics from the board corners in the white images, the projector's from the
// same board points and their decoded projector coordinates, and camera_from_projector from a
// stereo calibration of the two. Poses are added one at a time (a wizard can show each pose's
// figures as it is captured, and a folder is never held in memory whole), then calibrated.
#include <optional>
#include <string>
#include <vector>

#include "calibration/chessboard.hpp"
#include "calibration/graycode_capture.hpp"
#include "calibration/graycode_decoder.hpp"
#include "calibration/graycode_result.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "geometry/pinhole_camera.hpp"

namespace air {

struct GrayCodeCalibrationOptions {
  GrayCodeCalibrationOptions() { camera_intrinsics.min_views = 3; }

  BoardSpec board;                ///< the printed chessboard (square in the board's unit)
  cv::Size projector{1280, 800};  ///< projector resolution, pixels
  GrayCodeDecodeOptions decode;
  int min_poses = 3;              ///< fewer usable board poses are refused
  int min_corners_per_pose = 10;  ///< a pose with fewer corners mapped is not used
  /// Known camera intrinsics (e.g. read from a camera file): kept fixed, not calibrated.
  std::optional<PinholeCamera> camera;
  IntrinsicsOptions camera_intrinsics;  ///< when the camera is calibrated (min_views 3)
  /// When the camera is given: the board's shape and print from its poses (board_geometry.hpp).
  BoardFitOptions board_fit;
  /// Projector lenses are long, centred and nearly distortion-free: k3 is not observable from a
  /// few poses, and free tangential terms trade off against the principal point (with a lens
  /// shift of ~0.95 height, letting p1 p2 free made the principal point several times worse on
  /// synthetic captures). Both are fixed at 0 unless asked for.
  bool projector_fix_k3 = true;
  bool projector_zero_tangent = true;
  /// The projector's thin-prism terms s1..s4 (OpenCV's CALIB_THIN_PRISM_MODEL): like the
  /// tangential terms, a lens's decentring and tilt.
  bool projector_thin_prism = false;
  /// Refine both lenses in the stereo fit (CALIB_USE_INTRINSIC_GUESS) instead of keeping them
  /// (CALIB_FIX_INTRINSIC). Ignored when the camera is given.
  bool refine_intrinsics_in_stereo = false;

  /// Empty when valid; otherwise a reason naming the field.
  std::string invalidReason() const;
};

class GrayCodeCalibrator {
 public:
  /// Throws InvalidInput for invalid options.
  explicit GrayCodeCalibrator(GrayCodeCalibrationOptions options);

  /// Decodes one pose and keeps its corners. Returns its figures (a pose that cannot be used
  /// says why). Throws InvalidInput for a wrong number of images, or a camera image size that
  /// differs from the earlier poses' or the given camera's.
  const GrayCodePoseReport& addPose(const GrayCodePose& pose);

  /// Keeps a pose already decoded with decoder() (a wizard decodes first to check the pose, then
  /// keeps it). `camera_size` is its images' size; the same checks as addPose.
  const GrayCodePoseReport& addCorners(GrayCodePoseCorners corners, cv::Size camera_size);

  /// Calibrates from the poses added so far. Throws InvalidInput with the reasons when fewer
  /// than min_poses are usable: the board never found, the patterns never decoded (projector
  /// off), or too few good poses (each named, with why); or when the usable poses are all
  /// parallel (only coplanar projector views).
  GrayCodeCalibration calibrate() const;

  const std::vector<GrayCodePoseReport>& poses() const { return reports_; }
  const std::vector<GrayCodePoseCorners>& corners() const { return corners_; }
  const GrayCodeDecoder& decoder() const { return decoder_; }

 private:
  GrayCodeCalibrationOptions options_;
  GrayCodeDecoder decoder_;
  std::vector<GrayCodePoseCorners> corners_;
  std::vector<GrayCodePoseReport> reports_;
  void checkCameraSize(const std::string& name, cv::Size size) const;
  /// Parallel board poses leave the projector's focal length undetermined: refused.
  void refuseParallelPoses(const std::vector<size_t>& usable, const PinholeCamera& camera) const;

  cv::Size camera_size_;
  double seconds_ = 0.0;  // spent in addPose and addCorners
};

/// Calibrates from poses in memory.
GrayCodeCalibration calibrateGrayCode(const std::vector<GrayCodePose>& poses,
                                      const GrayCodeCalibrationOptions& options);

/// Scans and validates the capture folder (see scanGrayCodeCapture), then loads, decodes and
/// calibrates pose by pose. Throws FileError for the layout, InvalidInput for the calibration.
GrayCodeCalibration calibrateGrayCodeCapture(const std::string& dir,
                                             const GrayCodeCalibrationOptions& options);
/// The same from a folder already scanned (scanGrayCodeCapture with options.projector).
GrayCodeCalibration calibrateGrayCodeCapture(const GrayCodeCaptureFolder& capture,
                                             const GrayCodeCalibrationOptions& options);

}  // namespace air
