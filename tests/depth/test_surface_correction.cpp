// The surface stage takes the front depth camera's range bias (rig.yaml
// front.depth_correction) out of every frame before anything else reads it: a wall whose depth
// wiggles with range comes out flat.
#include <gtest/gtest.h>

#include <cmath>

#include "depth/surface_stage.hpp"
#include "depth_test_util.hpp"

namespace air {
namespace {

TEST(SurfaceStageCorrection, AWigglingWallComesOutFlat) {
  RigCalibration rig;
  rig.front.depth = test::kinectV2Camera();
  DepthCorrection& c = rig.front.depth_correction;
  c.period_m = 0.4684;
  c.harmonics_mm = {1.0, 2.3, 0.0, 0.0};  // 2.5 mm, a Kinect v2's wiggling
  c.z_min = 0.8;
  c.z_max = 3.0;
  // A wall turned 40 deg about the vertical: its depth spans 1.4-2.6 m across the image, so
  // the bias changes sign across it several times.
  const Eigen::Vector3d n = Eigen::Vector3d(std::sin(0.7), 0.0, std::cos(0.7));
  const cv::Mat truth = test::planeDepth(rig.front.depth, n, 1.5);
  cv::Mat measured = truth.clone();
  for (int v = 0; v < measured.rows; ++v)
    for (int u = 0; u < measured.cols; ++u) {
      float& z = measured.at<float>(v, u);
      if (z > 0.0f) z += static_cast<float>(c.biasAt(static_cast<double>(z)));
    }
  RgbdFrame frame;
  frame.depth = measured;
  SurfaceStageOptions options;
  options.filter = options.fill = options.fusion = false;
  const cv::Mat valid = (truth > 0.5f) & (truth < 3.0f);
  {
    SurfaceStage stage(rig, options);
    const SurfaceResult r = stage.process(frame, PanTilt{});
    ASSERT_TRUE(r.ok());
    // What is left: the bias taken at the measured rather than the true depth, up to 2.5 mm
    // off: at most 2.5 mm x the wiggle's steepest slope (2.5 mm x 2 pi / 0.468 m = 0.034),
    // 85 um, and about a third of that RMS.
    EXPECT_LT(test::rmsOver(r.depth, truth, valid), 4e-5);
  }
  RigCalibration plain = rig;
  plain.front.depth_correction = DepthCorrection();
  SurfaceStage stage(plain, options);
  const SurfaceResult r = stage.process(frame, PanTilt{});
  EXPECT_GT(test::rmsOver(r.depth, truth, valid), 1.5e-3);  // the wiggle, 2.5 mm / sqrt 2
}

}  // namespace
}  // namespace air
