#pragma once
// Synthetic Gray-code captures with known ground truth: the camera images of a printed
// chessboard lit by ambient light and by a projector showing graycodePatterns(). Per camera
// pixel: the ray meets the board plane, the printed albedo is area-filtered over the pixel
// (supersampled, so corners are sharp to a fraction of a pixel), the board point is projected
// into the projector (with its distortion) and the pattern sampled bilinearly; then gamma and
// noise, quantised to 8 bits. Pixels off the board see a dark, unlit background.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/chessboard.hpp"
#include "calibration/graycode_capture.hpp"
#include "geometry/pinhole_camera.hpp"

namespace air::testing {

struct GrayCodeScene {
  PinholeCamera camera;
  PinholeCamera projector;
  Eigen::Isometry3d camera_from_projector = Eigen::Isometry3d::Identity();
  BoardSpec board;
  double margin = -1.0;  ///< white border beyond the outer squares; < 0: one square
  double white_albedo = 0.85;
  double black_albedo = 0.05;
  double background = 0.02;      ///< linear radiance of what lies off the board (unlit)
  double ambient = 0.06;         ///< irradiance without the projector
  double projector_power = 0.9;  ///< irradiance of a white projector pixel; 0: projector off
  double gamma = 2.2;            ///< camera response: value = 255 * radiance^(1/gamma)
  double noise_sigma = 1.0;      ///< grey levels, Gaussian, after gamma
  int albedo_samples = 4;        ///< per axis, for the area-filtered albedo
};

struct GrayCodeSyntheticPose {
  GrayCodePose pose;
  /// CV_32FC2: the true (continuous) projector pixel seen at each camera pixel's centre; NaN
  /// where the centre is off the board or outside the projector image.
  cv::Mat projector_xy;
};

class GrayCodeRenderer {
 public:
  explicit GrayCodeRenderer(GrayCodeScene scene);

  /// Renders one pose's sequence; deterministic for a given seed.
  GrayCodeSyntheticPose render(const Eigen::Isometry3d& camera_from_board, const std::string& name,
                               unsigned seed) const;

  const GrayCodeScene& scene() const { return scene_; }

 private:
  GrayCodeScene scene_;
  std::vector<cv::Mat> patterns_;  // graycodePatterns(projector), 8-bit
  cv::Mat rays_;                   // CV_64FC3, camera rays (z = 1) at pixel centres -1..W, -1..H
  std::vector<float> gamma_lut_;
};

/// A rig like AIR's: a camera (about 60 degrees wide, mild barrel distortion) of the given size,
/// a projector of the given size with throw ratio 1.5 and lens shift (cy = 0.95 height, mild
/// distortion), mounted 12 cm beside and 3 cm above the camera and pitched so that its image
/// meets the camera's view; a 9x6 chessboard of 30 mm squares.
GrayCodeScene airLikeGrayCodeScene(cv::Size camera_size, cv::Size projector_size);

/// `count` (at most 8) varied board poses (camera_from_board, 0.75-0.8 m from the projector,
/// tilted up to 40 degrees, spread over the projector's image) whose board lies inside the
/// projector's image (and, for the scene above, the camera's).
std::vector<Eigen::Isometry3d> graycodeBoardPoses(const GrayCodeScene& scene, int count);

/// The board corners' true pixels in the projector (object point order), for checks.
std::vector<cv::Point2f> projectBoardIntoProjector(const GrayCodeScene& scene,
                                                   const Eigen::Isometry3d& camera_from_board);

}  // namespace air::testing
