#pragma once
// Camera intrinsics from board views (OpenCV calibrateCamera), with outlier views found and named,
// and the result written in the layout of OpenCV's own calibration sample so OpenCV tools read it.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/board_geometry.hpp"
#include "calibration/chessboard.hpp"
#include "geometry/pinhole_camera.hpp"

namespace air {

struct BoardView {
  std::string name;  ///< file name or capture label, for reports
  std::vector<cv::Point2f> image_points;
  std::vector<cv::Point3f> object_points;
};

struct IntrinsicsOptions {
  bool fix_aspect_ratio = false;
  bool rational_model = false;  ///< 8 coefficients instead of 5
  /// OpenCV's thin-prism terms s1..s4 as well (12 coefficients; k4..k6 zero unless
  /// rational_model). Real lenses are decentred and their sensors not quite parallel to them
  /// (Weng, Cohen & Herniou, PAMI 1992): s_i of 1e-4 to 1e-3, up to about a pixel at a 1080p
  /// image's corner. From board views alone the terms trade against the principal point and the
  /// tangential terms (a 0.05 px fit on 20 views put the centre 4 px off with them free), so they
  /// are fitted with Ceres (after OpenCV's 5- or 8-coefficient solve) under a Gaussian prior of
  /// thin_prism_sigma each, weighted by the flat solve's RMS as the corners' noise: the data
  /// moves them where it can tell them apart, the prior where it cannot.
  bool thin_prism = true;
  double thin_prism_sigma = 1e-3;  ///< the prior's sigma per term; 0: no prior (OpenCV's fit)
  /// Fewer usable views than this fit the 5 coefficients only: on the virtual rig 5 Gray-code
  /// poses with the terms put the board's estimated shape, and with it the projector, off
  /// (camera_from_projector 0.54 deg against 0.02), 11 views the principal point 2 px off; the
  /// calibration scene's 20 views gain by them (colour cx 0.9 -> 0.3 px, color_from_depth
  /// 0.107 -> 0.051 deg at seed 1).
  int thin_prism_min_views = 15;
  int min_views = 4;  ///< fewer usable views are refused
  /// A view whose RMS exceeds max(outlier_factor * median, outlier_floor_px) is dropped as an
  /// outlier and the calibration is repeated without it.
  double outlier_factor = 3.0;
  double outlier_floor_px = 0.5;
  /// Views whose boards all face within this angle of one orientation are refused: parallel
  /// planes leave the focal length undetermined (Zhang), however many there are.
  double min_orientation_spread_deg = 5.0;
  /// A printed board is not flat to better than about a millimetre, and a calibration that takes
  /// it as flat bends the lens model to meet it (a 1 mm bow at 0.9 m: fx 1.7 % off). With this on,
  /// OpenCV's flat solution is refined with Ceres together with a smooth shape of the board
  /// (z = a xi^2 + b eta^2 + c xi eta + d xi^2 eta^2, xi and eta running -1 to 1 over the corner
  /// grid: bows along and across, a twist, a dome), after Strobl & Hirzinger (ICCV Workshops 2011,
  /// who release every point; four terms keep the principal point as well determined as with a
  /// flat board). Any of the lens models above.
  bool estimate_board_shape = true;
  /// Nor is a board printed exactly (about 0.1 mm per corner: the printer's dot, toner spread,
  /// the paper's feed and stretch), and the nominal grid's error is a fixed pattern that every
  /// view repeats, so it biases the lens instead of averaging out (the shipped intrinsics board's
  /// print at the calibration scene's poses: cy 3.3 px off). With this on, every corner is
  /// released in the board's plane with the shape above, under a Gaussian prior of print_sigma_m
  /// per axis (board_geometry.hpp; Strobl & Hirzinger 2011, OpenCV's calibrateCameraRO): cy 0.4
  /// px off there. The print's smooth part (a homography's worth) trades against the lens, so
  /// releasing costs a board printed exactly about 30 % more scatter in the principal point
  /// (Intrinsics.ReleasingThePrintCostsAnExactBoardLittle), and few or noisy views much more
  /// (14 views at 0.1 px: 2-3 px against 0.9): only from release_min_views views, the thin-prism
  /// terms' rule. hold_smooth_print holds the smooth part at the nominal grid instead (the lens
  /// then keeps the print's smooth error: cy 3.1 px on the shipped board).
  bool release_points = true;
  double print_sigma_m = 2e-4;
  bool hold_smooth_print = false;  ///< BoardFitOptions::hold_smooth_part
  int release_min_views = 15;
};

struct RejectedView {
  std::string name;
  std::string reason;
};

struct IntrinsicsResult {
  PinholeCamera camera;
  double rms = 0.0;  ///< over all corners of the used views, pixels, with the board as estimated
  /// OpenCV's own figure: its 5- (8-) coefficient solve on the nominal board, which is what a
  /// plain calibration reports (and what the print's errors show in).
  double rms_nominal = 0.0;
  std::vector<std::string> used;
  std::vector<double> per_view_rms;    ///< parallel to `used`
  std::vector<RejectedView> rejected;  ///< not found or outliers, with why
  std::vector<cv::Mat> rvecs;          ///< board poses (camera_from_board), parallel to `used`
  std::vector<cv::Mat> tvecs;
  cv::Mat std_intrinsics;  ///< standard deviations of fx fy cx cy k1 k2 p1 p2 k3 ... (flat board)
  /// With estimate_board_shape: the board's shape terms (a, b, c, d above, metres) and how far its
  /// corners are from flat: the largest and RMS distance from their best-fit plane (metres).
  std::vector<double> board_shape;
  double board_extent[4] = {0.0, 1.0, 0.0, 1.0};  ///< x0 x1 y0 y1 of the corner grid (xi, eta)
  double board_flatness_max = 0.0;
  double board_flatness_rms = 0.0;
  /// The board as estimated (shape, and the print when released); empty without either.
  BoardGeometry board;
  /// Whether the thin-prism terms were fitted (asked for, and views enough: thin_prism_min_views).
  bool thin_prism = false;

  /// A board point (z = 0 in the board's plane) where the estimated board puts it (as is
  /// without an estimate).
  cv::Point3f shapedBoardPoint(const cv::Point3f& p) const;
};

/// Calibrates from views. Throws InvalidInput (naming why) when fewer than min_views are usable,
/// or all boards face one orientation (coplanar or parallel views: degenerate).
IntrinsicsResult calibrateIntrinsics(const std::vector<BoardView>& views, cv::Size image_size,
                                     const IntrinsicsOptions& options,
                                     std::vector<RejectedView> already_rejected = {});

/// Writes camera_matrix, distortion_coefficients, image_width, image_height,
/// avg_reprojection_error, per_view_reprojection_errors, calibration_time, nr_of_frames, ...
/// (OpenCV's calibration sample layout). Atomic: a temp file, then rename.
void saveOpenCvIntrinsics(const std::string& path, const IntrinsicsResult& result,
                          const BoardSpec& board, const IntrinsicsOptions& options);

}  // namespace air
