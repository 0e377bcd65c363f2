// ServoPanTilt, the one place that enforces pan/tilt safety, over a bus that records every pulse:
// limits (clamped, logged, never sent beyond), the speed limit step by step, park, lost boards.
#include <gtest/gtest.h>

#include <cmath>

#include "devices/servo_pan_tilt.hpp"
#include "geometry/errors.hpp"
#include "recording_servo_bus.hpp"

namespace air::dev {
namespace {

using testing::BusLog;
using testing::RecordingServoBus;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

ServoPanTiltOptions manualOptions() {
  ServoPanTiltOptions o;
  o.run_thread = false;
  o.pan.channel = 9;
  o.tilt.channel = 10;
  o.limits = {-60 * kDeg, 60 * kDeg, -30 * kDeg, 30 * kDeg, 1.0};
  return o;
}

struct Rig {
  std::shared_ptr<BusLog> log = std::make_shared<BusLog>();
  ManualClock clock{1'000'000'000};
  std::unique_ptr<ServoPanTilt> drive;
  explicit Rig(const ServoPanTiltOptions& o = manualOptions()) {
    drive = std::make_unique<ServoPanTilt>(std::make_unique<RecordingServoBus>(log), o, clock);
  }
  void tick(double seconds = 0.02) {
    clock.advance(fromSeconds(seconds));
    drive->step();
  }
};

double pulseAt(double angle) {  // the default axis: 1500 us + 1000 us per pi rad
  return 1500.0 + 1000.0 / kPi * angle;
}

TEST(ServoPanTilt, ConfiguresTheBoardWithTheLimitsAndStartsAtPark) {
  Rig rig;
  ASSERT_EQ(rig.log->configured.size(), 2u);
  EXPECT_EQ(std::get<0>(rig.log->configured[0]), 9);
  EXPECT_NEAR(std::get<1>(rig.log->configured[0]), pulseAt(-60 * kDeg), 1e-9);
  EXPECT_NEAR(std::get<2>(rig.log->configured[0]), pulseAt(60 * kDeg), 1e-9);
  EXPECT_NEAR(std::get<1>(rig.log->configured[1]), pulseAt(-30 * kDeg), 1e-9);
  ASSERT_EQ(rig.log->pulses.size(), 2u);
  EXPECT_DOUBLE_EQ(rig.log->pulses[0].us, 1500.0);
  EXPECT_DOUBLE_EQ(rig.log->pulses[1].us, 1500.0);
  // The hardware speed limit is the same speed in pulse units.
  EXPECT_NEAR(rig.log->speed_limits[0].second, 1000.0 / kPi, 1e-9);
}

TEST(ServoPanTilt, MovesAtTheSpeedLimitAndNoFaster) {
  Rig rig;
  rig.drive->command(0.5, -0.2);
  double pan = 0.0, tilt = 0.0;
  for (int i = 1; i <= 40; ++i) {
    rig.tick();
    // 1 rad/s over 20 ms is 0.02 rad per step on each axis until it arrives.
    pan = pan + 0.02 >= 0.5 ? 0.5 : pan + 0.02;
    tilt = tilt - 0.02 <= -0.2 ? -0.2 : tilt - 0.02;
    const MotorReading r = rig.drive->read();
    EXPECT_NEAR(r.pan, pan, 1e-12) << "step " << i;
    EXPECT_NEAR(r.tilt, tilt, 1e-12) << "step " << i;
    EXPECT_EQ(r.moving, pan < 0.5);
  }
  const auto& p = rig.log->pulses;
  EXPECT_NEAR(p.back().us, pulseAt(-0.2), 1e-9);
  for (std::size_t i = 2; i + 2 < p.size(); i += 2)
    EXPECT_LE(std::abs(p[i + 2].us - p[i].us), 0.02 * 1000.0 / kPi + 1e-9);
}

// The moves it sent each axis are counted (MotorReading::pan_moves): a held axis, or one sent
// the angle it has, does not count, so captures at one count share one stop of that servo.
TEST(ServoPanTilt, CountsTheMovesSentEachAxis) {
  Rig rig;
  EXPECT_EQ(rig.drive->read().pan_moves, 0);
  rig.drive->command(0.1, 0.0);
  for (int i = 0; i < 10; ++i) rig.tick();  // 5 steps of 0.02 rad, then idle
  MotorReading r = rig.drive->read();
  EXPECT_FALSE(r.moving);
  EXPECT_EQ(r.pan_moves, 5);
  EXPECT_EQ(r.tilt_moves, 0);
  rig.drive->command(0.1, 0.0);  // the same angles again: nothing sent, nothing counted
  for (int i = 0; i < 5; ++i) rig.tick();
  r = rig.drive->read();
  EXPECT_EQ(r.pan_moves, 5);
  EXPECT_EQ(r.tilt_moves, 0);
  rig.drive->command(0.1, -0.02);
  rig.tick();
  r = rig.drive->read();
  EXPECT_EQ(r.pan_moves, 5);
  EXPECT_EQ(r.tilt_moves, 1);
}

TEST(ServoPanTilt, RampsASlowMoveAtTheSpeedAskedAndParksAtFullSpeed) {
  Rig rig;
  rig.drive->command(0.2, 0.0, 0.25);  // a quarter of the 1 rad/s limit
  for (int i = 1; i <= 10; ++i) {
    rig.tick();
    EXPECT_NEAR(rig.drive->read().pan, 0.005 * i, 1e-12) << "step " << i;
  }
  // A speed above the limit is the limit; a negative or non-finite one is refused.
  rig.drive->command(0.0, 0.0, 5.0);
  rig.tick();
  EXPECT_NEAR(rig.drive->read().pan, 0.05 - 0.02, 1e-12);
  EXPECT_THROW(rig.drive->command(0.0, 0.0, -1.0), InvalidInput);
  EXPECT_THROW(rig.drive->command(0.0, 0.0, std::nan("")), InvalidInput);
  // The two-argument command moves at full speed again.
  rig.drive->command(0.5, 0.0, 0.1);
  rig.drive->command(0.5, 0.0);
  const double before = rig.drive->read().pan;
  rig.tick();
  EXPECT_NEAR(rig.drive->read().pan, before + 0.02, 1e-12);
}

TEST(ServoPanTilt, ACommandBeyondALimitIsClampedLoggedAndNeverSent) {
  std::vector<std::string> logged;
  ServoPanTiltOptions o = manualOptions();
  o.log = [&](const std::string& line) { logged.push_back(line); };
  Rig rig(o);
  rig.drive->command(100 * kDeg, -45 * kDeg);
  for (int i = 0; i < 200; ++i) rig.tick();
  ASSERT_EQ(logged.size(), 2u);
  EXPECT_NE(logged[0].find("pan command 100.0 deg is beyond the limit 60.0 deg"), std::string::npos)
      << logged[0];
  EXPECT_NE(logged[1].find("tilt command -45.0 deg is beyond the limit -30.0 deg"),
            std::string::npos);
  for (const auto& pulse : rig.log->pulses) {
    if (pulse.channel == 9) {
      EXPECT_LE(pulse.us, pulseAt(60 * kDeg) + 1e-9);
    } else {
      EXPECT_GE(pulse.us, pulseAt(-30 * kDeg) - 1e-9);
    }
  }
  EXPECT_NEAR(rig.drive->read().pan, 60 * kDeg, 1e-12);
  EXPECT_NEAR(rig.log->pulses.back().us, pulseAt(-30 * kDeg), 1e-9);
}

TEST(ServoPanTilt, AStalledCallerSlowsMotionInsteadOfJumping) {
  Rig rig;
  rig.drive->command(1.0, 0.0);
  rig.tick(1.0);  // one step after a second: at most five ticks' worth of motion
  EXPECT_NEAR(rig.drive->read().pan, 0.1, 1e-12);
}

TEST(ServoPanTilt, AnIdlePeriodDoesNotCountTowardsTheNextMove) {
  Rig rig;
  rig.clock.advance(fromSeconds(10.0));  // idle, nobody steps
  rig.drive->command(0.3, 0.0);
  rig.tick(0.02);
  EXPECT_NEAR(rig.drive->read().pan, 0.02, 1e-12);
}

TEST(ServoPanTilt, ALostBoardStopsMotionAndIsReported) {
  std::vector<std::string> logged;
  ServoPanTiltOptions o = manualOptions();
  o.log = [&](const std::string& line) { logged.push_back(line); };
  Rig rig(o);
  rig.drive->command(0.5, 0.0);
  for (int i = 0; i < 5; ++i) rig.tick();
  const std::size_t sent = rig.log->pulses.size();
  rig.log->fail = true;
  rig.tick();
  EXPECT_FALSE(rig.drive->connected());
  EXPECT_NE(rig.drive->lostReason().find("cable pulled"), std::string::npos);
  ASSERT_FALSE(logged.empty());
  EXPECT_NE(logged.back().find("connection lost"), std::string::npos) << logged.back();
  EXPECT_NE(logged.back().find("motion stopped at pan 5.7 deg"), std::string::npos)
      << logged.back();
  const MotorReading r = rig.drive->read();
  EXPECT_FALSE(r.moving);
  EXPECT_NEAR(r.pan, 0.1, 1e-12);
  EXPECT_THROW(rig.drive->command(0.0, 0.0), DeviceError);
  rig.log->fail = false;  // even if the board came back, this drive stays stopped
  rig.tick();
  EXPECT_EQ(rig.log->pulses.size(), sent);
}

TEST(ServoPanTilt, RefusesUnsafeOptions) {
  auto log = std::make_shared<BusLog>();
  ManualClock clock;
  auto make = [&](const ServoPanTiltOptions& o) {
    return ServoPanTilt(std::make_unique<RecordingServoBus>(log), o, clock);
  };
  ServoPanTiltOptions o = manualOptions();
  o.park_pan = 70 * kDeg;
  EXPECT_THROW(make(o), InvalidInput);
  o = manualOptions();
  o.limits.pan_max = 100 * kDeg;  // needs 2056 us, beyond the servo's 2000 us
  try {
    make(o);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("pan.limits"), std::string::npos) << e.what();
  }
  o = manualOptions();
  o.tilt.channel = o.pan.channel;
  EXPECT_THROW(make(o), InvalidInput);
  o = manualOptions();
  o.limits.max_speed = 0.0;
  EXPECT_THROW(make(o), InvalidInput);
  Rig rig;
  EXPECT_THROW(rig.drive->command(std::nan(""), 0.0), InvalidInput);
}

TEST(ServoPanTilt, ReversedAxisAndItsOwnCentre) {
  ServoPanTiltOptions o = manualOptions();
  o.tilt.reversed = true;
  o.tilt.centre_us = 1450.0;
  Rig rig(o);
  rig.drive->command(0.0, 0.1);
  for (int i = 0; i < 10; ++i) rig.tick();
  EXPECT_NEAR(rig.log->pulses.back().us, 1450.0 - 1000.0 / kPi * 0.1, 1e-9);
}

TEST(ServoPanTilt, WithItsThreadItParksOnClose) {
  auto log = std::make_shared<BusLog>();
  ServoPanTiltOptions o = manualOptions();
  o.run_thread = true;
  o.limits.max_speed = 5.0;  // keeps the test short
  {
    ServoPanTilt drive(std::make_unique<RecordingServoBus>(log), o);
    drive.command(0.2, 0.1);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (drive.read().moving && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_NEAR(drive.read().pan, 0.2, 1e-12);
  }
  EXPECT_DOUBLE_EQ(log->pulses.back().us, 1500.0);
  EXPECT_DOUBLE_EQ(log->pulses[log->pulses.size() - 2].us, 1500.0);
}

}  // namespace
}  // namespace air::dev
