// The projector step's projected chessboards on the calibration scene's wall, at the step's own
// poses: where their corners are found in the front colour image against where the truth puts
// them (the projector's pixel cast onto the wall, seen by the true colour camera), and what the
// Kimura fit makes of them with the wall's true geometry (so only the corners' error counts).
// The wall is shaded by the projector's fall-off over its 2.6-3.2 m and the camera's vignetting;
// found on the raw image the corners move with the shading by a few hundredths of a pixel, which
// the fit turns into its weakest direction, the focal length against the distance along the
// projector's axis. Found on the image normalised by a white and a black projection
// (normalisedProjection, what the step does), they do not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "calibration/calibration_steps.hpp"
#include "calibration/chessboard.hpp"
#include "calibration/projector_calibration.hpp"
#include "geometry/pose.hpp"
#include "sim/scene.hpp"
#include "sim/sim_calibration.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/world.hpp"

namespace air {
namespace {

struct KimuraFromCorners {
  double fx_pct = 0.0;          ///< signed focal length error
  double axis_mm = 0.0;         ///< the projector's error along its axis, in the colour frame
  double worst_shift_px = 0.0;  ///< the largest mean offset of a view's corners
};

// Both kinds of detection on the same captures (seed 1), one Kimura fit each.
void measure(KimuraFromCorners* raw, KimuraFromCorners* normalised) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  sim::VirtualRig rig(sim::loadScene("calibration"), 1);
  for (size_t b = 0; b < rig.scene().boards.size(); ++b) rig.setBoardPose(static_cast<int>(b), -1);
  const RigCalibration& truth = rig.truth();
  const cv::Size size = rig.projector().resolution();
  std::vector<ProjectorView> views[2];
  KimuraFromCorners* out[2] = {raw, normalised};
  auto shown = [&](const cv::Mat& img) {
    rig.projector().show(img, rig.now());
    rig.advance(0.5);
    auto f = rig.front().grab();
    EXPECT_TRUE(f.has_value());
    return f ? f->color : cv::Mat();
  };
  for (const PanTilt& p : sim::defaultSimCalibrationOptions().projector_poses) {
    rig.motors().command(p.pan, p.tilt, 0.0);
    rig.advance(2.0);
    const cv::Mat white = shown(cv::Mat(size, CV_8UC3, cv::Scalar::all(255)));
    const cv::Mat black = shown(cv::Mat(size, CV_8UC3, cv::Scalar::all(0)));
    const Eigen::Isometry3d front_from_world = rig.trueWorldFromFront().inverse();
    const Eigen::Isometry3d front_from_proj = truth.front_from_projector;
    const Eigen::Isometry3d front_from_color = truth.front.color_from_depth.inverse();
    for (const cv::Size inner : {cv::Size(9, 6), cv::Size(13, 8)}) {
      std::vector<cv::Point2f> proj;
      const cv::Mat image = shown(projectorChessboard(size, inner.width, inner.height, &proj));
      // The truth: the projector's rays onto the wall.
      std::vector<sim::Ray> rays(proj.size());
      const Eigen::Isometry3d world_from_proj = front_from_world.inverse() * front_from_proj;
      for (size_t i = 0; i < proj.size(); ++i) {
        rays[i].origin = world_from_proj.translation().cast<float>();
        rays[i].direction =
            (world_from_proj.linear() * truth.projector.rayThrough({proj[i].x, proj[i].y}))
                .cast<float>();
      }
      std::vector<sim::Hit> hits(rays.size());
      rig.world().intersectGeometry(rays.data(), hits.data(), rays.size());
      BoardSpec spec;
      spec.cols = inner.width;
      spec.rows = inner.height;
      for (int k = 0; k < 2; ++k) {
        const BoardDetection d =
            detectBoard(k == 0 ? image : normalisedProjection(image, white, black), spec);
        ASSERT_TRUE(d.found) << d.reason;
        ProjectorView v;
        Eigen::Vector2d shift = Eigen::Vector2d::Zero();
        for (size_t i = 0; i < proj.size(); ++i) {
          ASSERT_TRUE(hits[i].valid);
          const Eigen::Vector3d pf = front_from_world * hits[i].point.cast<double>();
          const Eigen::Vector2d at = truth.front.color.project(truth.front.color_from_depth * pf);
          shift += Eigen::Vector2d(d.corners[i].x, d.corners[i].y) - at;
          // The found corner's colour ray onto the true wall.
          const Eigen::Vector3d ray =
              front_from_color.linear() *
              truth.front.color.rayThrough({d.corners[i].x, d.corners[i].y});
          const Eigen::Vector3d o = front_from_color.translation();
          const Eigen::Vector3d n = front_from_world.linear() * hits[i].normal.cast<double>();
          v.projector_points.push_back(proj[i]);
          v.front_points.push_back(o + ray * (n.dot(pf - o) / n.dot(ray)));
        }
        out[k]->worst_shift_px =
            std::max(out[k]->worst_shift_px, shift.norm() / static_cast<double>(proj.size()));
        views[k].push_back(v);
      }
    }
  }
  for (int k = 0; k < 2; ++k) {
    const ProjectorCalibrationResult r = calibrateProjector(views[k], size);
    out[k]->fx_pct = 100.0 * (r.projector.fx / truth.projector.fx - 1.0);
    // The projector's position error along its own axis.
    const Eigen::Vector3d e =
        r.front_from_projector.translation() - truth.front_from_projector.translation();
    out[k]->axis_mm = 1000.0 * (truth.front_from_projector.linear().col(2).dot(e));
    std::printf("%s: fx %+.4f %%, along the axis %+.2f mm, worst view shift %.3f px\n",
                k == 0 ? "raw image" : "normalised", out[k]->fx_pct, out[k]->axis_mm,
                out[k]->worst_shift_px);
  }
}

// Measured at seed 1: raw fx +0.14 %, -3.6 mm along the axis; normalised -0.009 %, +0.2 mm. The
// raw figures are asserted too: they are what the normalisation is for (the shading is there).
// Limits: the end to end at 2 m (1 px) allows the projector's axis 1 mm (0.05 % of fx).
TEST(ProjectedCorners, ShadingIsDividedOutOfTheProjectedCorners) {
  KimuraFromCorners raw, normalised;
  measure(&raw, &normalised);
  EXPECT_GT(std::abs(raw.fx_pct), 0.08);
  EXPECT_LT(std::abs(normalised.fx_pct), 0.03);
  EXPECT_LT(std::abs(normalised.axis_mm), 1.0);
  EXPECT_LT(normalised.worst_shift_px, 0.05);
}

}  // namespace
}  // namespace air
