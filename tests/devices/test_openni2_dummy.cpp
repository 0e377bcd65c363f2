// OpenNi2Source through the real OpenNI2 library with the one device every Debian machine has:
// the Dummy device of Debian's libopenni2-0 (URI "Dummy", driver libDummyDevice.so, OpenNI's
// sample "OzDevice"). What it streams, found by opening it: 320x240 depth in millimetres
// (DEPTH_1_MM) and 320x240 RGB888 color at 30 Hz; depth row 0 is 2000 mm everywhere plus a disc
// of radius sqrt(70) px with 1000 + 3 (x - y) mm that starts at (0, 0) and moves by (1, 1) per
// frame; color is black with a disc coloured by position that starts at (160, 120) and moves by
// (-3, 1), and pixel (0, 0) blue = 255; frame n (from 1) is stamped n x 33000 us. It reports no
// field of view, no registration and does not implement mirroring; its recordings lack the
// cropping property, so OpenNI's own player delivers none of their frames. The tests rebuild its
// images independently and compare every pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "devices/device_factory.hpp"
#include "devices/openni2_source.hpp"
#include "geometry/errors.hpp"

namespace air::dev {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 320;
constexpr int kH = 240;

RgbdIntrinsics dummyIntrinsics() {
  RgbdIntrinsics in;
  in.depth = PinholeCamera::fromFov(kW, kH, 58.0);
  in.color = in.depth;
  return in;
}

OpenNi2Options dummyOptions() {
  OpenNi2Options o;
  o.uri = "Dummy";
  o.intrinsics = dummyIntrinsics();
  return o;
}

// The Dummy driver's depth frame n, rebuilt from its source's description above.
cv::Mat expectedDepth(int n) {
  cv::Mat mm(kH, kW, CV_16UC1, cv::Scalar(0));
  // The disc's centre moves (1, 1) per frame from (0, 0); no bounce in the first 239 frames.
  const int cx = n - 1, cy = n - 1;
  for (int y = std::max(cy - 10, 0); y < std::min(cy + 10, kH); ++y)
    for (int x = std::max(cx - 10, 0); x < std::min(cx + 10, kW); ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) < 70)
        mm.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(1000 + (x - y) * 3);
  for (int x = 0; x < kW; ++x) mm.at<std::uint16_t>(0, x) = 2000;
  cv::Mat m;
  mm.convertTo(m, CV_32FC1, 1e-3);
  return m;
}

// The Dummy driver's color frame n as BGR.
cv::Mat expectedColor(int n) {
  cv::Mat bgr(kH, kW, CV_8UC3, cv::Scalar(0, 0, 0));
  const int cx = 160 - 3 * (n - 1), cy = 120 + (n - 1);  // no bounce in the first 50 frames
  for (int y = std::max(cy - 10, 0); y < std::min(cy + 10, kH); ++y)
    for (int x = std::max(cx - 10, 0); x < std::min(cx + 10, kW); ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) < 70) {
        const auto r = static_cast<std::uint8_t>(static_cast<char>(255 * (x / double(kW))));
        const auto g = static_cast<std::uint8_t>(static_cast<char>(255 * (y / double(kH))));
        const auto b = static_cast<std::uint8_t>(static_cast<char>(255 * ((kW - x) / double(kW))));
        bgr.at<cv::Vec3b>(y, x) = {b, g, r};
      }
  bgr.at<cv::Vec3b>(0, 0)[0] = 255;
  return bgr;
}

int frameNumber(std::uint64_t device_time_us) {
  return static_cast<int>(device_time_us / 33000);
}

TEST(OpenNi2Dummy, WithoutRigYamlIntrinsicsItSaysWhatIsMissing) {
  OpenNi2Options o;
  o.uri = "Dummy";
  try {
    OpenNi2Source source(o);
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("reports no field of view: give its intrinsics in "
                                         "rig.yaml"),
              std::string::npos)
        << e.what();
  }
}

