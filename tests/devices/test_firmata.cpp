// StandardFirmata over a real serial channel: FirmataBoard opens the slave side of a
// pseudo-terminal pair through libserialport, and a simulated StandardFirmata board answers on
// the master side with the protocol's bytes. The tests check the exact bytes on the wire, the
// handshake and its timeouts, pins above 15, a pan/tilt sweep under ServoPanTilt's limits, and a
// board that goes away mid-sweep.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "devices/device_factory.hpp"
#include "devices/firmata_board.hpp"
#include "devices/servo_pan_tilt.hpp"
#include "firmata_simulator.hpp"
#include "geometry/errors.hpp"

namespace air::dev {
namespace {

using testing::FirmataSimulator;
using testing::SimulatedBoard;
using Bytes = std::vector<std::uint8_t>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

FirmataOptions fastOptions() {
  FirmataOptions o;
  o.startup_timeout = 2.0;
  o.reply_timeout = 1.0;
  return o;
}

std::uint8_t lsb(int v) {
  return static_cast<std::uint8_t>(v & 0x7F);
}
std::uint8_t msb(int v) {
  return static_cast<std::uint8_t>((v >> 7) & 0x7F);
}
int pulseAt(double angle) {
  return static_cast<int>(std::lround(1500.0 + 1000.0 / kPi * angle));
}
Bytes analog(int pin, int value) {
  return {static_cast<std::uint8_t>(0xE0 | pin), lsb(value), msb(value)};
}
Bytes servoConfig(int pin, int lo, int hi) {
  return {0xF0, 0x70, static_cast<std::uint8_t>(pin), lsb(lo), msb(lo), lsb(hi), msb(hi), 0xF7};
}
void append(Bytes& a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
}

const Bytes kHandshake = {0xF9, 0xF0, 0x79, 0xF7, 0xF0, 0x6B, 0xF7};

ServoPanTiltOptions sweepOptions() {
  ServoPanTiltOptions o;
  o.run_thread = false;
  o.pan.channel = 9;
  o.tilt.channel = 10;
  o.limits = {-60 * kDeg, 60 * kDeg, -30 * kDeg, 30 * kDeg, 1.0};
  return o;
}

TEST(Firmata, HandshakeAsksVersionFirmwareAndCapabilities) {
  FirmataSimulator sim;
  FirmataBoard board(sim.slavePath(), fastOptions());
  EXPECT_EQ(sim.received(), kHandshake);
  EXPECT_EQ(board.info().protocol_major, 2);
  EXPECT_EQ(board.info().protocol_minor, 5);
  EXPECT_EQ(board.info().firmware, "StandardFirmata.ino");
  ASSERT_EQ(board.info().pin_modes.size(), 20u);
  EXPECT_TRUE(board.info().supportsServo(9));
  EXPECT_FALSE(board.info().supportsServo(0));
  EXPECT_FALSE(board.info().supportsServo(14));  // A0: analog and digital, no servo
  EXPECT_EQ(board.info().pin_modes[14], (std::vector<int>{0, 1, 2}));
  EXPECT_NE(board.name().find("StandardFirmata.ino (protocol 2.5) on " + sim.slavePath()),
            std::string::npos)
      << board.name();
}

TEST(Firmata, PanTiltSweepSendsExactlyTheseBytes) {
  FirmataSimulator sim;
  ManualClock clock(1'000'000'000);
  auto board = std::make_unique<FirmataBoard>(sim.slavePath(), fastOptions());
  ServoPanTilt drive(std::move(board), sweepOptions(), clock);

  Bytes expected = kHandshake;
  append(expected, servoConfig(9, pulseAt(-60 * kDeg), pulseAt(60 * kDeg)));  // 1167..1833
  append(expected, {0xF4, 9, 4});
  append(expected, servoConfig(10, pulseAt(-30 * kDeg), pulseAt(30 * kDeg)));  // 1333..1667
  append(expected, {0xF4, 10, 4});
  append(expected, analog(9, 1500));  // park
  append(expected, analog(10, 1500));

  // The sweep: pan to +20 deg and back to -20 deg while tilt goes to +10 deg, at 1 rad/s in 20 ms
  // steps (0.02 rad each), as the servo frames of a real run.
  double pan = 0.0, tilt = 0.0;
  const double step = 1.0 * toSeconds(20'000'000);
  const auto towards = [step](double from, double to) {
    return std::abs(to - from) <= step ? to : from + (to > from ? step : -step);
  };
  const auto to = [&](double pan_target, double tilt_target) {
    drive.command(pan_target, tilt_target);
    while (pan != pan_target || tilt != tilt_target) {
      clock.advance(20'000'000);
      drive.step();
      pan = towards(pan, pan_target);
      tilt = towards(tilt, tilt_target);
      append(expected, analog(9, pulseAt(pan)));
      append(expected, analog(10, pulseAt(tilt)));
    }
  };
  to(20 * kDeg, 10 * kDeg);
  to(-20 * kDeg, 10 * kDeg);
  to(0.0, 0.0);
  ASSERT_TRUE(sim.waitForBytes(expected.size(), 5.0));
  EXPECT_EQ(sim.received(), expected);
  // And the board saw what StandardFirmata would: pins in servo mode with their ranges.
  EXPECT_EQ(sim.pinMode(9), 4);
  EXPECT_EQ(sim.servoRange(9), (std::pair<int, int>{1167, 1833}));
  EXPECT_EQ(sim.servoRange(10), (std::pair<int, int>{1333, 1667}));
  EXPECT_EQ(sim.servoWrites().back().pulse_us, 1500);
}

TEST(Firmata, CommandBeyondALimitIsClampedLoggedNeverSent) {
  FirmataSimulator sim;
  ManualClock clock(1'000'000'000);
  std::vector<std::string> logged;
  ServoPanTiltOptions o = sweepOptions();
  o.log = [&](const std::string& line) { logged.push_back(line); };
  ServoPanTilt drive(std::make_unique<FirmataBoard>(sim.slavePath(), fastOptions()), o, clock);
  drive.command(95 * kDeg, -50 * kDeg);
  for (int i = 0; i < 120; ++i) {
    clock.advance(20'000'000);
    drive.step();
  }
  EXPECT_FALSE(drive.read().moving);
  ASSERT_GE(logged.size(), 2u);
  EXPECT_NE(logged[0].find("pan command 95.0 deg is beyond the limit 60.0 deg: clamped"),
            std::string::npos)
      << logged[0];
  EXPECT_NE(logged[1].find("tilt command -50.0 deg is beyond the limit -30.0 deg: clamped"),
            std::string::npos)
      << logged[1];
  // Read every analog message off the wire: none for an angle beyond a limit.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const Bytes wire = sim.received();
  int max_pan = 0, min_tilt = 100000, last_pan = 0, last_tilt = 0;
  for (std::size_t i = 0; i + 2 < wire.size(); ++i) {
    if (wire[i] == 0xE9) max_pan = std::max(max_pan, last_pan = wire[i + 1] | (wire[i + 2] << 7));
    if (wire[i] == 0xEA)
      min_tilt = std::min(min_tilt, last_tilt = wire[i + 1] | (wire[i + 2] << 7));
  }
  EXPECT_EQ(max_pan, pulseAt(60 * kDeg));
  EXPECT_EQ(last_pan, pulseAt(60 * kDeg));
  EXPECT_EQ(min_tilt, pulseAt(-30 * kDeg));
  EXPECT_EQ(last_tilt, pulseAt(-30 * kDeg));
}

TEST(Firmata, PinsAbove15UseExtendedAnalog) {
  SimulatedBoard mega;
  mega.pins = 70;
  mega.servo_pins = {2, 3, 16, 17, 44};
  FirmataSimulator sim(mega);
  FirmataBoard board(sim.slavePath(), fastOptions());
  sim.clearReceived();
  board.configureServo(44, 1000, 2000);
  board.setPulse(44, 1234.4);
  board.setPulse(3, 1500);
  const Bytes expected = {0xF0,      0x70,      44,   lsb(1000), msb(1000), lsb(2000), msb(2000),
                          0xF7,      0xF4,      44,   4,         0xF0,      0x6F,      44,
                          lsb(1234), msb(1234), 0xF7, 0xE3,      0x5C,      0x0B};
  ASSERT_TRUE(sim.waitForBytes(expected.size(), 2.0));
  EXPECT_EQ(sim.received(), expected);
  ASSERT_FALSE(sim.servoWrites().empty());
  EXPECT_EQ(sim.servoWrites()[0].pin, 44);
  EXPECT_EQ(sim.servoWrites()[0].pulse_us, 1234);
}

TEST(Firmata, RefusesPinsThatCannotDriveServosAndPulsesReadAsDegrees) {
  FirmataSimulator sim;
  FirmataBoard board(sim.slavePath(), fastOptions());
  try {
    board.configureServo(14, 1000, 2000);
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("pin 14 cannot drive a servo on this board (servo "
                                         "pins: 2 3 4 5 6 7 8 9 10 11 12 13)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(board.configureServo(9, 500, 2000), InvalidInput);  // 500 would mean degrees
  EXPECT_THROW(board.setPulse(9, 200), InvalidInput);
}

TEST(Firmata, NoAnswerTimesOutNamingThePortAndTheFix) {
  SimulatedBoard silent;
  silent.answer_version = false;
  FirmataSimulator sim(silent);
  FirmataOptions o = fastOptions();
  o.startup_timeout = 0.8;
  o.query_interval = 0.2;
  const auto start = std::chrono::steady_clock::now();
  try {
    FirmataBoard board(sim.slavePath(), o);
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(sim.slavePath()), std::string::npos) << what;
    EXPECT_NE(what.find("is StandardFirmata uploaded"), std::string::npos) << what;
  }
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(waited, 0.8);
  EXPECT_LT(waited, 2.0);  // the timeout, not much more
  // It kept asking: a query at 0.25 s and then every 0.2 s until 0.8 s.
  const Bytes got = sim.received();
  EXPECT_GE(std::count(got.begin(), got.end(), 0xF9), 3);
}

TEST(Firmata, OldFirmwareWithoutCapabilityQueryIsRefused) {
  SimulatedBoard old;
  old.answer_capabilities = false;
  FirmataSimulator sim(old);
  FirmataOptions o = fastOptions();
  o.reply_timeout = 0.3;
  try {
    FirmataBoard board(sim.slavePath(), o);
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("did not answer the capability query"), std::string::npos)
        << e.what();
  }
}

TEST(Firmata, ABoardUnpluggedMidSweepStopsMotionAndIsReported) {
  FirmataSimulator sim;
  ManualClock clock(1'000'000'000);
  std::vector<std::string> logged;
  ServoPanTiltOptions o = sweepOptions();
  o.log = [&](const std::string& line) { logged.push_back(line); };
  ServoPanTilt drive(std::make_unique<FirmataBoard>(sim.slavePath(), fastOptions()), o, clock);
  drive.command(40 * kDeg, 0.0);
  for (int i = 0; i < 10; ++i) {
    clock.advance(20'000'000);
    drive.step();
  }
  sim.hangUp();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (drive.connected() && std::chrono::steady_clock::now() < deadline) {
    clock.advance(20'000'000);
    drive.step();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(drive.connected());
  EXPECT_NE(drive.lostReason().find(sim.slavePath()), std::string::npos) << drive.lostReason();
  ASSERT_FALSE(logged.empty());
  EXPECT_NE(logged.back().find("connection lost"), std::string::npos) << logged.back();
  EXPECT_FALSE(drive.read().moving);
  EXPECT_LT(drive.read().pan, 40 * kDeg);
  EXPECT_THROW(drive.command(0.0, 0.0), DeviceError);
}

TEST(Firmata, RealTimeSweepKeepsTheSpeedLimitAndParksOnClose) {
  FirmataSimulator sim;
  ServoPanTiltOptions o = sweepOptions();
  o.run_thread = true;
  o.limits.max_speed = 1.5;
  {
    ServoPanTilt drive(std::make_unique<FirmataBoard>(sim.slavePath(), fastOptions()), o);
    drive.command(0.3, 0.0);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    while (drive.read().moving && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::vector<testing::ServoWrite> pan;
  for (const auto& w : sim.servoWrites())
    if (w.pin == 9) pan.push_back(w);
  ASSERT_GT(pan.size(), 10u);
  const auto peak = std::max_element(
      pan.begin(), pan.end(), [](const auto& a, const auto& b) { return a.pulse_us < b.pulse_us; });
  EXPECT_EQ(peak->pulse_us, pulseAt(0.3));
  // 0.3 rad at 1.5 rad/s takes 0.2 s; a faster ramp would have broken the limit (the 10 %
  // allows for the board receiving a burst late).
  const double ramp = std::chrono::duration<double>(peak->when - pan.front().when).count();
  EXPECT_GE(ramp, 0.18);
  EXPECT_EQ(pan.back().pulse_us, 1500);  // parked on close
}

TEST(Firmata, TheDeviceNameOpensAGuardedDrive) {
  FirmataSimulator sim;
  ServoPanTiltOptions o;
  o.limits.max_speed = 5.0;
  auto drive = openPanTiltDrive("firmata:" + sim.slavePath() + ",pan=5,tilt=6", o);
  EXPECT_NE(
      drive->name().find("pan/tilt on StandardFirmata.ino (protocol 2.5) on " + sim.slavePath()),
      std::string::npos)
      << drive->name();
  drive->command(0.1, 0.0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (drive->read().moving && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  drive.reset();  // parks
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(sim.pinMode(5), 4);
  EXPECT_EQ(sim.pinMode(6), 4);
  int peak = 0;
  for (const auto& w : sim.servoWrites())
    if (w.pin == 5) peak = std::max(peak, w.pulse_us);
  EXPECT_EQ(peak, pulseAt(0.1));
  EXPECT_EQ(sim.servoWrites().back().pulse_us, 1500);
}

TEST(Firmata, AMissingPortSaysSo) {
  try {
    FirmataBoard board("/dev/ttyACM-air-test-missing", fastOptions());
    FAIL() << "no exception";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("no such serial port"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace air::dev
