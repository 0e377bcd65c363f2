#pragma once
// Joint depth-colour calibration of one RGB-D camera from views of a planar chessboard seen by
// both its colour and its depth camera (after Herrera, Kannala & Heikkila, "Joint depth and
// color camera calibration with distortion correction", PAMI 2012): the colour camera's corners
// fix each board's pose, the depth camera's pixels on the board must lie on its plane. One Ceres
// problem refines the depth intrinsics (fx fy cx cy, radial k1 k2), color_from_depth and every
// board pose, weighting colour reprojection and depth point-to-plane residuals by their noise.
// The colour intrinsics are known (the intrinsics step before) and kept fixed.
//
// Depth offsets by the board's print: a time-of-flight camera reads dark surfaces farther than
// light ones (a Kinect v2 reads a chessboard's black squares some 4 mm behind its white ones).
// Left in, the dark squares pull the board's plane back and move color_from_depth along the
// optical axis by millimetres. So each depth sample knows which of the board's two square colours
// it lies on (from the board pose the colour camera gives; samples near a square's edge, where the
// depth pixel sees both, are left out), and the dark squares have a depth offset of their own
// against the light ones. A depth offset common to the whole image (warm-up drift, the light
// squares' own share) cannot be told from depth planes alone: over boards 0.8-2.2 m away it is all
// but the same as a change of the depth focal length with a shift of color_from_depth along the
// axis (free, it drifted to -3.6 mm on unbiased synthetic views), so without more it stays in
// those two, as in any board calibration (on the virtual rig: 1.9 mm of color_from_depth, 0.4 %
// of the depth focal length). A time-of-flight camera gives more: its infrared amplitude image,
// at the depth image's own pixels, shows the chessboard, and its corners there fix the depth lens
// and color_from_depth as a stereo pair's corners do (the usual Kinect v2 calibration, e.g.
// Wiedemeyer's iai_kinect2), whatever the depth reads; then the offset is estimated with the rest
// (DepthBoardView::ir_points, DepthColorResult::depth_offset_mm).
//
// The depth camera's range bias: a time-of-flight camera's depth error oscillates with distance
// by a few mm ("wiggling"). Over boards at several distances it shows as a depth residual that
// depends on the range, which no intrinsic parameter can take up; left in, it bends the fit of
// the depth focal length and color_from_depth (on the virtual rig's Kinect v2, 2.5 mm of it put
// color_from_depth 12.8 mm off). So each sample's depth carries a bias b(z), a Fourier series in
// depth over the camera's wiggling period (geometry/depth_correction.hpp: the first two
// harmonics), estimated with the rest and saved in rig.yaml for every stage that reads depth.
// A free-form curve of depth (a B-spline with 0.1 m knots) was tried first: with one or two
// boards at each distance it gives each board's distance an offset of its own, which trades
// against the depth focal length (0.35-0.6 % off on views the series fits to 0.2 %).
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/depth_correction.hpp"
#include "ports/frames.hpp"

