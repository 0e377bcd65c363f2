#pragma once
// Projector calibration after Kimura et al. (the paper's method): the projector shows chessboards
// of several sizes on several planes; their corners are found in the front color image and lifted
// to 3D with the depth camera (a plane fitted to the depth around each corner — never a single
// depth pixel). With 3D points in the front frame and the pattern's own corner pixels, the
// projector is an inverse camera: s x_proj = A_proj T_front->proj P_front (paper eq. 3).
// Because the projector rides with the front camera, all views share one front_from_projector,
// and turning the platform gives non-coplanar views of one flat wall.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.hpp"
#include "ports/frames.hpp"

namespace air {

/// One projected pattern seen once: corners in projector pixels with their 3D points (front frame).
struct ProjectorView {
  std::string label;
  std::vector<cv::Point2f> projector_points;
  std::vector<Eigen::Vector3d> front_points;
};

struct ProjectorCalibrationOptions {
  bool estimate_k3 = false;
  /// The thin-prism terms s1..s4 too (OpenCV's 12-coefficient model, k4..k6 zero), under a
  /// Gaussian prior of thin_prism_sigma each (camera_projection.hpp's ThinPrismPrior). A
  /// projection lens is decentred and tilted like a camera's (Weng et al., PAMI 1992), but from a
  /// lens-shifted projector's image (all on one side of its axis) the terms are first order a
  /// change of focal length, principal point and pose: freed, they put the rotation 0.4 deg off
  /// on views that fit it to 0.1 deg without them, and under the prior they gain nothing
  /// (tests/calibration/test_projector_rear.cpp). Off by default: held at zero.
  bool estimate_thin_prism = false;
  double thin_prism_sigma = 1e-3;
  /// Views whose plane normals all lie within this angle of each other are coplanar: refused.
  double min_normal_spread_deg = 5.0;
  int min_views = 3;
};

struct ProjectorCalibrationResult {
  PinholeCamera projector;
  Eigen::Isometry3d front_from_projector = Eigen::Isometry3d::Identity();
  double rms_px = 0.0;
  std::vector<double> per_view_rms_px;
  /// Per corner: projector pixel and its residual vector, for an error map.
  std::vector<cv::Point2f> residual_at;
  std::vector<cv::Point2f> residual;
};

/// Throws InvalidInput for too few views, or views that are all (nearly) coplanar.
ProjectorCalibrationResult calibrateProjector(const std::vector<ProjectorView>& views,
                                              cv::Size projector_size,
                                              const ProjectorCalibrationOptions& options = {});

/// A projected pattern as the camera sees it with the surface's shading divided out: per pixel
/// (I - black) / (white - black) in linear light, from the camera's images of the pattern and of
/// an all-white and an all-black projection at the same pose (the camera's 8-bit encoding undone
/// with `camera_gamma`; 2.2 is sRGB's to within a few per cent), as an 8-bit grey image. The
/// ambient light, the surface's albedo, the projector's fall-off with distance and the camera's
/// vignetting all multiply or add to the pattern alike and go; a chessboard detector then sees a
/// pattern of uniform contrast. Found on the raw image, the projected corners moved with the
/// shading across an oblique wall by a few hundredths of a pixel, which the projector's focal
/// length and its distance along its axis (the Kimura fit's weakest direction) take up: 0.14 %
/// and 3.6 mm on the calibration scene, against 0.01 % and 0.2 mm normalised
/// (ProjectedCorners tests). Pixels the projector barely lights (white - black under
/// `min_contrast` of the 99th percentile) come out mid-grey; `lit_fraction` receives the share of
/// pixels above it. All three images of one size and type (CV_8UC3 or CV_8UC1).
cv::Mat normalisedProjection(const cv::Mat& image, const cv::Mat& white, const cv::Mat& black,
                             double camera_gamma = 2.2, double min_contrast = 0.05,
                             double* lit_fraction = nullptr);

/// The 3D point (front depth frame) of a corner found in the front color image: the depth pixels
/// that land within `radius_px` of it in the color image get a plane fitted (with outliers
/// dropped); the color ray through the corner meets that plane. False when too few valid depth
/// pixels surround the corner or the fit is poor (residual RMS above `max_rms_m`).
bool cornerPointFromDepth(const cv::Point2f& color_corner, const cv::Mat& depth,
                          const RgbdIntrinsics& camera, Eigen::Vector3d* point_front,
                          double radius_px = 12.0, double max_rms_m = 0.01);

}  // namespace air
