#include "devices/maestro_board.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/errors.hpp"
#include "ports/device_ports.hpp"

namespace air::dev {

MaestroBoard::MaestroBoard(std::unique_ptr<UsbTransport> transport, int channels)
    : transport_(std::move(transport)), channels_(channels) {
  if (!transport_) throw InvalidInput("MaestroBoard: no USB transport");
  if (channels_ < 1 || channels_ > 24) throw InvalidInput("MaestroBoard: channels must be 1-24");
  request(kRequestClearErrors, 0, 0);
}

std::unique_ptr<MaestroBoard> MaestroBoard::open(const std::string& serial) {
  auto transport =
      openLibusbDevice(kVendorId, {kMicro6, kMini12, kMini18, kMini24}, "Pololu Maestro", serial);
  return std::make_unique<MaestroBoard>(std::move(transport));
}

std::string MaestroBoard::name() const {
  return "Maestro, " + transport_->name();
}

bool MaestroBoard::connected() const {
  return !transport_->lost();
}

void MaestroBoard::request(std::uint8_t req, std::uint16_t value, std::uint16_t index) {
  transport_->controlTransfer(kRequestTypeOut, req, value, index, nullptr, 0, kTimeoutMs);
}

void MaestroBoard::checkChannel(int channel) const {
  if (channel < 0 || channel >= channels_)
    throw InvalidInput(name() + ": channel " + std::to_string(channel) + " does not exist (0-" +
                       std::to_string(channels_ - 1) + ")");
}

void MaestroBoard::configureServo(int channel, double min_us, double max_us) {
  checkChannel(channel);
  // The Maestro's hardware accepts 64-4080 us targets (quarter-us values fit 14 bits).
  if (!(min_us >= 64.0) || !(max_us > min_us) || max_us > 4080.0)
    throw InvalidInput(name() + ": servo pulse range must lie within 64-4080 us");
  // No acceleration limit: the speed limit (and ServoPanTilt's ramp) shape the motion.
  request(kRequestSetServoVariable, 0, static_cast<std::uint16_t>(channel | 0x80));
}

void MaestroBoard::setPulse(int channel, double microseconds) {
  checkChannel(channel);
  const long quarter = std::lround(microseconds * 4.0);
  if (quarter < 256 || quarter > 16320)
    throw InvalidInput(name() + ": pulse " + std::to_string(microseconds) +
                       " us is outside what a Maestro can send");
  request(kRequestSetTarget, static_cast<std::uint16_t>(quarter),
          static_cast<std::uint16_t>(channel));
}

void MaestroBoard::setSpeedLimit(int channel, double us_per_second) {
  checkChannel(channel);
  // Units of 0.25 us per 10 ms: us/s * 4 quarter-us/us * 0.01 s. Rounded up so the board never
  // limits below the speed ServoPanTilt ramps at; 0 would mean unlimited, so at least 1.
  const double units = us_per_second * 4.0 * 0.01;
  const auto speed = static_cast<std::uint16_t>(
      std::clamp(std::ceil(units), us_per_second > 0.0 ? 1.0 : 0.0, 3968.0));
  request(kRequestSetServoVariable, speed, static_cast<std::uint16_t>(channel));
}

}  // namespace air::dev
