// MotorTrack: the motor angles at a frame's capture time (design.md §3 "The pipeline pairs a
// depth frame with motor angles interpolated at that frame's time"). Linear motion is the
// reference: interpolation between two readings of it must be exact.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "geometry/errors.hpp"
#include "rig/motor_track.hpp"

namespace air {
namespace {

constexpr Timestamp kMs = 1'000'000;

MotorReading reading(Timestamp t, double pan, double tilt, bool moving = true) {
  MotorReading r;
  r.time = t;
  r.pan = pan;
  r.tilt = tilt;
  r.moving = moving;
  return r;
}

TEST(MotorTrack, InterpolatesLinearlyBetweenTheReadingsAroundTheTime) {
  MotorTrack track;
  track.push(reading(0, 0.0, 0.2));
  track.push(reading(100 * kMs, 0.1, 0.0));
  track.push(reading(200 * kMs, 0.3, 0.0));
  const std::optional<PanTilt> a = track.at(25 * kMs);
  ASSERT_TRUE(a);
  // Linear motion: exact up to rounding (1e-15 rad).
  EXPECT_NEAR(a->pan, 0.025, 1e-15);
  EXPECT_NEAR(a->tilt, 0.15, 1e-15);
  const std::optional<PanTilt> b = track.at(150 * kMs);
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->pan, 0.2, 1e-15);
  EXPECT_NEAR(b->tilt, 0.0, 1e-15);
  // At a reading: that reading.
  EXPECT_DOUBLE_EQ(track.at(100 * kMs)->pan, 0.1);
}

TEST(MotorTrack, HoldsOrExtrapolatesALittleAtTheEndsAndNoFurther) {
  MotorTrackOptions options;
  options.max_extrapolation = 50 * kMs;
  MotorTrack track(options);
  EXPECT_FALSE(track.at(0));  // empty
  track.push(reading(100 * kMs, 0.1, 0.0, true));
  track.push(reading(200 * kMs, 0.2, -0.1, true));
  // Before the first: the first, held.
  EXPECT_DOUBLE_EQ(track.at(60 * kMs)->pan, 0.1);
  EXPECT_FALSE(track.at(49 * kMs));
  // After the last while moving: the last two readings' velocity, carried on.
  const std::optional<PanTilt> ahead = track.at(240 * kMs);
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(ahead->pan, 0.24, 1e-12);
  EXPECT_NEAR(ahead->tilt, -0.14, 1e-12);
  EXPECT_FALSE(track.at(251 * kMs));
  // A last reading that stands still is held.
  track.push(reading(300 * kMs, 0.3, 0.0, false));
  EXPECT_DOUBLE_EQ(track.at(340 * kMs)->pan, 0.3);
}

TEST(MotorTrack, KeepsTimeOrderReplacesEqualTimesAndStaysBounded) {
  MotorTrackOptions options;
  options.capacity = 4;
  MotorTrack track(options);
  track.push(reading(0, 0.0, 0.0));
  track.push(reading(200 * kMs, 0.2, 0.0));
  track.push(reading(100 * kMs, 0.5, 0.0));  // late, inserted in order
  EXPECT_DOUBLE_EQ(track.at(150 * kMs)->pan, 0.35);
  track.push(reading(100 * kMs, 0.1, 0.0));  // same time: replaces
  EXPECT_DOUBLE_EQ(track.at(150 * kMs)->pan, 0.15);
  EXPECT_EQ(track.size(), 3u);
  track.push(reading(300 * kMs, 0.3, 0.0));
  track.push(reading(400 * kMs, 0.4, 0.0));
  EXPECT_EQ(track.size(), 4u);  // the oldest went
  EXPECT_FALSE(track.at(0));    // more than max_extrapolation before the oldest kept (100 ms)
  EXPECT_EQ(track.latest()->time, 400 * kMs);
  track.clear();
  EXPECT_EQ(track.size(), 0u);
  EXPECT_FALSE(track.latest());
}

TEST(MotorTrack, DoesNotInterpolateAcrossAGapInTheReadings) {
  MotorTrackOptions options;
  options.max_gap = 500 * kMs;
  options.max_extrapolation = 50 * kMs;
  MotorTrack track(options);
  track.push(reading(0, 0.0, 0.0));
  track.push(reading(1000 * kMs, 1.0, 0.0));
  EXPECT_FALSE(track.at(500 * kMs));
  EXPECT_DOUBLE_EQ(track.at(30 * kMs)->pan, 0.0);
  EXPECT_DOUBLE_EQ(track.at(970 * kMs)->pan, 1.0);
  // ... unless the platform stood still on both sides of the gap: it stood there throughout.
  MotorTrack still(options);
  still.push(reading(0, 0.3, 0.1, false));
  still.push(reading(1000 * kMs, 0.3, 0.1, false));
  ASSERT_TRUE(still.at(500 * kMs));
  EXPECT_DOUBLE_EQ(still.at(500 * kMs)->pan, 0.3);
}

TEST(MotorTrack, SaysWhenThePlatformMayBeMoving) {
  MotorTrack track;
  EXPECT_TRUE(track.movingAt(0));  // nothing known
  track.push(reading(0, 0.1, 0.0, false));
  track.push(reading(100 * kMs, 0.1, 0.0, false));
  track.push(reading(200 * kMs, 0.2, 0.0, false));  // angles differ from the one before
  EXPECT_FALSE(track.movingAt(50 * kMs));
  EXPECT_TRUE(track.movingAt(150 * kMs));
  track.push(reading(300 * kMs, 0.2, 0.0, true));
  EXPECT_TRUE(track.movingAt(250 * kMs));
}

TEST(MotorTrack, OneWriterOneReaderSeeConsistentReadings) {
  // The writer pushes a ramp pan = t (seconds) every millisecond, beyond the capacity; whatever
  // the reader asks for just behind the newest reading must be on the ramp (interpolating a
  // line gives the line), however the two threads interleave.
  // 50 s of readings kept: the time the reader asks for may be a batch (1 s) stale by the time it
  // asks, and must still lie between kept readings.
  MotorTrackOptions options;
  options.capacity = 50000;
  MotorTrack track(options);
  track.push(reading(0, 0.0, 0.0));
  constexpr int kReadings = 60000;
  std::atomic<Timestamp> pushed{0};
  std::atomic<int> checked{0};
  std::thread writer([&] {
    for (int k = 1; k <= kReadings; ++k) {
      const Timestamp t = static_cast<Timestamp>(k) * kMs;
      track.push(reading(t, toSeconds(t), 0.0));
      pushed.store(t);
      // Every 1000 readings, let the reader in at least once (the two must interleave).
      if (k % 1000 == 0 && k < kReadings) {
        const int seen = checked.load();
        while (checked.load() == seen) std::this_thread::yield();
      }
    }
  });
  double worst = 0.0;
  while (pushed.load() < kReadings * kMs) {
    const Timestamp t = pushed.load() - 5 * kMs + 123'457;  // between readings
    if (t < 0) continue;
    const std::optional<PanTilt> a = track.at(t);
    if (!a) continue;
    worst = std::max(worst, std::abs(a->pan - toSeconds(t)));
    ++checked;
  }
  writer.join();
  EXPECT_GE(checked.load(), kReadings / 1000);
  EXPECT_LT(worst, 1e-9);  // rounding of t / 1e9 and of the interpolation, at t up to 200 s
}

TEST(MotorTrack, InvalidOptionsNameTheField) {
  MotorTrackOptions options;
  options.capacity = 1;
  try {
    MotorTrack track(options);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("capacity"), std::string::npos) << e.what();
  }
  options = MotorTrackOptions();
  options.max_gap = 0;
  EXPECT_THROW(MotorTrack{options}, InvalidInput);
}

}  // namespace
}  // namespace air
