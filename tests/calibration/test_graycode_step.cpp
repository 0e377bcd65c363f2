// The Gray-code wizard step driving a projector and a camera through their ports, as on a live
// rig: a projector whose image reaches the screen `lag` after show(), a camera that delivers
// frames a few periods old (its buffer). The step must wait, drop the stale frames, and capture
// exactly the images a direct capture would hold: its calibration then equals calibrateGrayCode on
// those images, bit for bit.
#include <gtest/gtest.h>

#include <deque>
#include <random>

#include "calibration/graycode_step.hpp"
#include "geometry/errors.hpp"
#include "graycode_synth.hpp"

namespace air {
namespace {

// Proportions of AIR's rig at a quarter of the pixels: the camera's pixel is ~1.7 projector
// pixels on the board, as with the 1920x1080 camera and the 1280x800 projector.
const cv::Size kCamera(640, 512);
const cv::Size kProjector(640, 400);

/// Which of the sequence's images a projector shows, recognised from 64 sample pixels.
class PatternIndex {
 public:
  explicit PatternIndex(cv::Size projector) : patterns_(graycodePatterns(projector)) {
    std::mt19937 rng(3);
    for (int i = 0; i < 64; ++i)
      samples_.emplace_back(static_cast<int>(rng() % static_cast<unsigned>(projector.width)),
                            static_cast<int>(rng() % static_cast<unsigned>(projector.height)));
  }
  int of(const cv::Mat& image) const {
    cv::Mat grey = image;
    if (image.channels() == 3) cv::extractChannel(image, grey, 0);
    for (size_t k = 0; k < patterns_.size(); ++k) {
      bool same = true;
      for (const cv::Point& p : samples_)
        same = same && grey.at<uchar>(p) == patterns_[k].at<uchar>(p);
      if (same) return static_cast<int>(k);
    }
    return -1;
  }
  size_t size() const { return patterns_.size(); }

 private:
  std::vector<cv::Mat> patterns_;
  std::vector<cv::Point> samples_;
};

/// Screen and camera on one simulated clock: show() takes effect `lag` later; the camera
/// delivers 30 Hz frames `buffer` periods after their exposure (stamped with it).
class FakeRig {
 public:
  FakeRig(double lag, int buffer) : index_(kProjector), lag_(fromSeconds(lag)), buffer_(buffer) {}

  class Projector final : public ProjectorSink {
   public:
    explicit Projector(FakeRig& rig) : rig_(rig) {}
    std::string name() const override { return "fake projector"; }
    cv::Size resolution() const override { return kProjector; }
    void show(const cv::Mat& image, Timestamp when) override {
      rig_.screen_.emplace_back(when + rig_.lag_, rig_.index_.of(image));
    }

   private:
    FakeRig& rig_;
  };

  class Camera final : public RgbdSource {
   public:
    explicit Camera(FakeRig& rig) : rig_(rig) {}
    std::string name() const override { return "fake camera"; }
    RgbdIntrinsics intrinsics() const override { return {}; }
    std::optional<RgbdFrame> grab() override { return rig_.grab(); }

   private:
    FakeRig& rig_;
  };

  /// The board pose the camera sees now: its rendered sequence, one image per pattern.
  void setPose(const GrayCodePose* pose) { pose_ = pose; }
  ManualClock& clock() { return clock_; }
  int delivered() const { return delivered_; }
  Projector projector{*this};
  Camera camera{*this};

 private:
  std::optional<RgbdFrame> grab() {
    const Timestamp period = fromSeconds(1.0 / 30.0);
    std::int64_t slot = (clock_.now() + period - 1) / period;
    if (slot <= last_slot_) slot = last_slot_ + 1;
    last_slot_ = slot;
    if (clock_.now() < slot * period) clock_.set(slot * period);
    const Timestamp exposed = std::max<std::int64_t>(0, slot - buffer_) * period;
    int showing = static_cast<int>(index_.size()) - 1;  // dark (the black image) before any show
    for (const auto& [from, k] : screen_)
      if (from <= exposed) showing = k;
    RgbdFrame f;
    f.sequence = static_cast<std::uint64_t>(delivered_++);
    f.color_time = f.depth_time = exposed;
    f.color = pose_->images.at(static_cast<size_t>(showing));
    return f;
  }

  PatternIndex index_;
  Timestamp lag_;
  int buffer_;
  ManualClock clock_;
  std::vector<std::pair<Timestamp, int>> screen_;  // (effective from, pattern index)
  const GrayCodePose* pose_ = nullptr;
  std::int64_t last_slot_ = -1;
  int delivered_ = 0;
};

class GrayCodeStepTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new testing::GrayCodeScene(testing::airLikeGrayCodeScene(kCamera, kProjector));
    scene_->albedo_samples = 2;  // enough for this test, which compares two captures
    const testing::GrayCodeRenderer renderer(*scene_);
    poses_ = new std::vector<GrayCodePose>();
    const auto truth = testing::graycodeBoardPoses(*scene_, 3);
    for (size_t i = 0; i < truth.size(); ++i)
      poses_->push_back(
          renderer.render(truth[i], "pose_" + std::to_string(i + 1), static_cast<unsigned>(i) + 7u)
              .pose);
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete poses_;
  }
  static GrayCodeStepOptions options(double latency) {
    GrayCodeStepOptions o;
    o.calibration.board = scene_->board;
    o.calibration.projector = kProjector;
    o.poses_needed = 3;
    o.latency_s = latency;
    return o;
  }
  static testing::GrayCodeScene* scene_;
  static std::vector<GrayCodePose>* poses_;
};
testing::GrayCodeScene* GrayCodeStepTest::scene_ = nullptr;
std::vector<GrayCodePose>* GrayCodeStepTest::poses_ = nullptr;