TEST(OpenNi2Dummy, StreamsExactlyWhatTheDriverDraws) {
  OpenNi2Source source(dummyOptions());
  EXPECT_NE(source.name().find("Table Tennis"), std::string::npos) << source.name();
  EXPECT_NE(source.name().find("(Dummy)"), std::string::npos) << source.name();
  EXPECT_FALSE(source.depthRegistered());  // the Dummy supports no registration
  EXPECT_FALSE(source.isFile());
  EXPECT_EQ(source.intrinsicsSource(), "rig.yaml");
  Timestamp last_time = 0;
  int without_color = 0;
  for (std::uint64_t i = 0; i < 12; ++i) {
    const Timestamp before = SteadyClock().now();
    const auto f = source.grab();
    const Timestamp after = SteadyClock().now();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->sequence, i);
    ASSERT_EQ(f->depth.type(), CV_32FC1);
    ASSERT_EQ(f->depth.size(), cv::Size(kW, kH));
    const int n = frameNumber(source.lastDepthDeviceTime());
    ASSERT_GE(n, 1);
    ASSERT_LT(n, 50);
    EXPECT_EQ(source.lastDepthDeviceTime(), static_cast<std::uint64_t>(n) * 33000);
    // Every pixel, exactly: no mirroring, millimetres to metres as float(mm) * 1e-3.
    EXPECT_EQ(cv::countNonZero(f->depth != expectedDepth(n)), 0) << "depth frame " << n;
    // Color of the same device time (the streams stamp frame n alike): RGB became BGR. On a
    // loaded machine the driver's color thread can fall more than three frames behind; the
    // depth frame then goes out alone (OpenNi2Source pairs within half a period or not at all).
    if (f->color.empty()) {
      ++without_color;
    } else {
      ASSERT_EQ(f->color.type(), CV_8UC3);
      cv::Mat diff;
      cv::absdiff(f->color, expectedColor(n), diff);
      EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "color frame " << n;
    }
    // Times: on the steady clock, never after the frame arrived, 33 ms apart as stamped (the
    // mapping may only move back, by a transfer delay's jitter, or forward by 200 ppm).
    EXPECT_LE(f->depth_time, after);
    // Same device stamp, same time, up to the 200 ppm drift the mapping may add over the one
    // frame period between mapping the depth and the color frame (6.6 us) -- or, when a frame
    // in between arrived faster than any before, the transfer delay the mapping took back (a
    // CI run under load saw 2.0 ms). 5 ms stays far inside the half period (16.7 ms) that
    // pairs a color frame with its depth frame.
    if (!f->color.empty()) {
      EXPECT_LE(std::abs(f->color_time - f->depth_time), 5'000'000);
    }
    if (i >= 3) {
      EXPECT_GT(f->depth_time, last_time);
      EXPECT_LE(f->depth_time - last_time, 33'000'000 + 33'000'000 / 4000 + 1);
      EXPECT_GT(f->depth_time - last_time, 20'000'000);
    }
    EXPECT_GT(f->depth_time, before - 1'000'000'000);
    last_time = f->depth_time;
  }
  EXPECT_LE(without_color, 4) << "most frames come with their color";
}

TEST(OpenNi2Dummy, RigYamlIntrinsicsAreScaledToTheStream) {
  OpenNi2Options o = dummyOptions();
  RgbdIntrinsics in;
  in.depth.width = 640;
  in.depth.height = 480;
  in.depth.fx = in.depth.fy = 570.0;
  in.depth.cx = 319.5;
  in.depth.cy = 239.5;
  in.color = in.depth;
  o.intrinsics = in;
  OpenNi2Source source(o);
  const RgbdIntrinsics got = source.intrinsics();
  EXPECT_EQ(got.depth.width, kW);
  EXPECT_DOUBLE_EQ(got.depth.fx, 285.0);
  EXPECT_DOUBLE_EQ(got.depth.cx, 159.5);
  // Not a uniform scale: refused, naming both sizes.
  in.depth.height = 400;
  o.intrinsics = in;
  EXPECT_THROW(OpenNi2Source{o}, DeviceError);
}

TEST(OpenNi2Dummy, RecordsAnOniFileThatOpenNiCannotPlayBack) {
  const fs::path dir = fs::temp_directory_path() / ("air_oni_dummy_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string oni = (dir / "dummy.oni").string();
  {
    OpenNi2Source source(dummyOptions());
    source.grab();
    source.record(oni);
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(source.grab().has_value());
    source.stopRecording();
  }
  // OpenNI's recorder wrote it: its header, and at least the 10 depth frames the source saw
  // (depth is compressed, color is raw RGB: 230400 bytes a frame).
  ASSERT_TRUE(fs::is_regular_file(oni));
  std::ifstream f(oni, std::ios::binary);
  char magic[4] = {};
  f.read(magic, 4);
  EXPECT_EQ(std::string(magic, 4), "NI10");
  EXPECT_GT(fs::file_size(oni), 9u * 230400u);
  // OpenNI's player opens it but would deliver nothing: the source says why instead of waiting.
  OpenNi2Options play;
  play.uri = oni;
  play.intrinsics = dummyIntrinsics();
  try {
    OpenNi2Source source(play);
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("recorded without the cropping property"),
              std::string::npos)
        << e.what();
  }
  if (std::getenv("AIR_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir);
}

TEST(OpenNi2Dummy, OpensByTheNameAirDevicesGives) {
  const auto source = openRgbdSource("openni2:Dummy", dummyIntrinsics());
  EXPECT_NE(source->name().find("(Dummy)"), std::string::npos);
  const auto f = source->grab();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->depth.size(), cv::Size(kW, kH));
}

TEST(OpenNi2Dummy, MissingDevicesAndFilesAreNamed) {
  OpenNi2Options o = dummyOptions();
  o.uri = "/nonexistent/take.oni";
  try {
    OpenNi2Source source(o);
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/take.oni: no such .oni recording"),
              std::string::npos)
        << e.what();
  }
  o.uri = "1d27/0601@99/99";
  try {
    OpenNi2Source source(o);
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("1d27/0601@99/99: OpenNI2 cannot open it"),
              std::string::npos)
        << e.what();
  }
  for (const OpenNi2DeviceInfo& d : OpenNi2Source::listDevices()) EXPECT_FALSE(d.uri.empty());
}

}  // namespace
}  // namespace air::dev
