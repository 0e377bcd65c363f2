// The real-rig loop (`air run --front ...`) end to end, with devices that can be unplugged: a
// camera that is the virtual rig's front camera behind a cable the test pulls, and a servo board
// that records its pulses and can be lost. The loop, the reconnecting camera feed and the servo
// policy (io/devices' ServoPanTilt) are the product's own; only the two device ends are the test's.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "devices/servo_bus.hpp"
#include "devices/servo_pan_tilt.hpp"
#include "geometry/errors.hpp"
#include "ports/clock.hpp"
#include "runner/live_run.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"

namespace air::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

class LiveRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0); }
};

// The virtual rig's front camera behind a cable: while `pulled`, grab() fails as an unplugged
// OpenNI2 device does, and so does opening it again.
class CabledSource final : public RgbdSource {
 public:
  CabledSource(RgbdSource& inner, const std::atomic<bool>& pulled)
      : inner_(inner), pulled_(pulled) {}
  std::string name() const override { return "cabled " + inner_.name(); }
  RgbdIntrinsics intrinsics() const override { return inner_.intrinsics(); }
  std::optional<RgbdFrame> grab() override {
    if (pulled_) throw DeviceError(name() + ": device unplugged");
    std::optional<RgbdFrame> f = inner_.grab();
    // Stamped on the steady clock, as the real sources map their device times (the virtual rig
    // runs on its own simulated clock); the drive's readings are on the same clock.
    if (f) f->depth_time = f->color_time = clock_.now();
    return f;
  }

 private:
  RgbdSource& inner_;
  const std::atomic<bool>& pulled_;
  SteadyClock clock_;
};

// A servo board that records its pulses (from ServoPanTilt's thread: hence the lock) and can be
// lost, as a board whose USB cable is pulled: every call then throws DeviceError.
struct BoardLog {
  std::mutex mutex;
  std::vector<std::pair<int, double>> pulses;
  std::atomic<bool> lost{false};
  std::vector<std::pair<int, double>> snapshot() {
    std::lock_guard<std::mutex> lock(mutex);
    return pulses;
  }
};

class TestBoard final : public dev::ServoBus {
 public:
  explicit TestBoard(std::shared_ptr<BoardLog> log) : log_(std::move(log)) {}
  std::string name() const override { return "test board"; }
  void configureServo(int /*channel*/, double /*min_us*/, double /*max_us*/) override { check(); }
  void setPulse(int channel, double us) override {
    check();
    std::lock_guard<std::mutex> lock(log_->mutex);
    log_->pulses.emplace_back(channel, us);
  }
  bool connected() const override { return !log_->lost; }

 private:
  void check() const {
    if (log_->lost) throw DeviceError("test board: USB cable pulled");
  }
  std::shared_ptr<BoardLog> log_;
};

// The last pulse sent on `channel`, in microseconds (NaN if none).
double lastPulse(const std::vector<std::pair<int, double>>& pulses, int channel) {
  for (auto it = pulses.rbegin(); it != pulses.rend(); ++it)
    if (it->first == channel) return it->second;
  return std::nan("");
}

struct Harness {
  VirtualRig rig{loadScene("eval_flat_wall"), 1};
  std::atomic<bool> pulled{false};
  std::shared_ptr<BoardLog> board = std::make_shared<BoardLog>();
  std::vector<std::string> log_lines;
  dev::ServoPanTiltOptions servo;

  Harness() { rig.setColorEnabled(false, false); }

  LiveRunOptions options() {
    LiveRunOptions o;
    o.rig = rig.truth();
    o.front = "cabled";
    o.drive = "test-board";
    o.pipeline.content = ContentKind::Checker;
    o.reconnect_seconds = 0.1;
    o.log = [this](const std::string& line) { log_lines.push_back(line); };
    o.open_camera = [this](const std::string& spec, const RgbdIntrinsics&) {
      if (pulled) throw DeviceError(spec + ": no such device");
      return std::unique_ptr<RgbdSource>(std::make_unique<CabledSource>(rig.front(), pulled));
    };
    o.open_drive = [this](const std::string&, std::function<void(const std::string&)> log) {
      dev::ServoPanTiltOptions so = servo;
      so.log = std::move(log);
      return std::unique_ptr<PanTiltDrive>(
          std::make_unique<dev::ServoPanTilt>(std::make_unique<TestBoard>(board), std::move(so)));
    };
    return o;
  }
};

int litPixels(const cv::Mat& bgr) {
  if (bgr.empty()) return 0;
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(grey > 20);
}

