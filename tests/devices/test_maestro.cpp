// The Pololu Maestro driver's USB control requests, checked exactly through a transport that
// records them (the seam the libusb transport sits behind), and the real libusb transport on a
// machine without a Maestro.
#include <gtest/gtest.h>

#include <cmath>

#include "devices/maestro_board.hpp"
#include "devices/servo_pan_tilt.hpp"
#include "geometry/errors.hpp"

namespace air::dev {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Request {
  std::uint8_t type, request;
  std::uint16_t value, index;
  bool operator==(const Request& o) const {
    return type == o.type && request == o.request && value == o.value && index == o.index;
  }
};

std::ostream& operator<<(std::ostream& os, const Request& r) {
  return os << "{0x" << std::hex << int(r.type) << ", 0x" << int(r.request) << std::dec << ", "
            << r.value << ", " << r.index << "}";
}

struct UsbLog {
  std::vector<Request> requests;
  bool unplugged = false;
};

class RecordingTransport final : public UsbTransport {
 public:
  explicit RecordingTransport(std::shared_ptr<UsbLog> log) : log_(std::move(log)) {}
  std::string name() const override { return "USB 1ffb:0089 (recording)"; }
  bool lost() const override { return log_->unplugged; }
  int controlTransfer(std::uint8_t type, std::uint8_t request, std::uint16_t value,
                      std::uint16_t index, std::uint8_t*, std::uint16_t length, unsigned) override {
    if (log_->unplugged) throw DeviceError(name() + ": LIBUSB_ERROR_NO_DEVICE");
    log_->requests.push_back({type, request, value, index});
    return length;
  }

 private:
  std::shared_ptr<UsbLog> log_;
};

ServoPanTiltOptions maestroOptions() {
  ServoPanTiltOptions o;
  o.run_thread = false;
  o.pan.channel = 0;
  o.tilt.channel = 1;
  o.limits = {-1.0, 1.0, -0.5, 0.5, 1.0};
  return o;
}

std::uint16_t quarterUs(double angle) {
  return static_cast<std::uint16_t>(std::lround(4.0 * (1500.0 + 1000.0 / kPi * angle)));
}

TEST(Maestro, OpeningConfiguresSpeedAccelerationAndParks) {
  auto log = std::make_shared<UsbLog>();
  ManualClock clock;
  ServoPanTilt drive(std::make_unique<MaestroBoard>(std::make_unique<RecordingTransport>(log), 6),
                     maestroOptions(), clock);
  // 1 rad/s = 318.3 us/s = 12.7 units of 0.25 us per 10 ms, rounded up to 13.
  const std::vector<Request> expected = {
      {0x40, 0x86, 0, 0},     // clear errors
      {0x40, 0x84, 0, 0x80},  // pan: no acceleration limit
      {0x40, 0x84, 13, 0},    // pan: speed
      {0x40, 0x84, 0, 0x81},  // tilt: no acceleration limit
      {0x40, 0x84, 13, 1},    // tilt: speed
      {0x40, 0x85, 6000, 0},  // park: 1500 us = 6000 quarter-us
      {0x40, 0x85, 6000, 1},
  };
  EXPECT_EQ(log->requests, expected);
}

TEST(Maestro, SweepSendsTargetsInQuarterMicroseconds) {
  auto log = std::make_shared<UsbLog>();
  ManualClock clock;
  ServoPanTilt drive(std::make_unique<MaestroBoard>(std::make_unique<RecordingTransport>(log), 6),
                     maestroOptions(), clock);
  log->requests.clear();
  drive.command(0.05, -2.0);  // tilt beyond its -0.5 rad limit: clamped
  std::vector<Request> expected;
  double pan = 0.0, tilt = 0.0;
  for (int i = 0; i < 30; ++i) {
    clock.advance(20'000'000);
    drive.step();
    const double step = 1.0 * toSeconds(20'000'000);
    const double np = std::abs(0.05 - pan) <= step ? 0.05 : pan + step;
    const double nt = std::abs(-0.5 - tilt) <= step ? -0.5 : tilt - step;
    if (np == pan && nt == tilt) continue;
    pan = np;
    tilt = nt;
    expected.push_back({0x40, 0x85, quarterUs(pan), 0});
    expected.push_back({0x40, 0x85, quarterUs(tilt), 1});
  }
  EXPECT_EQ(log->requests, expected);
  EXPECT_EQ(log->requests.back().value, quarterUs(-0.5));  // 1340.85 us -> 5363
  for (const Request& r : log->requests) {
    if (r.index == 1) {
      EXPECT_GE(r.value, quarterUs(-0.5));
    }
  }
}

TEST(Maestro, AnUnpluggedBoardStopsTheDrive) {
  auto log = std::make_shared<UsbLog>();
  ManualClock clock;
  ServoPanTilt drive(std::make_unique<MaestroBoard>(std::make_unique<RecordingTransport>(log), 6),
                     maestroOptions(), clock);
  drive.command(0.5, 0.0);
  clock.advance(20'000'000);
  drive.step();
  log->unplugged = true;
  clock.advance(20'000'000);
  drive.step();
  EXPECT_FALSE(drive.connected());
  EXPECT_NE(drive.lostReason().find("LIBUSB_ERROR_NO_DEVICE"), std::string::npos);
  EXPECT_THROW(drive.command(0.0, 0.0), DeviceError);
}

TEST(Maestro, ChecksChannelsAndPulseRanges) {
  auto log = std::make_shared<UsbLog>();
  MaestroBoard board(std::make_unique<RecordingTransport>(log), 6);
  EXPECT_THROW(board.setPulse(6, 1500), InvalidInput);
  EXPECT_THROW(board.configureServo(0, 10, 2000), InvalidInput);
  EXPECT_THROW(board.setPulse(0, 5000), InvalidInput);
}

TEST(Maestro, LibusbTransportSaysWhenNoMaestroIsPlugged) {
  // This machine has no Maestro; the real libusb path must say so by name (or say USB is not
  // available at all, as in containers without /dev/bus/usb).
  try {
    auto board = MaestroBoard::open();
    GTEST_SKIP() << "a Maestro is plugged in: " << board->name();
  } catch (const DeviceError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("Pololu Maestro"), std::string::npos) << what;
    EXPECT_TRUE(what.find("1ffb") != std::string::npos ||
                what.find("USB is not available") != std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace air::dev
