// The recording round trip on what the virtual rig's cameras really produce (sensor noise,
// dropouts, flying pixels, a moving platform): 30 frames of front and rear plus motors, played
// back exactly and re-recorded byte for byte.
#include <gtest/gtest.h>

#include <cmath>

#include "recording/format.hpp"
#include "recording/player.hpp"
#include "recording/recorder.hpp"
#include "recording_test_util.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"

namespace air::rec {
namespace {

using testing::TempDir;

constexpr int kFrames = 30;

TEST(RecordingVirtualRig, ThirtyFramesRoundTripExactlyAndReRecordIdentically) {
  sim::SceneDescription scene = sim::loadScene("room");
  // Quarter-resolution color keeps the test quick; the recording path does not depend on size.
  scene.truth.front.color = scene.truth.front.color.scaled(0.25);
  scene.truth.rear.color = scene.truth.rear.color.scaled(0.5);
  sim::VirtualRig rig(scene, 11);
  TempDir tmp("vrig");
  const std::string first = tmp / "first";

  std::vector<RgbdFrame> front, rear;
  std::vector<MotorReading> motors;
  {
    Recorder rec(first);
    rec.addCamera("front", rig.front().name(), rig.front().intrinsics());
    rec.addCamera("rear", rig.rear().name(), rig.rear().intrinsics());
    rec.saveRig(rig.truth());
    for (int i = 0; i < kFrames; ++i) {
      rig.motors().command(0.4 * std::sin(0.2 * i), 0.05);
      front.push_back(*rig.front().grab());
      rec.write("front", front.back());
      rear.push_back(*rig.rear().grab());
      rec.write("rear", rear.back());
      const MotorReading m = rig.motors().read();
      if (motors.empty() || m.time > motors.back().time) {
        motors.push_back(m);
        rec.writeMotors(m);
      }
    }
    rec.finish();
  }
  // The rig's own frames must carry something to compare: depth with holes and values.
  ASSERT_GT(cv::countNonZero(front[0].depth > 0.0f), 0);

  const Player player(first);
  for (const auto& [name, frames] :
       {std::make_pair("front", &front), std::make_pair("rear", &rear)}) {
    SCOPED_TRACE(name);
    auto src = player.camera(name);
    for (const RgbdFrame& want : *frames) {
      const auto got = src->grab();
      ASSERT_TRUE(got);
      EXPECT_EQ(got->sequence, want.sequence);
      EXPECT_EQ(got->depth_time, want.depth_time);
      EXPECT_EQ(got->color_time, want.color_time);
      // Exact: the played depth is the documented quantization of the recorded one.
      const cv::Mat expected = dequantizeDepth(quantizeDepth(want.depth));
      EXPECT_EQ(cv::countNonZero(got->depth != expected), 0);
      EXPECT_EQ(cv::norm(got->color, want.color, cv::NORM_INF), 0.0);
    }
    EXPECT_FALSE(src->grab());
  }
  ASSERT_EQ(player.motors().size(), motors.size());
  EXPECT_GT(motors.size(), static_cast<std::size_t>(kFrames) / 2);
  bool any_moving = false;
  for (std::size_t i = 0; i < motors.size(); ++i) {
    EXPECT_EQ(player.motors()[i].time, motors[i].time);
    EXPECT_EQ(player.motors()[i].pan, motors[i].pan);
    EXPECT_EQ(player.motors()[i].tilt, motors[i].tilt);
    any_moving = any_moving || motors[i].moving;
  }
  EXPECT_TRUE(any_moving) << "the sweep must move the platform during the recording";

  // Re-record the playback: every file byte-identical.
  const std::string second = tmp / "second";
  {
    Recorder rec(second, RecorderOptions{false, player.manifest().creator,
                                         player.manifest().description, 3});
    for (const CameraEntry& c : player.manifest().cameras)
      rec.addCamera(c.name, c.source, c.intrinsics);
    rec.copyRig(player.rigPath());
    for (const std::string& name : player.cameraNames()) {
      auto src = player.camera(name);
      while (auto f = src->grab()) rec.write(name, *f);
    }
    for (const MotorReading& m : player.motors()) rec.writeMotors(m);
    rec.finish();
  }
  EXPECT_EQ(testing::expectIdenticalTrees(first, second), 2u * (2u * kFrames + 3u) + 3u);
}

}  // namespace
}  // namespace air::rec
