#pragma once
// What a calibration learns about a printed board besides the cameras: its shape out of its plane
// and where its corners were really printed. A printed chessboard is neither flat (a bow of about
// a millimetre over A3-A2) nor printed exactly (a laser printer's dot, toner spread, the paper's
// feed and stretch: about 0.1 mm per corner), and a calibration that takes it as the nominal grid
// bends its cameras to meet the print (Strobl & Hirzinger, "More accurate pinhole camera
// calibration with imperfect planar target", ICCV Workshops 2011; Albarelli, Rodola & Torsello,
// "Robust camera calibration using inaccurate targets", BMVC 2010). The board's geometry is
// estimated with the board's poses in one Ceres problem, the cameras free (the intrinsics step)
// or held (every later step that sees a board): a smooth shape z(xi, eta) of four terms and every
// corner released in the board's plane under a Gaussian prior of the print's accuracy (OpenCV's
// calibrateCameraRO releases points too, fixing three of them for the gauge; here the offsets'
// mean shift, turn and scale are held at zero and go into the poses).
#include <array>
#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/camera_projection.hpp"
#include "geometry/pinhole_camera.hpp"

namespace air {

/// A board's face out of its plane: z = a xi^2 + b eta^2 + c xi eta + d xi^2 eta^2, xi and eta
/// running -1 to 1 over the corner grid (bows along and across, a twist, a dome).
struct BoardShape {
  std::array<double, 4> terms{};
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;  ///< the corner grid's extent, board metres
  double xi(double x) const { return (2.0 * x - x0 - x1) / (x1 - x0); }
  double eta(double y) const { return (2.0 * y - y0 - y1) / (y1 - y0); }
  double z(double x, double y) const {
    const double a = xi(x), b = eta(y);
    return terms[0] * a * a + terms[1] * b * b + terms[2] * a * b + terms[3] * a * a * b * b;
  }
};

/// A board as estimated: its shape and each corner's print offset (in its plane, metres).
struct BoardGeometry {
  BoardShape shape;
  std::vector<cv::Point3f> nominal;  ///< the board points the views saw (as BoardSpec gives them)
  std::vector<cv::Point2f> offsets;  ///< parallel to nominal; empty when the print was not released
  int views = 0;                     ///< how many views it was estimated from

  bool empty() const { return nominal.empty(); }
  bool released() const { return !offsets.empty(); }
  /// Where the board puts a nominal point (as is when it is not one of `nominal`).
  cv::Point3f point(const cv::Point3f& nominal_point) const;
  std::vector<cv::Point3f> apply(const std::vector<cv::Point3f>& nominal_points) const;
  /// The print offsets' RMS and largest length (metres; 0 when not released).
  double printRms() const;
  double printMax() const;
  /// The largest distance of the shaped corners from their best-fit plane (metres).
  double flatnessMax() const;
  double flatnessRms() const;
  /// One line for a report: "0.62 mm out of flat, print 0.11 mm RMS (0.31 max) over 54 corners".
  std::string summary() const;
};

// ------------------------------------------------------------------ the joint fit

/// A camera in a board fit: fx fy cx cy and OpenCV's 12 coefficients; `free` makes it estimated.
struct BoardFitCamera {
  std::array<double, 4> k{};
  std::array<double, kDistortionTerms> d{};
  bool free = false;
  std::vector<int> unused_terms;  ///< held at their values (a SubsetManifold) when free
  double thin_prism_sigma = 0.0;  ///< > 0 and free: a Gaussian prior on s1..s4 (ThinPrismPrior)
  static BoardFitCamera held(const PinholeCamera& camera);
};

/// One view of the board: the camera that saw it, its corners and the board's pose in that
/// camera (camera_from_board as angle-axis and translation; a start in, the estimate out).
struct BoardFitView {
  std::size_t camera = 0;
  const std::vector<cv::Point2f>* image_points = nullptr;
  const std::vector<cv::Point3f>* object_points = nullptr;
  std::array<double, 6> pose{};
  double rms_px = 0.0;  ///< out: sqrt of the mean squared corner distance
};

struct BoardFitOptions {
  bool estimate_shape = true;
  /// Release every corner in the board's plane under a prior of print_sigma_m per axis.
  bool release_points = true;
  /// The print's accuracy the prior assumes. 0.2 mm is about twice what a good laser print on
  /// rigid backing achieves (0.042 mm dots at 600 dpi, toner spread and the paper's feed and
  /// stretch as much again): wide enough that the data decides where views are many.
  double print_sigma_m = 2e-4;
  /// Hold the released corners off the grid's smooth deformations as a whole (a linearised
  /// homography), which trade against a free lens, instead of only off its similarity (the
  /// poses' gauge: a shift, turn and scale of the whole print), which is always held.
  bool hold_smooth_part = false;
  /// > 0: a Gaussian prior on the shape terms, for fits whose views cannot see the shape (one
  /// board seen from a turning platform: the camera hardly moves). A board on a plate is flat to
  /// about a millimetre. 0: none (the intrinsics step, whose views see it from everywhere).
  double shape_sigma_m = 1e-3;
};

struct BoardFitResult {
  BoardGeometry geometry;
  double rms_px = 0.0;    ///< over all corners, with the estimated board
  double noise_px = 0.0;  ///< the corners' noise the priors were weighted by
  bool usable = false;    ///< false: Ceres failed; nothing was changed
};

/// The joint fit: each view's pose, the board's shape and released corners, and the free cameras.
/// The priors are in the corners' units: weight = the corners' noise / the prior's sigma, the
/// noise taken from the fit's own residuals (a first solve, then the final one), so a board whose
/// print raises the residuals does not strengthen the priors. Cameras and views are updated in
/// place when usable.
BoardFitResult fitBoard(std::vector<BoardFitCamera>& cameras, std::vector<BoardFitView>& views,
                        const BoardFitOptions& options);

/// A board's geometry from views by calibrated cameras (held): the poses by solvePnP, then
/// fitBoard. A view of fewer than 6 corners is skipped; `min_views` usable views or the board
/// stays nominal (an empty geometry). Throws nothing.
struct CameraBoardView {
  const PinholeCamera* camera = nullptr;
  const std::vector<cv::Point2f>* image_points = nullptr;
  const std::vector<cv::Point3f>* object_points = nullptr;
};
BoardGeometry estimateBoardGeometry(const std::vector<CameraBoardView>& views,
                                    const BoardFitOptions& options, int min_views = 6);

}  // namespace air
