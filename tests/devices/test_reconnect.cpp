// A camera unplugged mid-run: ReconnectingRgbdSource reports the loss, keeps trying, and resumes
// when the device returns; CameraFeed keeps the last frame (the surface the loop holds) and the
// status line says so. The device here is a scripted source whose cable the test pulls.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "devices/camera_feed.hpp"
#include "devices/reconnecting_source.hpp"
#include "geometry/errors.hpp"

namespace air::dev {
namespace {

struct Cable {
  std::atomic<bool> plugged{true};
  std::atomic<int> opens{0};
  std::atomic<int> frames{0};  // frames produced across all openings
};

class ScriptedCamera final : public RgbdSource {
 public:
  explicit ScriptedCamera(Cable& c) : cable_(c) {
    if (!cable_.plugged) throw DeviceError("scripted camera: not found");
    ++cable_.opens;
  }
  std::string name() const override { return "scripted camera"; }
  RgbdIntrinsics intrinsics() const override {
    RgbdIntrinsics in;
    in.depth = PinholeCamera::fromFov(8, 6, 60.0);
    in.color = in.depth;
    return in;
  }
  std::optional<RgbdFrame> grab() override {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (!cable_.plugged) throw DeviceError("scripted camera was unplugged");
    RgbdFrame f;
    f.sequence = 999;  // the wrapper numbers frames itself
    f.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(static_cast<float>(++cable_.frames)));
    return f;
  }

 private:
  Cable& cable_;
};

ReconnectingRgbdSource::Opener opener(Cable& cable) {
  return [&cable] { return std::make_unique<ScriptedCamera>(cable); };
}

float value(const RgbdFrame& f) {
  return f.depth.at<float>(0, 0);
}

TEST(Reconnect, ReportsTheLossRetriesAndResumesWithTheSequenceContinuing) {
  Cable cable;
  std::vector<SourceStatus> heard;
  std::mutex heard_mutex;
  ReconnectingRgbdSource source(opener(cable), {0.02}, [&](const SourceStatus& s) {
    std::lock_guard<std::mutex> lock(heard_mutex);
    heard.push_back(s);
  });
  EXPECT_TRUE(source.status().connected);
  for (std::uint64_t i = 0; i < 3; ++i) EXPECT_EQ(source.grab()->sequence, i);
  cable.plugged = false;
  try {
    source.grab();
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_EQ(std::string(e.what()),
              "scripted camera lost: scripted camera was unplugged; reconnecting");
  }
  EXPECT_FALSE(source.status().connected);
  // While it is gone, each grab waits retry_seconds, tries once, and says which attempt failed.
  for (int attempt = 1; attempt <= 2; ++attempt) {
    const auto start = std::chrono::steady_clock::now();
    try {
      source.grab();
      FAIL() << "no exception";
    } catch (const DeviceError& e) {
      EXPECT_NE(std::string(e.what()).find("(attempt " + std::to_string(attempt) +
                                           ": scripted camera: not found)"),
                std::string::npos)
          << e.what();
    }
    EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
              0.019);
  }
  cable.plugged = true;
  const auto f = source.grab();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 3u);
  EXPECT_EQ(cable.opens, 2);
  const SourceStatus s = source.status();
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.reconnects, 1);
  EXPECT_EQ(s.message, "reconnected: scripted camera");
  std::lock_guard<std::mutex> lock(heard_mutex);
  ASSERT_EQ(heard.size(), 5u);  // connected, lost, attempt 1, attempt 2, reconnected
  EXPECT_FALSE(heard[1].connected);
  EXPECT_TRUE(heard[4].connected);
}

TEST(Reconnect, ADeviceMissingAtStartIsAnError) {
  Cable cable;
  cable.plugged = false;
  EXPECT_THROW(ReconnectingRgbdSource(opener(cable), {0.02}), DeviceError);
  EXPECT_THROW(ReconnectingRgbdSource(opener(cable), {0.0}), InvalidInput);
}

TEST(Reconnect, TheFeedHoldsTheLastFrameAndSaysSoUntilTheDeviceReturns) {
  Cable cable;
  CameraFeed feed(std::make_unique<ReconnectingRgbdSource>(opener(cable), ReconnectOptions{0.02}),
                  "front camera");
  ASSERT_TRUE(feed.waitForFresh(2.0));
  FeedSnapshot s = feed.latest();
  EXPECT_TRUE(s.live);
  EXPECT_TRUE(s.status.empty());
  cable.plugged = false;
  // Wait until the loss is seen.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    s = feed.latest();
  } while (s.live && std::chrono::steady_clock::now() < deadline);
  ASSERT_FALSE(s.live);
  EXPECT_NE(s.status.find("front camera: scripted camera lost: scripted camera was unplugged; "
                          "reconnecting"),
            std::string::npos)
      << s.status;
  EXPECT_NE(s.status.find("holding the last frame"), std::string::npos);
  ASSERT_TRUE(s.frame.has_value());
  const float held = value(*s.frame);
  EXPECT_EQ(held, static_cast<float>(cable.frames.load())) << "the last frame before the loss";
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  s = feed.latest();
  EXPECT_FALSE(s.fresh);
  EXPECT_EQ(value(*s.frame), held) << "still the same frame while the device is gone";
  cable.plugged = true;
  ASSERT_TRUE(feed.waitForFresh(2.0));
  s = feed.latest();
  EXPECT_TRUE(s.live);
  EXPECT_TRUE(s.status.empty());
  EXPECT_GT(value(*s.frame), held);
}

TEST(Reconnect, TheFeedEndsWithItsSource) {
  class Once final : public RgbdSource {
   public:
    std::string name() const override { return "once"; }
    RgbdIntrinsics intrinsics() const override { return {}; }
    std::optional<RgbdFrame> grab() override {
      if (done_) return std::nullopt;
      done_ = true;
      return RgbdFrame{};
    }

   private:
    bool done_ = false;
  };
  CameraFeed feed(std::make_unique<Once>(), "file");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!feed.latest().ended && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_TRUE(feed.latest().ended);
  EXPECT_TRUE(feed.latest().frame.has_value());
}

}  // namespace
}  // namespace air::dev