namespace air {

/// One view: the board's inner corners in the colour image and the depth image of the same
/// moment.
struct DepthBoardView {
  std::string label;
  std::vector<cv::Point3f> object_points;  ///< board frame, z = 0 (metres)
  std::vector<cv::Point2f> color_points;   ///< detected corners, colour pixels
  cv::Mat depth;                           ///< CV_32FC1 metres, 0 = no measurement
  /// Where the corners really are on the board (its estimated shape and print:
  /// board_geometry.hpp), parallel to object_points, for the colour camera's view of them; empty:
  /// object_points. The depth samples keep the nominal layout (which square a pixel is on).
  std::vector<cv::Point3f> board_points;
  /// The same corners in the depth camera's infrared image (RgbdFrame::ir; depth pixels, as
  /// detected, distorted), parallel to object_points; empty where that image gives none.
  std::vector<cv::Point2f> ir_points;
  const std::vector<cv::Point3f>& cornerPoints() const {
    return board_points.size() == object_points.size() ? board_points : object_points;
  }
};

struct DepthColorOptions {
  /// Depth pixels used per view, about (on a regular grid over the board's inner region, less
  /// those near a square's edge).
  int samples_per_view = 400;
  /// The depth pixels are taken inside the inner-corner grid, projected with the starting
  /// model and shrunk by this many pixels: a starting model a few pixels off, depth edges and
  /// flying pixels at the board's rim stay out.
  int erode_px = 3;
  double color_sigma_px = 0.3;   ///< weight of a colour corner residual
  double depth_sigma_m = 0.002;  ///< weight of a depth residual (Kinect v2: 1-2 mm at 1 m)
  /// Huber scale of the depth residuals, in sigmas (flying pixels, multipath).
  double huber_sigmas = 3.0;
  bool estimate_distortion = true;  ///< the depth camera's k1, k2 (else kept as started)
  /// Also the depth lens's thin-prism terms s1..s4 (OpenCV's 12-coefficient model), under a
  /// Gaussian prior of `thin_prism_sigma` each, as the colour intrinsics fit them: a real lens
  /// has them (the virtual rig's, lens_mismatch), a 5-term model lacks them, and unmodelled
  /// color_from_depth's rotation and the depth principal point take them up, turning the depth
  /// camera's rays against the colour camera's by a few hundredths of a degree, which every
  /// corner lifted from colour to depth inherits (the projector's). The board planes constrain
  /// the depth rays only along their normals, so the terms are found only in part and only from
  /// many views over a range of depths (the calibration scene's 40 over 0.8-2.3 m); the prior
  /// holds them where the views say nothing. Needs estimate_distortion.
  bool thin_prism = true;
  double thin_prism_sigma = 1e-3;
  /// A depth offset of the dark squares against the light ones (above); off: depth as it is.
  bool estimate_print_offsets = true;
  /// Samples closer than this fraction of a square to a square's edge are left out when the
  /// offsets are estimated: a depth pixel (3-4 mm at 1.3 m) and the starting model's error (a few
  /// mm) must stay inside one square.
  double square_edge_margin = 0.2;
  /// The range bias's period (m; above); 0: none estimated. The default is a Kinect v2's: its
  /// 80 MHz modulation's unambiguous range (1.87 m) over four.
  double correction_period_m = 0.4684;
  /// Harmonics of the period in the series (1 or 2).
  int correction_harmonics = 2;
  /// A fitted bias of less than this peak to peak over the boards' depths is noise, not kept.
  double min_correction_mm = 0.5;
  /// Weight of a corner in the depth camera's infrared image (depth pixels): a 512 x 424
  /// time-of-flight amplitude image's corners are found to about 0.1-0.2 px.
  double ir_sigma_px = 0.2;
  /// With the board's corners found in the infrared image of at least this many views, the depth
  /// offset common to every pixel is estimated too (DepthColorResult::depth_offset_mm): the
  /// corners fix the depth lens and color_from_depth through the camera's own pixels, which
  /// depth planes alone cannot tell from that offset (the header's note). 0: never.
  int min_ir_views = 6;
  /// A view's infrared corners farther than this (mean, depth pixels) from where the starting
  /// model puts them are not the board's (or not in its order): left out. A factory model is a
  /// few pixels off; 15 px is five times that.
  double max_ir_start_error_px = 15.0;
  int min_views = 6;
  int min_samples_per_view = 60;
  /// Boards must face at least this spread of orientations: parallel boards leave the depth
  /// focal length and color_from_depth's rotation undetermined.
  double min_orientation_spread_deg = 10.0;

  std::string invalidReason() const;
};

struct DepthColorResult {
  PinholeCamera depth;  ///< refined depth intrinsics
  Eigen::Isometry3d color_from_depth = Eigen::Isometry3d::Identity();
  double depth_rms_mm = 0.0;  ///< depth point-to-plane RMS over every sample
  double color_rms_px = 0.0;  ///< colour corner reprojection RMS
  /// Same figures with the starting model (board poses from the colour camera alone).
  double start_depth_rms_mm = 0.0;
  /// How much farther the board's dark squares read than its light ones (mm; the square parity
  /// that reads nearer is the light one); 0 when not estimated.
  double dark_offset_mm = 0.0;
  /// The views whose infrared image gave the board's corners, and their reprojection RMS (depth
  /// pixels; 0 without).
  int ir_views = 0;
  double ir_rms_px = 0.0;
  /// How much farther than the truth the depth read on the board's light squares, common to every
  /// pixel (mm): the camera's warm-up drift at the time plus the light squares' own albedo bias.
  /// Estimated only with infrared corners (depth_offset_estimated); it is not a property of the
  /// lens (it changes as the camera warms and with every surface's reflectance), so it is
  /// reported and not applied.
  double depth_offset_mm = 0.0;
  bool depth_offset_estimated = false;
  int samples = 0;
  std::vector<std::string> used;
  std::vector<double> per_view_depth_rms_mm;   ///< parallel to `used`
  std::vector<double> per_view_depth_bias_mm;  ///< mean signed residual, parallel to `used`
  std::vector<std::string> rejected;           ///< "label: why"
  /// The depth camera's range bias (empty when not estimated; then `correction_note` says why).
  DepthCorrection depth_correction;
  std::string correction_note;
  /// The boards' depth against range, for a plot: per 5 cm bin of depth (bin centres, m), the
  /// mean of each sample's depth less its square colour's offset less the board plane's depth
  /// along its ray (mm: what the data say the bias is, its mean and slope still in), the sample
  /// count, and the fitted correction at the bin centre (mm).
  std::vector<double> profile_z_m;
  std::vector<double> profile_measured_mm;
  std::vector<int> profile_samples;
  std::vector<double> profile_correction_mm;
};

/// Throws InvalidInput naming why when too few views have a board in depth, the boards are all
/// parallel, or the options are invalid. `color` is the calibrated colour camera, `start` the
/// model the depth camera starts from (its factory model): its depth camera, color_from_depth.
DepthColorResult calibrateDepthToColor(const std::vector<DepthBoardView>& views,
                                       const PinholeCamera& color, const RgbdIntrinsics& start,
                                       const DepthColorOptions& options = {});

}  // namespace air