// The camera is unplugged for six frames mid-run: the loop goes on with the last frame (so the
// last surface and the projection stay), the status names the camera and says it is lost; once
// it is plugged back, fresh frames flow and the status clears. The drive went to the commanded
// angles before the first frame and parks when the run ends.
TEST_F(LiveRun, AnUnpluggedCameraHoldsTheLastSurfaceAndComesBack) {
  Harness h;
  LiveRunOptions o = h.options();
  o.fixed.pan = 10.0 * kDeg;
  o.fixed.tilt = -5.0 * kDeg;
  o.frames = 20;
  std::vector<std::string> status(20);
  std::vector<int> lit(20, 0);
  std::vector<std::pair<int, double>> pulses_at_start;
  o.on_frame = [&](int i, const FrameOutput& out) {
    if (i == 0) pulses_at_start = h.board->snapshot();
    status[static_cast<std::size_t>(i)] = out.status;
    lit[static_cast<std::size_t>(i)] = litPixels(out.projector_image);
    if (i == 5) h.pulled = true;
    if (i == 11) h.pulled = false;
    return true;
  };
  const SimRunReport report = runLive(o);
  EXPECT_EQ(report.frames, 20);

  // Before the first frame the platform had reached the command (ServoPanTilt's pulses: centre
  // 1500 us, 1000 us over 180 degrees; pan on channel 0, tilt on channel 1).
  const double us_per_deg = 1000.0 / 180.0;
  EXPECT_NEAR(lastPulse(pulses_at_start, 0), 1500.0 + 10.0 * us_per_deg, 1e-6);
  EXPECT_NEAR(lastPulse(pulses_at_start, 1), 1500.0 - 5.0 * us_per_deg, 1e-6);
  ASSERT_FALSE(h.log_lines.empty());
  EXPECT_NE(h.log_lines.front().find("moving to pan 10.0 deg, tilt -5.0 deg"), std::string::npos)
      << h.log_lines.front();
  // And it parked (at 0, 0) when the run closed it.
  const auto pulses = h.board->snapshot();
  EXPECT_NEAR(lastPulse(pulses, 0), 1500.0, 1e-6);
  EXPECT_NEAR(lastPulse(pulses, 1), 1500.0, 1e-6);

  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(status[static_cast<std::size_t>(i)].find("lost"), std::string::npos) << i;
    EXPECT_GT(lit[static_cast<std::size_t>(i)], 10000)
        << i << ": " << status[static_cast<std::size_t>(i)];  // the checker, 1280x800
  }
  // While the cable is out (frames 6-11; frame 6 may still have been grabbed just before): the
  // status says so, naming the camera, and the projection is held, not blanked.
  int said_lost = 0;
  for (int i = 6; i <= 11; ++i) {
    const std::string& s = status[static_cast<std::size_t>(i)];
    if (s.find("front: cabled") != std::string::npos && s.find("lost") != std::string::npos &&
        s.find("holding the last frame") != std::string::npos)
      ++said_lost;
    EXPECT_GE(lit[static_cast<std::size_t>(i)], lit[4] * 9 / 10) << i << ": " << s;
  }
  EXPECT_GE(said_lost, 4);
  // Plugged back in: within a few retries (0.1 s apart) frames are fresh again.
  for (int i = 15; i < 20; ++i) {
    EXPECT_EQ(status[static_cast<std::size_t>(i)].find("lost"), std::string::npos)
        << i << ": " << status[static_cast<std::size_t>(i)];
    EXPECT_GT(lit[static_cast<std::size_t>(i)], 10000) << i;
  }
}

// The servo board is lost mid-run: ServoPanTilt stops all motion and logs it, the loop goes on at
// the angles the platform last reached, every status from then on names the board and why, and no
// pulse is sent after the loss (not even the park at the end).
TEST_F(LiveRun, ALostServoBoardStopsWhereItWasAndTheRunGoesOn) {
  Harness h;
  LiveRunOptions o = h.options();
  o.fixed.pan = -12.0 * kDeg;
  o.frames = 10;
  std::vector<std::string> status(10);
  std::size_t pulses_at_loss = 0;
  o.on_frame = [&](int i, const FrameOutput& out) {
    status[static_cast<std::size_t>(i)] = out.status;
    if (i == 3) {
      pulses_at_loss = h.board->snapshot().size();
      h.board->lost = true;
    }
    return true;
  };
  const SimRunReport report = runLive(o);
  EXPECT_EQ(report.frames, 10);
  for (int i = 0; i <= 3; ++i)
    EXPECT_EQ(status[static_cast<std::size_t>(i)].find("lost"), std::string::npos) << i;
  // ServoPanTilt notices at its next 20 ms step; the frames after that say so.
  int said_lost = 0;
  for (int i = 5; i < 10; ++i) {
    const std::string& s = status[static_cast<std::size_t>(i)];
    // The drive's name, then why (an idle drive finds its board gone between pulses).
    if (s.find("test board") != std::string::npos && s.find(" lost: ") != std::string::npos &&
        s.find("holding its last angles") != std::string::npos)
      ++said_lost;
  }
  EXPECT_EQ(said_lost, 5) << status[9];
  EXPECT_EQ(h.board->snapshot().size(), pulses_at_loss);
  bool logged = false;
  for (const std::string& line : h.log_lines)
    if (line.find("connection lost") != std::string::npos) logged = true;
  EXPECT_TRUE(logged);
}

// A command beyond the drive's limits is clamped (and logged by ServoPanTilt), never sent.
TEST_F(LiveRun, ACommandBeyondTheLimitsIsClampedBeforeTheRun) {
  Harness h;
  LiveRunOptions o = h.options();
  o.fixed.pan = 120.0 * kDeg;  // the default limit is +-80 degrees
  o.frames = 1;
  runLive(o);
  double max_pan_us = 0.0;
  for (const auto& [channel, us] : h.board->snapshot())
    if (channel == 0) max_pan_us = std::max(max_pan_us, us);
  EXPECT_LE(max_pan_us, 1500.0 + 1.396 / kDeg * 1000.0 / 180.0 + 1e-6);
  bool clamped = false;
  bool said_where = false;
  for (const std::string& line : h.log_lines) {
    if (line.find("clamp") != std::string::npos) clamped = true;
    if (line.find("moving to pan 80.0 deg") != std::string::npos) said_where = true;
  }
  EXPECT_TRUE(clamped);
  EXPECT_TRUE(said_where);  // where the platform goes, not the command it was given
}

}  // namespace
}  // namespace air::sim
