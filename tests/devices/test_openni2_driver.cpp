// OpenNi2Source through the real OpenNI2 core, with a test driver behind it that behaves towards
// the core as OpenNI's PS1080 driver does (openni_test_driver/air_test_device.cpp): enumeration,
// fields of view, mirroring on by default, registration, frames stamped in microseconds, and an
// unplug / plug that goes through OpenNI's hot-plug events. Recording and playback go through
// OpenNI's real recorder and its real .oni player (libOniFile, linked into the driver folder).
//
// The binary re-executes itself with LD_LIBRARY_PATH pointing at a copy of libOpenNI2.so whose
// driver folder (<copy>/OpenNI2/Drivers) holds the test driver: that is where OpenNI looks.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "devices/openni2_source.hpp"
#include "devices/reconnecting_source.hpp"
#include "geometry/errors.hpp"

namespace air::dev {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUri = "air-test://0";

// The test driver's control functions, from the copy OpenNI loaded.
struct Driver {
  void (*unplug)() = nullptr;
  void (*plug)() = nullptr;
  void (*stall)(int) = nullptr;
  void (*reset)() = nullptr;
  void (*color_lag)(int) = nullptr;
  static Driver get() {
    const std::string path =
        std::string(AIR_OPENNI_TEST_ROOT) + "/OpenNI2/Drivers/libAirTestDevice.so.0";
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
    if (h == nullptr) return {};
    Driver d;
    d.unplug = reinterpret_cast<void (*)()>(dlsym(h, "airTestDeviceUnplug"));
    d.plug = reinterpret_cast<void (*)()>(dlsym(h, "airTestDevicePlug"));
    d.stall = reinterpret_cast<void (*)(int)>(dlsym(h, "airTestDeviceStall"));
    d.reset = reinterpret_cast<void (*)()>(dlsym(h, "airTestDeviceReset"));
    d.color_lag = reinterpret_cast<void (*)(int)>(dlsym(h, "airTestDeviceColorLag"));
    dlclose(h);
    return d;
  }
};

class OpenNi2Driver : public ::testing::Test {
 protected:
  void SetUp() override {
    session_ = std::make_unique<OpenNi2Session>();
    driver_ = Driver::get();
    ASSERT_NE(driver_.reset, nullptr)
        << "OpenNI did not load the test driver from " << AIR_OPENNI_TEST_ROOT;
    driver_.reset();
  }
  void TearDown() override {
    if (driver_.reset != nullptr) driver_.reset();
  }
  std::unique_ptr<OpenNi2Session> session_;
  Driver driver_;
};

OpenNi2Options testOptions() {
  OpenNi2Options o;
  o.uri = kUri;
  return o;
}

// Frame n's depth offset (n % 50) if `depth` is the driver's pattern for base mm, unmirrored.
int depthPhase(const cv::Mat& depth, int base) {
  const int k = static_cast<int>(std::lround(depth.at<float>(0, 0) * 1000.0f)) - base;
  cv::Mat expected(depth.size(), CV_32FC1);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      expected.at<float>(y, x) = static_cast<float>(base + x + k) * 1e-3f;
  if (k < 0 || k >= 50 || cv::countNonZero(depth != expected) != 0) return -1;
  return k;
}

// Frame n's n % 256 if `color` (BGR) is the driver's pattern, unmirrored.
int colorPhase(const cv::Mat& color) {
  const int b = color.at<cv::Vec3b>(0, 0)[0];
  for (int y = 0; y < color.rows; ++y)
    for (int x = 0; x < color.cols; ++x) {
      const cv::Vec3b& p = color.at<cv::Vec3b>(y, x);
      if (p[0] != b || p[1] != y % 256 || p[2] != x % 256) return -1;
    }
  return b;
}

TEST_F(OpenNi2Driver, EnumeratesAndOpensTheFirstDevice) {
  bool listed = false;
  for (const OpenNi2DeviceInfo& d : OpenNi2Source::listDevices())
    if (d.uri == kUri) {
      listed = true;
      EXPECT_EQ(d.vendor, "AIR tests");
      EXPECT_EQ(d.usb_vendor_id, 0x1d27);
      EXPECT_EQ(d.usb_product_id, 0x0601);
    }
  EXPECT_TRUE(listed);
  OpenNi2Options any;  // uri "": the first device OpenNI finds
  OpenNi2Source source(any);
  EXPECT_EQ(source.name(), "OpenNI2 AIR tests Test RGB-D (air-test://0)");
}

TEST_F(OpenNi2Driver, RegisteredUnmirroredFramesWithFieldOfViewIntrinsics) {
  OpenNi2Source source(testOptions());
  EXPECT_TRUE(source.depthRegistered());
  EXPECT_TRUE(source.frameSynced()) << "OpenNI's depth/color frame sync was not enabled";
  EXPECT_EQ(source.intrinsicsSource(), "device field of view");
  const RgbdIntrinsics in = source.intrinsics();
  // From the fields of view the driver reports, principal point at the centre (OpenNI's own
  // depth-to-world conversion); registered depth shares the color camera's.
  EXPECT_NEAR(in.color.fx, 320.0 / std::tan(0.5 * 1.0225999), 1e-3);
  EXPECT_NEAR(in.color.fy, 240.0 / std::tan(0.5 * 0.79661566), 1e-3);
  EXPECT_DOUBLE_EQ(in.color.cx, 320.0);
  EXPECT_DOUBLE_EQ(in.depth.fx, in.color.fx);
  EXPECT_TRUE(in.color_from_depth.isApprox(Eigen::Isometry3d::Identity()));
  int last_phase = -1, with_color = 0;
  for (int i = 0; i < 8; ++i) {
    const auto f = source.grab();
    ASSERT_TRUE(f.has_value());
    ASSERT_EQ(f->depth.size(), cv::Size(640, 480));
    // 1500 mm: the driver draws the registered pattern, so registration reached it; unflipped,
    // so mirroring was turned off.
    const int k = depthPhase(f->depth, 1500);
    ASSERT_GE(k, 0) << "not the registered, unmirrored depth pattern";
    // A reader slower than the camera may find a depth frame's color already replaced by the
    // next one (OpenNI keeps the newest frame per stream): that depth frame comes alone.
    if (!f->color.empty()) {
      ++with_color;
      const int b = colorPhase(f->color);
      ASSERT_GE(b, 0) << "not the unmirrored color pattern";
      EXPECT_EQ(b % 50, k) << "depth and color of different frames";
    }
    const auto n = static_cast<int>(source.lastDepthDeviceTime() / 33333);
    EXPECT_EQ(n % 50, k);
    // Live frames are the newest ones: a slow reader (these pixel checks) may skip some, but
    // never sees one twice or goes back.
    if (last_phase >= 0) {
      const int advance = (k - last_phase + 50) % 50;
      EXPECT_GE(advance, 1);
      EXPECT_LE(advance, 5);
    }
    last_phase = k;
  }
  EXPECT_GE(with_color, 1);
}

TEST_F(OpenNi2Driver, UnregisteredAndASmallerMode) {
  OpenNi2Options o = testOptions();
  o.register_depth = false;
  o.depth_width = 320;
  o.depth_height = 240;
  o.color_width = 320;
  o.color_height = 240;
  OpenNi2Source source(o);
  EXPECT_FALSE(source.depthRegistered());
  const auto f = source.grab();
  ASSERT_TRUE(f.has_value());
  ASSERT_EQ(f->depth.size(), cv::Size(320, 240));
  EXPECT_GE(depthPhase(f->depth, 1000), 0);
  EXPECT_NEAR(source.intrinsics().depth.fx, 160.0 / std::tan(0.5 * 1.0225999), 1e-3);
}

TEST_F(OpenNi2Driver, RecordsAndPlaysBackEveryFrameThroughOpenNisFilePlayer) {
  const fs::path dir = fs::temp_directory_path() / ("air_oni_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string oni = (dir / "take.oni").string();
  RgbdIntrinsics live;
  int paired_live = 0;
  // Color comes 15 ms after its depth, as from a camera that sends it later.
  ASSERT_NE(driver_.color_lag, nullptr);
  driver_.color_lag(15000);
  {
    OpenNi2Source source(testOptions());
    live = source.intrinsics();
    // grab() returns once frame n's color is in; frame n+1's depth comes 18 ms later and its
    // color 33 ms later. OpenNI's recorder thread takes about 10 ms to start, so a recorder
    // started 13 ms after grab() with the streams running begins between those two: it holds
    // that color without its depth, and OpenNI's player, which times each stream from its own
    // first frame, pairs every color of the file with the depth of the frame after it. (Measured
    // with record() doing just that: waits of 8 to 19 ms gave it every time.)
    ASSERT_TRUE(source.grab().has_value());
    std::this_thread::sleep_for(std::chrono::milliseconds(13));
    source.record(oni);
    EXPECT_THROW(source.record(oni + ".again"), DeviceError);  // already recording
    // The depth frames that waited for their color when the streams stopped come out first, alone
    // (up to the 3 the source lets wait); every frame after the restart comes with its color.
    for (int i = 0; i < 15; ++i) {
      const auto f = source.grab();
      ASSERT_TRUE(f.has_value());
      if (!f->color.empty()) ++paired_live;
    }
    EXPECT_GE(paired_live, 12);
    source.stopRecording();
  }
  OpenNi2Options o;
  o.uri = oni;
  OpenNi2Source play(o);
  EXPECT_TRUE(play.isFile());
  EXPECT_NE(play.name().find("recording"), std::string::npos) << play.name();
  const int recorded = play.recordedFrames(false);
  // The streams restarted under a running recorder: every frame since is in the file, color too,
  // so at least those the source delivered paired. Every frame in it must play back.
  EXPECT_GE(recorded, paired_live);
  EXPECT_GE(play.recordedFrames(true), paired_live);
  try {
    play.record((dir / "copy.oni").string());
    ADD_FAILURE() << "a recording was recorded again";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("a recording already"), std::string::npos) << e.what();
  }
  // The recorded fields of view give the same intrinsics as live.
  EXPECT_NEAR(play.intrinsics().depth.fx, live.depth.fx, 1e-3);
  int frames = 0, last_phase = -1;
  Timestamp last_time = 0;
  while (const auto f = play.grab()) {
    const int k = depthPhase(f->depth, 1500);
    ASSERT_GE(k, 0) << "frame " << frames << " differs from what was recorded";
    if (!f->color.empty()) {
      EXPECT_EQ(colorPhase(f->color) % 50, k);
    }
    if (last_phase >= 0) {
      EXPECT_EQ(k, (last_phase + 1) % 50) << "playback skipped a frame";
      // The recorded spacing, exactly: 33333 us between frames.
      EXPECT_EQ(f->depth_time - last_time, 33'333'000);
    }
    last_phase = k;
    last_time = f->depth_time;
    ++frames;
  }
  EXPECT_EQ(frames, recorded) << "every recorded depth frame, then the end";
  if (std::getenv("AIR_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir);
}

TEST_F(OpenNi2Driver, AnUnpluggedDeviceIsReportedByName) {
  OpenNi2Source source(testOptions());
  ASSERT_TRUE(source.grab().has_value());
  driver_.unplug();
  try {
    for (int i = 0; i < 100; ++i) source.grab();
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("(air-test://0) was unplugged"), std::string::npos)
        << e.what();
  }
}

TEST_F(OpenNi2Driver, ReconnectsWhenTheDeviceIsPluggedBackIn) {
  ReconnectingRgbdSource source([] { return std::make_unique<OpenNi2Source>(testOptions()); },
                                {0.05});
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(source.grab().has_value());
  driver_.unplug();  // OpenNI's hot-plug event: the source reports it
  bool lost = false;
  for (int i = 0; i < 100 && !lost; ++i) {
    try {
      source.grab();
    } catch (const DeviceError& e) {
      lost = true;
      EXPECT_NE(std::string(e.what()).find("lost: OpenNI2 AIR tests Test RGB-D (air-test://0) "
                                           "was unplugged"),
                std::string::npos)
          << e.what();
    }
  }
  ASSERT_TRUE(lost);
  EXPECT_FALSE(source.status().connected);
  // Still gone: a reopening attempt fails through OpenNI and says so.
  EXPECT_THROW(source.grab(), DeviceError);
  EXPECT_EQ(source.status().attempts, 1);
  driver_.plug();
  std::optional<RgbdFrame> f;
  for (int i = 0; i < 20 && !f; ++i) {
    try {
      f = source.grab();
    } catch (const DeviceError&) {
    }
  }
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 3u);
  EXPECT_GE(depthPhase(f->depth, 1500), 0);
  EXPECT_EQ(source.status().reconnects, 1);
}

TEST_F(OpenNi2Driver, ADeviceThatStallsTimesOut) {
  OpenNi2Options o = testOptions();
  o.frame_timeout = 0.5;
  OpenNi2Source source(o);
  ASSERT_TRUE(source.grab().has_value());
  driver_.stall(1);
  const auto start = std::chrono::steady_clock::now();
  try {
    for (int i = 0; i < 100; ++i) source.grab();
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("sent no frame for 0.5 s"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.5);
}

}  // namespace
}  // namespace air::dev

// Runs the tests with OpenNI loaded from the test root (see the top of this file).
int main(int argc, char** argv) {
  if (std::getenv("AIR_OPENNI_TEST_ROOT_ACTIVE") == nullptr) {
    setenv("AIR_OPENNI_TEST_ROOT_ACTIVE", "1", 1);
    const char* old = std::getenv("LD_LIBRARY_PATH");
    const std::string path =
        std::string(AIR_OPENNI_TEST_ROOT) + (old != nullptr ? std::string(":") + old : "");
    setenv("LD_LIBRARY_PATH", path.c_str(), 1);
    execv("/proc/self/exe", argv);
    std::perror("execv");
    return 2;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
