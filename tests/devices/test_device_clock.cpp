// DeviceClockMapper against a simulated device clock whose truth the test knows: a device that
// stamps frames at capture, a transfer delay that varies, and a crystal that runs slow.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "devices/device_clock.hpp"
#include "geometry/errors.hpp"

namespace air::dev {
namespace {

TEST(DeviceClock, RecoversCaptureTimeWithinTheSmallestDelay) {
  DeviceClockMapper mapper;
  std::mt19937 rng(7);
  // Transfer delays of 2-12 ms (USB frame delivery); the smallest seen bounds the error.
  std::uniform_int_distribution<Timestamp> delay_ns(2'000'000, 12'000'000);
  const Timestamp host_at_device_zero = 5'000'000'000;  // the device clock started 5 s in
  Timestamp max_error = 0;
  for (int i = 0; i < 300; ++i) {
    const std::uint64_t device_us = 1000 + static_cast<std::uint64_t>(i) * 33'333;
    const Timestamp capture = host_at_device_zero + static_cast<Timestamp>(device_us) * 1000;
    const Timestamp arrival = capture + delay_ns(rng);
    const Timestamp mapped = mapper.map(device_us, arrival);
    EXPECT_LE(mapped, arrival) << "a frame is never captured after it arrived";
    if (i >= 30) max_error = std::max(max_error, mapped - capture);
    EXPECT_GE(mapped - capture, 0);
  }
  // After 30 frames some delay close to the 2 ms minimum has been seen (the draws are uniform):
  // the estimate is within 1 ms of it, so within 3 ms of the truth.
  EXPECT_LT(max_error, 3'000'000);
}

TEST(DeviceClock, FollowsASlowDeviceCrystal) {
  DeviceClockMapper mapper({1e6, 200.0, 1.0});
  // A crystal 100 ppm slow: device time advances 0.9999 s per host second; constant 3 ms delay.
  const double rate = 1.0 - 100e-6;
  Timestamp last_error = 0;
  for (int i = 0; i < 30 * 120; ++i) {  // two minutes at 30 Hz
    const Timestamp capture = static_cast<Timestamp>(i) * 33'333'333;
    const auto device_us = static_cast<std::uint64_t>(static_cast<double>(capture) * rate / 1000.0);
    const Timestamp arrival = capture + 3'000'000;
    last_error = mapper.map(device_us, arrival) - capture;
  }
  // 100 ppm over 120 s is 12 ms of drift; the mapper may follow at up to 200 ppm, so it stays at
  // the 3 ms delay plus at most a microsecond-rounding step.
  EXPECT_NEAR(static_cast<double>(last_error), 3e6, 0.05e6);
}

TEST(DeviceClock, ADeviceClockThatRestartsRestartsTheEstimate) {
  DeviceClockMapper mapper;
  mapper.map(10'000'000, 20'000'000'000);
  // The device reset: its clock starts at 0 again, 1 s later in host time.
  const Timestamp t = mapper.map(0, 21'000'000'000);
  EXPECT_EQ(t, 21'000'000'000);
  EXPECT_EQ(*mapper.offset(), 21'000'000'000);
}

TEST(DeviceClock, StreamsOfOneDeviceShareItsClock) {
  DeviceClockMapper mapper;
  // Depth n arrives 5 ms after capture, color n 38 ms after (a slower stream): both stamped alike.
  for (int n = 1; n < 20; ++n) {
    const auto us = static_cast<std::uint64_t>(n) * 33'000;
    const Timestamp capture = 7'000'000'000 + static_cast<Timestamp>(us) * 1000;
    const Timestamp depth = mapper.map(us, capture + 5'000'000);
    const Timestamp color = mapper.map(us, capture + 38'000'000);
    EXPECT_EQ(depth, capture + 5'000'000);
    EXPECT_EQ(color, depth) << "one stamp, one time";
  }
}

TEST(DeviceClock, RejectsInvalidOptions) {
  EXPECT_THROW(DeviceClockMapper({0.0, 10.0, 1.0}), InvalidInput);
  EXPECT_THROW(DeviceClockMapper({1e6, -1.0, 1.0}), InvalidInput);
  EXPECT_THROW(DeviceClockMapper({1e6, 10.0, 0.0}), InvalidInput);
}

}  // namespace
}  // namespace air::dev