TEST_F(GrayCodeStepTest, WaitsForTheProjectorAndDropsStaleFramesThenCalibratesAsDirectly) {
  // 70 ms from show() to the screen, frames delivered 2 periods (67 ms) after exposure.
  FakeRig rig(0.07, 2);
  GrayCodeProjectorStep step(
      rig.projector, rig.camera, rig.clock(),
      [&rig](double s) { rig.clock().advance(fromSeconds(s)); }, options(0.1));
  std::vector<GrayCodePose> saved;
  step.setPoseObserver([&saved](const GrayCodePose& p) { saved.push_back(p); });
  EXPECT_NE(step.instructions().find("pose 1 of 3"), std::string::npos) << step.instructions();
  for (const GrayCodePose& pose : *poses_) {
    rig.setPose(&pose);
    const CaptureVerdict v = step.capture({});
    EXPECT_TRUE(v.accepted) << v.reason;
  }
  EXPECT_TRUE(step.readyToSolve());
  EXPECT_EQ(step.progress().accepted, 3);
  EXPECT_EQ(step.progress().rejected, 0);
  const size_t per_pose = poses_->front().images.size();
  // Each pattern's first frames were exposed before it reached the screen: dropped, not kept.
  EXPECT_GT(rig.delivered(), static_cast<int>(3 * per_pose));
  // The step kept exactly the images of each pattern, in projection order.
  ASSERT_EQ(saved.size(), 3u);
  for (size_t p = 0; p < 3; ++p) {
    ASSERT_EQ(saved[p].images.size(), per_pose);
    for (size_t i = 0; i < per_pose; ++i)
      ASSERT_EQ(cv::norm(saved[p].images[i], (*poses_)[p].images[i], cv::NORM_INF), 0.0)
          << "pose " << p << " image " << i;
  }
  RigCalibration rig_cal;
  rig_cal.front.color_from_depth.translation() = Eigen::Vector3d(-0.05, 0.0, 0.0);
  const StepReport report = step.solve(&rig_cal);
  EXPECT_TRUE(report.passed) << report.verdict;
  GrayCodeCalibrationOptions direct_options = options(0.1).calibration;
  const GrayCodeCalibration direct = calibrateGrayCode(*poses_, direct_options);
  const GrayCodeCalibration& g = step.result();
  // Same images, same decoding and fits: identical numbers.
  EXPECT_EQ(g.projector.fx, direct.projector.fx);
  EXPECT_EQ(g.projector.cy, direct.projector.cy);
  EXPECT_EQ(g.stereo_rms, direct.stereo_rms);
  EXPECT_TRUE(g.camera_from_projector.isApprox(direct.camera_from_projector, 0.0));
  // Written into the rig: the projector, and front_from_projector through color_from_depth.
  EXPECT_EQ(rig_cal.projector.fx, g.projector.fx);
  EXPECT_TRUE((rig_cal.front.color_from_depth * rig_cal.front_from_projector)
                  .isApprox(g.camera_from_projector, 1e-12));
  EXPECT_FALSE(g.camera_fixed);
  EXPECT_EQ(rig_cal.front.color.fx, g.camera.fx);  // the camera was calibrated here
}

TEST_F(GrayCodeStepTest, WithoutWaitingThePatternsAreNotDecoded) {
  // No wait and no stale-frame filter of use: each frame shows an earlier pattern.
  FakeRig rig(0.07, 2);
  GrayCodeProjectorStep step(
      rig.projector, rig.camera, rig.clock(),
      [&rig](double s) { rig.clock().advance(fromSeconds(s)); }, options(0.0));
  rig.setPose(&poses_->front());
  const CaptureVerdict v = step.capture({});
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("pose_01"), std::string::npos) << v.reason;
  EXPECT_EQ(step.progress().rejected, 1);
  RigCalibration untouched;
  EXPECT_THROW(step.solve(&untouched), InvalidInput);  // nothing usable: refused
  EXPECT_EQ(untouched.projector.fx, RigCalibration().projector.fx);
}

TEST_F(GrayCodeStepTest, ACameraThatNeverCatchesUpIsADeviceError) {
  class Stuck final : public RgbdSource {
   public:
    explicit Stuck(const GrayCodePose& pose) : pose_(pose) {}
    std::string name() const override { return "stuck camera"; }
    RgbdIntrinsics intrinsics() const override { return {}; }
    std::optional<RgbdFrame> grab() override {
      RgbdFrame f;
      f.color = pose_.images.front();
      f.color_time = 0;  // always the same old frame
      return f;
    }

   private:
    const GrayCodePose& pose_;
  };
  FakeRig rig(0.0, 0);
  Stuck stuck(poses_->front());
  GrayCodeStepOptions o = options(0.05);
  o.max_stale_frames = 5;
  GrayCodeProjectorStep step(
      rig.projector, stuck, rig.clock(), [&rig](double s) { rig.clock().advance(fromSeconds(s)); },
      o);
  try {
    step.capture({});
    FAIL() << "no DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("stuck camera"), std::string::npos) << e.what();
  }
}

TEST_F(GrayCodeStepTest, RefusesAProjectorOfAnotherSize) {
  FakeRig rig(0.0, 0);
  GrayCodeStepOptions o = options(0.1);
  o.calibration.projector = cv::Size(1280, 800);
  EXPECT_THROW(GrayCodeProjectorStep(rig.projector, rig.camera, rig.clock(), nullptr, o),
               InvalidInput);
}

}  // namespace
}  // namespace air
