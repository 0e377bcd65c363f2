// The surface stage's expected failures (design.md §3): bad input is refused with a message that
// names it; a frame without motor angles gives a result that says why, not an exception; values
// that are no measurement (NaN, inf, negative) never reach the mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "depth/surface_stage.hpp"
#include "depth_test_util.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

RigCalibration testRig() {
  RigCalibration rig;
  rig.front.depth = test::kinectV2Camera();
  return rig;
}

RgbdFrame frameOf(const cv::Mat& depth, Timestamp t = 0) {
  RgbdFrame f;
  f.depth = depth;
  f.depth_time = t;
  return f;
}

std::string messageOf(SurfaceStage& stage, const RgbdFrame& frame) {
  try {
    stage.process(frame, PanTilt{});
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(SurfaceStageErrors, BadDepthImagesAreRefusedWithTheirName) {
  SurfaceStage stage(testRig());
  const std::string empty = messageOf(stage, frameOf(cv::Mat()));
  EXPECT_NE(empty.find("surface stage front depth"), std::string::npos) << empty;
  EXPECT_NE(empty.find("empty"), std::string::npos) << empty;
  const std::string type = messageOf(stage, frameOf(cv::Mat(424, 512, CV_16UC1, cv::Scalar(1))));
  EXPECT_NE(type.find("CV_32FC1"), std::string::npos) << type;
  const std::string size = messageOf(stage, frameOf(cv::Mat(480, 640, CV_32FC1, cv::Scalar(1))));
  EXPECT_NE(size.find("640x480"), std::string::npos) << size;
  EXPECT_NE(size.find("512x424"), std::string::npos) << size;
  // Through the motor-track path too.
  MotorTrack track;
  EXPECT_THROW(stage.process(frameOf(cv::Mat()), track), InvalidInput);
}

TEST(SurfaceStageErrors, AFrameWithoutMotorAnglesSaysWhyAndHasNoMesh) {
  SurfaceStage stage(testRig());
  MotorTrack track;
  MotorReading r;
  r.time = 0;
  track.push(r);
  const cv::Mat wall = test::planeDepth(test::kinectV2Camera(), Eigen::Vector3d::UnitZ(), 2.0);
  const SurfaceResult far = stage.process(frameOf(wall, 2 * kNanosPerSecond), track);
  EXPECT_FALSE(far.ok());
  EXPECT_NE(far.failure.find("no motor reading"), std::string::npos) << far.failure;
  EXPECT_TRUE(far.mesh.empty());
  EXPECT_EQ(far.mesh.timestamp_ns, 2 * kNanosPerSecond);
  // Within reach of the reading: a mesh, stamped with the frame's time.
  const SurfaceResult near = stage.process(frameOf(wall, 10'000'000), track);
  EXPECT_TRUE(near.ok()) << near.failure;
  EXPECT_FALSE(near.mesh.empty());
  EXPECT_EQ(near.mesh.timestamp_ns, 10'000'000);
}

TEST(SurfaceStageErrors, NonMeasurementsNeverReachTheMesh) {
  cv::Mat z = test::planeDepth(test::kinectV2Camera(), Eigen::Vector3d::UnitZ(), 2.0);
  cv::RNG rng(5);
  const float bad[3] = {std::numeric_limits<float>::quiet_NaN(),
                        std::numeric_limits<float>::infinity(), -1.0f};
  for (int k = 0; k < 3000; ++k)
    z.at<float>(rng.uniform(0, z.rows), rng.uniform(0, z.cols)) = bad[k % 3];
  z(cv::Rect(100, 100, 60, 60)).setTo(std::numeric_limits<float>::quiet_NaN());
  for (bool filter : {true, false})
    for (bool fill : {true, false}) {
      SurfaceStageOptions options;
      options.filter = filter;
      options.fill = fill;
      SurfaceStage stage(testRig(), options);
      const SurfaceResult r = stage.process(frameOf(z), PanTilt{});
      ASSERT_TRUE(r.ok());
      ASSERT_FALSE(r.mesh.empty());
      for (const Eigen::Vector3f& p : r.mesh.vertices) ASSERT_TRUE(p.allFinite());
      for (const Eigen::Vector3i& t : r.mesh.triangles)
        for (int k = 0; k < 3; ++k)
          ASSERT_TRUE(t[k] >= 0 && t[k] < static_cast<int>(r.mesh.vertices.size()));
      ASSERT_EQ(r.mesh.filled.size(), r.mesh.vertices.size());
      for (int v = 0; v < r.depth.rows; ++v)
        for (int u = 0; u < r.depth.cols; ++u) ASSERT_TRUE(std::isfinite(r.depth.at<float>(v, u)));
      // The scattered bad pixels are holes the filler closes; the 60 px square is too large.
      if (fill) {
        EXPECT_GT(r.pixels_filled, 2000) << filter;
      }
      EXPECT_EQ(r.source.at<std::uint8_t>(130, 130), static_cast<std::uint8_t>(DepthSource::None));
    }
}

TEST(SurfaceStageErrors, InvalidCamerasAndOptionsNameTheField) {
  RigCalibration rig = testRig();
  rig.front.depth.fx = 0.0;
  try {
    SurfaceStage stage(rig);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("front.depth"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos) << e.what();
  }
  SurfaceStageOptions options;
  options.fill_options.max_hole_area = 0;
  try {
    SurfaceStage stage(testRig(), options);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("fill_options.max_hole_area"), std::string::npos)
        << e.what();
  }
  options = SurfaceStageOptions();
  options.mesh.edges.relative = -1.0;
  EXPECT_THROW(SurfaceStage(testRig(), options), InvalidInput);
}

}  // namespace
}  // namespace air
