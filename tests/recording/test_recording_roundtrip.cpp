// Record -> play -> re-record with a synthetic two-camera rig: played frames equal the recorded
// ones after the documented depth quantization (exactly), timestamps survive bit for bit, and a
// re-recording of the playback is byte-identical in every file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "geometry/errors.hpp"
#include "recording/player.hpp"
#include "recording/recorder.hpp"
#include "recording_test_util.hpp"

namespace air::rec {
namespace {

using testing::SyntheticSource;
using testing::TempDir;
namespace fs = std::filesystem;

constexpr int kFrames = 30;

// The quantization the recording format documents (16-bit PNG, 5000 per metre, round half away
// from zero, invalid and out-of-range -> 0), written out independently of format.cpp.
float expectedPlayback(float d) {
  if (!(d > 0.0f)) return 0.0f;
  const long q = std::lround(static_cast<double>(d) * 5000.0);
  if (q <= 0 || q > 65535) return 0.0f;
  return static_cast<float>(static_cast<double>(q) / 5000.0);
}

RigCalibration someRig() {
  RigCalibration rig;
  rig.front.depth = PinholeCamera::fromFov(64, 48, 70.0);
  rig.front.color = PinholeCamera::fromFov(96, 54, 84.0);
  rig.rear = rig.front;
  rig.projector = PinholeCamera::fromFov(128, 80, 30.0);
  rig.projector.cy = 80 * 0.95;
  rig.motors.pan.point = Eigen::Vector3d(0.01, 0.02, -0.03);
  rig.motors.tilt.gain = 1.02;
  rig.residuals["projector_rms_px"] = 0.21;
  rig.source = "test rig";
  return rig;
}

struct Recorded {
  std::vector<RgbdFrame> front, rear;
  std::vector<MotorReading> motors;
};

// 30 frames of both cameras plus motor readings, with a pan sweep (moving) then a hold.
Recorded recordSynthetic(const std::string& folder) {
  SyntheticSource front("synthetic front", {64, 48}, {96, 54}, 7, 1'000'000'123, 33'333'333);
  SyntheticSource rear("synthetic rear", {40, 30}, {40, 30}, 8, 1'000'010'000, 33'366'000);
  Recorder rec(folder, RecorderOptions{false, "air test", "synthetic round trip", 3});
  rec.addCamera("front", front.name(), front.intrinsics());
  rec.addCamera("rear", rear.name(), rear.intrinsics());
  rec.saveRig(someRig());
  Recorded out;
  for (int i = 0; i < kFrames; ++i) {
    out.front.push_back(*front.grab());
    out.rear.push_back(*rear.grab());
    rec.write("front", out.front.back());
    rec.write("rear", out.rear.back());
    MotorReading m;
    m.time = out.front.back().depth_time;
    m.pan = 0.3 * std::sin(0.1 * i) + 1e-17 * i;  // digits that a short format would lose
    m.tilt = -0.1 + 1.0 / 3.0 * (i > 20 ? 0.0 : 0.01 * i);
    m.moving = i <= 20;
    out.motors.push_back(m);
    rec.writeMotors(m);
  }
  const Manifest man = rec.finish();
  EXPECT_EQ(man.cameras.size(), 2u);
  EXPECT_EQ(man.motor_readings, static_cast<std::size_t>(kFrames));
  return out;
}

void expectFramesEqual(const RgbdFrame& recorded, const RgbdFrame& played) {
  EXPECT_EQ(played.sequence, recorded.sequence);
  EXPECT_EQ(played.depth_time, recorded.depth_time);  // exact ns
  EXPECT_EQ(played.color_time, recorded.color_time);
  ASSERT_EQ(played.depth.type(), CV_32FC1);
  ASSERT_EQ(played.depth.size(), recorded.depth.size());
  int mismatches = 0;
  for (int r = 0; r < recorded.depth.rows; ++r)
    for (int c = 0; c < recorded.depth.cols; ++c) {
      const float want = expectedPlayback(recorded.depth.at<float>(r, c));
      const float got = played.depth.at<float>(r, c);
      // Exact: playback is defined as the quantized value, bit for bit.
      if (got != want) ++mismatches;
      // And the quantization error is at most half a unit (0.1 mm) where the depth is kept.
      if (want > 0.0f) {
        const double err = std::abs(static_cast<double>(got) -
                                    static_cast<double>(recorded.depth.at<float>(r, c)));
        EXPECT_LE(err, 0.5 / 5000.0 + 1e-6);  // + half a float ulp of the played value at 13 m
      }
    }
  EXPECT_EQ(mismatches, 0);
  ASSERT_EQ(played.color.type(), CV_8UC3);
  ASSERT_EQ(played.color.size(), recorded.color.size());
  EXPECT_EQ(cv::norm(played.color, recorded.color, cv::NORM_INF), 0.0);
}

TEST(RecordingRoundTrip, PlaybackEqualsRecordingAfterQuantization) {
  TempDir tmp("roundtrip");
  const std::string folder = tmp / "rec";
  const Recorded rec = recordSynthetic(folder);

  const Player player(folder);
  EXPECT_EQ(player.manifest().creator, "air test");
  EXPECT_EQ(player.manifest().description, "synthetic round trip");
  ASSERT_EQ(player.cameraNames(), (std::vector<std::string>{"front", "rear"}));
  const auto& front_entry = *player.manifest().findCamera("front");
  EXPECT_EQ(front_entry.source, "synthetic front");
  EXPECT_EQ(front_entry.frames, static_cast<std::size_t>(kFrames));
  // Intrinsics come back bit for bit (all digits are written).
  SyntheticSource ref("x", {64, 48}, {96, 54}, 7, 0, 1);
  EXPECT_EQ(front_entry.intrinsics.depth.fx, ref.intrinsics().depth.fx);
  EXPECT_EQ(front_entry.intrinsics.depth.dist, ref.intrinsics().depth.dist);
  EXPECT_TRUE(front_entry.intrinsics.color_from_depth.matrix() ==
              ref.intrinsics().color_from_depth.matrix());

  for (const auto& [name, frames] :
       {std::make_pair("front", &rec.front), std::make_pair("rear", &rec.rear)}) {
    SCOPED_TRACE(name);
    auto src = player.camera(name);
    EXPECT_NE(src->name().find(std::string("recorded from synthetic ") + name), std::string::npos);
    for (const RgbdFrame& want : *frames) {
      const auto got = src->grab();
      ASSERT_TRUE(got.has_value());
      expectFramesEqual(want, *got);
    }
    EXPECT_FALSE(src->grab().has_value()) << "the stream must end after the recorded frames";
  }

  ASSERT_EQ(player.motors().size(), rec.motors.size());
  for (std::size_t i = 0; i < rec.motors.size(); ++i) {
    EXPECT_EQ(player.motors()[i].time, rec.motors[i].time);
    EXPECT_EQ(player.motors()[i].pan, rec.motors[i].pan);  // bit-exact doubles
    EXPECT_EQ(player.motors()[i].tilt, rec.motors[i].tilt);
    EXPECT_EQ(player.motors()[i].moving, rec.motors[i].moving);
  }
  ASSERT_TRUE(player.rig().has_value());
  EXPECT_EQ(player.rig()->source, "test rig");
  EXPECT_EQ(player.rig()->motors.tilt.gain, 1.02);
}

TEST(RecordingRoundTrip, FilesFollowTheTumLayout) {
  TempDir tmp("layout");
  const std::string folder = tmp / "rec";
  const Recorded rec = recordSynthetic(folder);
  const fs::path cam = fs::path(folder) / "front";
  // TUM's header and "<seconds> <file>" lines; the file name carries the exact ns.
  const std::string rgb = testing::readBytes(cam / "rgb.txt");
  EXPECT_NE(rgb.find("# timestamp filename\n"), std::string::npos);
  const Timestamp t0 = rec.front[0].color_time;
  char sec[64];
  std::snprintf(sec, sizeof sec, "%lld.%09lld", static_cast<long long>(t0 / 1'000'000'000),
                static_cast<long long>(t0 % 1'000'000'000));
  EXPECT_NE(rgb.find(std::string(sec) + " rgb/" + sec + ".png\n"), std::string::npos) << rgb;
  // The depth PNG is 16-bit with 5000 units per metre, readable by any PNG reader.
  const std::string dname = "depth/" + formatTimestamp(rec.front[3].depth_time) + ".png";
  const cv::Mat png = cv::imread((cam / dname).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_16UC1);
  const float d = rec.front[3].depth.at<float>(10, 10);
  EXPECT_EQ(png.at<std::uint16_t>(10, 10), std::lround(static_cast<double>(d) * 5000.0));
  const std::string motors = testing::readBytes(fs::path(folder) / "motors.txt");
  EXPECT_NE(motors.find("# columns: timestamp pan_rad tilt_rad moving"), std::string::npos);
}

TEST(RecordingRoundTrip, ReRecordingAPlaybackIsByteIdentical) {
  TempDir tmp("rerecord");
  const std::string first = tmp / "first";
  const std::string second = tmp / "second";
  recordSynthetic(first);

  const Player player(first);
  {
    RecorderOptions opt;
    opt.creator = player.manifest().creator;
    opt.description = player.manifest().description;
    Recorder rec(second, opt);
    for (const CameraEntry& cam : player.manifest().cameras)
      rec.addCamera(cam.name, cam.source, cam.intrinsics);
    rec.copyRig(player.rigPath());
    for (const std::string& name : player.cameraNames()) {
      auto src = player.camera(name);
      while (auto f = src->grab()) rec.write(name, *f);
    }
    for (const MotorReading& m : player.motors()) rec.writeMotors(m);
    rec.finish();
  }
  // 2 cameras x 30 frames x 2 images + 3 index files each, motors, rig, manifest.
  const std::size_t files = testing::expectIdenticalTrees(first, second);
  EXPECT_EQ(files, 2u * (2u * kFrames + 3u) + 3u);
}

TEST(RecordingRoundTrip, MotorsAtInterpolatesBetweenReadings) {
  TempDir tmp("motors");
  const std::string folder = tmp / "rec";
  const Recorded rec = recordSynthetic(folder);
  const Player player(folder);
  const auto& m = rec.motors;
  // At a reading's own time: that reading, exactly.
  const auto at5 = player.motorsAt(m[5].time);
  ASSERT_TRUE(at5.has_value());
  EXPECT_EQ(at5->pan, m[5].pan);
  EXPECT_EQ(at5->tilt, m[5].tilt);
  EXPECT_TRUE(at5->moving);
  // A quarter of the way to the next: linear (1e-12 rad: double rounding of the weights).
  const Timestamp t = m[5].time + (m[6].time - m[5].time) / 4;
  const double w = static_cast<double>(t - m[5].time) / static_cast<double>(m[6].time - m[5].time);
  const auto q = player.motorsAt(t);
  EXPECT_EQ(q->time, t);
  EXPECT_NEAR(q->pan, m[5].pan + w * (m[6].pan - m[5].pan), 1e-12);
  EXPECT_NEAR(q->tilt, m[5].tilt + w * (m[6].tilt - m[5].tilt), 1e-12);
  // Held before the first and after the last reading.
  EXPECT_EQ(player.motorsAt(m.front().time - 1'000'000'000)->pan, m.front().pan);
  EXPECT_EQ(player.motorsAt(m.back().time + 1'000'000'000)->tilt, m.back().tilt);
  EXPECT_FALSE(player.motorsAt(m.back().time + 1)->moving);
}

TEST(RecordingRoundTrip, FramesWithoutColorOrDepthPairCorrectly) {
  TempDir tmp("partial");
  const std::string folder = tmp / "rec";
  SyntheticSource src("s", {16, 12}, {16, 12}, 3, 0, 1000);
  std::vector<RgbdFrame> frames;
  {
    Recorder rec(folder);
    rec.addCamera("cam", src.name(), src.intrinsics());
    for (int i = 0; i < 6; ++i) {
      RgbdFrame f = *src.grab();
      if (i % 3 == 1) f.color.release();
      if (i % 3 == 2) f.depth.release();
      rec.write("cam", f);
      frames.push_back(f);
    }
    const Manifest m = rec.finish();
    EXPECT_EQ(m.cameras[0].depth_frames, 4u);
    EXPECT_EQ(m.cameras[0].color_frames, 4u);
  }
  auto cam = Player(folder).camera("cam");
  for (const RgbdFrame& want : frames) {
    const auto got = cam->grab();
    ASSERT_TRUE(got);
    EXPECT_EQ(got->depth.empty(), want.depth.empty());
    EXPECT_EQ(got->color.empty(), want.color.empty());
    if (!want.color.empty()) {
      EXPECT_EQ(cv::norm(got->color, want.color, cv::NORM_INF), 0.0);
    }
    if (!want.depth.empty()) {
      EXPECT_EQ(got->depth_time, want.depth_time);
    }
  }
}

TEST(Recorder, RefusesNonEmptyFolderUnlessOverwriting) {
  TempDir tmp("nonempty");
  const std::string folder = tmp / "rec";
  recordSynthetic(folder);
  EXPECT_THROW(Recorder rec(folder), FileError);
  // Overwriting: the old manifest is gone at once, so the half-rewritten folder is refused.
  {
    RecorderOptions opt;
    opt.overwrite = true;
    Recorder rec(folder, opt);
    EXPECT_FALSE(fs::exists(fs::path(folder) / "manifest.yaml"));
    EXPECT_THROW(Player p(folder), FileError);
    SyntheticSource src("s", {16, 12}, {16, 12}, 3, 0, 1000);
    rec.addCamera("front", src.name(), src.intrinsics());
    rec.write("front", *src.grab());
    // Destroyed without finish(): still no manifest, still not a recording.
  }
  EXPECT_FALSE(fs::exists(fs::path(folder) / "manifest.yaml"));
  EXPECT_THROW(Player p(folder), FileError);
}

TEST(Recorder, RejectsFramesThatBreakTheRules) {
  TempDir tmp("rules");
  SyntheticSource src("s", {16, 12}, {16, 12}, 3, 0, 1000);
  Recorder rec(tmp / "rec");
  EXPECT_THROW(rec.addCamera("bad/name", "s", src.intrinsics()), InvalidInput);
  rec.addCamera("cam", "s", src.intrinsics());
  EXPECT_THROW(rec.addCamera("cam", "s", src.intrinsics()), InvalidInput);
  RgbdFrame f = *src.grab();
  EXPECT_THROW(rec.write("other", f), InvalidInput);
  rec.write("cam", f);
  EXPECT_THROW(rec.write("cam", f), InvalidInput) << "same timestamps again";
  RgbdFrame g = *src.grab();
  g.depth = cv::Mat(5, 5, CV_32FC1, cv::Scalar(1.0));
  EXPECT_THROW(rec.write("cam", g), InvalidInput) << "depth size differs from intrinsics";
  MotorReading m;
  m.time = 100;
  rec.writeMotors(m);
  m.time = 99;
  EXPECT_THROW(rec.writeMotors(m), InvalidInput);
  rec.finish();
  EXPECT_THROW(rec.write("cam", *src.grab()), InvalidInput) << "finished";
}

}  // namespace
}  // namespace air::rec
