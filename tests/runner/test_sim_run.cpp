// `air run --sim` as a library: the whole loop on the virtual rig (sensors, motors, head, both
// passes, the projector image fed back into the virtual world), checked against the scene's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "calibration/rig_comparison.hpp"
#include "geometry/errors.hpp"
#include "runner/sim_run.hpp"
#include "sim/scene.hpp"

namespace air::sim {
namespace {

namespace fs = std::filesystem;

class SimRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0); }
};

const StageStats& stage(const SimRunReport& r, const std::string& name) {
  for (const auto& [n, s] : r.stages)
    if (n == name) return s;
  throw std::runtime_error("no stage " + name);
}

// The living room: a person walks behind the rig. The tracker learns the background over its
// first frames, then finds the user; every frame projects content; the tracked eye follows the
// person's true eye.
TEST_F(SimRun, TheLivingRoomLoopTracksTheUserAndProjectsEveryFrame) {
  const fs::path dir = fs::temp_directory_path() / "air_test_sim_run";
  fs::remove_all(dir);
  SimRunOptions o;
  o.frames = 45;  // 30 background frames, then the user
  o.out_dir = dir.string();
  o.save_every = 10;
  int with_user = 0;
  int observed = 0;
  o.on_frame = [&](int, const FrameOutput& out, const cv::Mat* view) {
    if (out.viewer.live) ++with_user;
    if (view != nullptr) ++observed;
    return true;
  };
  const SimRunReport r = runSimulation(o);
  EXPECT_EQ(r.frames, 45);
  // Every frame shows content but one: on the frame the user is acquired the view switches from
  // the default eye to the user's and fades in from black.
  EXPECT_GE(r.frames_with_image, 44);
  EXPECT_EQ(observed, 0);  // the observer is off unless asked for
  // Learning takes 30 frames; the tracker then confirms the person within a few frames.
  EXPECT_GE(with_user, 8);
  ASSERT_FALSE(r.statuses.empty());
  EXPECT_EQ(r.statuses.front(), "no user tracked yet");
  // The tracked eye against the walking person's true eye: the tracking issue's 1 cm, with room
  // for the frames right after acquisition (the filter is still converging).
  EXPECT_LT(r.eye_rms_m, 0.02);
  EXPECT_EQ(r.saved.size(), 5u);  // frames 0, 10, 20, 30, 40
  for (const std::string& f : r.saved) EXPECT_TRUE(fs::exists(f)) << f;
  for (const char* s : {"sensors", "surface", "head", "content", "correction", "total"})
    EXPECT_GT(stage(r, s).median_ms, 0.0) << s;
  EXPECT_GE(stage(r, "total").max_ms, stage(r, "total").median_ms);
  EXPECT_GT(r.frames_per_second, 0.0);
  fs::remove_all(dir);
}

// `air run --sim --rig rig.yaml`: the tracked eye is in the calibrated rig's world, which is not
// the scene's (its gauge is the front depth camera at commanded pan = tilt = 0); the report's eye
// error is taken in that world. The true rig re-expressed in that gauge (what a perfect
// calibration gives) tracks as well as the scene's own rig; compared in the scene's world, the
// error read the worlds' difference besides.
TEST_F(SimRun, TheEyeErrorOfACalibratedRigIsTakenInItsOwnWorld) {
  SimRunOptions o;
  o.scene = "tracking_walk";  // the calibration scene's physical rig, its axes' offsets not zero
  o.frames = 45;              // 30 background frames, then the user
  const SimRunReport own = runSimulation(o);
  const RigCalibration truth = loadScene(o.scene).truth;
  o.rig = inCommandedZeroGauge(truth);
  const SimRunReport calibrated = runSimulation(o);
  // The two worlds differ by the axes' offsets (1.5 and -1.2 deg): a point 2 m ahead of the rig
  // lies centimetres apart in them ...
  const Eigen::Isometry3d believed_from_scene = believedFromScene(*o.rig, truth);
  const Eigen::Vector3d ahead(0.0, 0.0, 2.0);
  const double apart = (believed_from_scene * ahead - ahead).norm();
  std::printf("[ figures  ] a point 2 m ahead is %.0f mm apart in the two worlds; eye RMS %.1f mm "
              "(the scene's rig), %.1f mm (in the gauge)\n",
              apart * 1e3, own.eye_rms_m * 1e3, calibrated.eye_rms_m * 1e3);
  EXPECT_GT(apart, 0.03);
  // ... and the eye error does not see it: the same error as with the scene's own rig, within the
  // filter's own noise (the depth readings that place the gauge differ by their noise).
  EXPECT_NEAR(calibrated.eye_rms_m, own.eye_rms_m, 0.005);
  EXPECT_LT(calibrated.eye_rms_m, 0.025);
}

// With the observer on, the user's view shows the projection: the projected checkerboard makes
// the view differ from the unlit room.
TEST_F(SimRun, TheObserverSeesTheProjection) {
  SimRunOptions o;
  o.scene = "eval_flat_wall";
  o.frames = 2;
  o.observer = true;
  o.pipeline.content = ContentKind::Checker;
  cv::Mat last;
  o.on_frame = [&](int, const FrameOutput&, const cv::Mat* view) {
    if (view != nullptr) last = view->clone();
    return true;
  };
  const SimRunReport r = runSimulation(o);
  ASSERT_FALSE(last.empty());
  EXPECT_GT(stage(r, "observer").median_ms, 0.0);
  // The checkerboard's dark and light squares: a wide spread of grey levels where the plain
  // wall under ambient light alone is nearly uniform.
  cv::Mat grey;
  cv::cvtColor(last, grey, cv::COLOR_BGR2GRAY);
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(grey(cv::Rect(grey.cols / 4, grey.rows / 4, grey.cols / 2, grey.rows / 2)), &lo,
                &hi);
  EXPECT_GT(hi - lo, 80.0);
}

TEST_F(SimRun, BadOptionsAreRefusedByName) {
  SimRunOptions o;
  o.frames = 0;
  try {
    runSimulation(o);
    FAIL() << "frames 0 accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("--frames"), std::string::npos) << e.what();
  }
  o.frames = 1;
  o.scene = "no_such_scene";
  try {
    runSimulation(o);
    FAIL() << "an unknown scene accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_scene"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace air::sim
