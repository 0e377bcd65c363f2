#pragma once
// A servo bus that records what it is told, for tests of the policy above it (ServoPanTilt).
#include <memory>
#include <string>
#include <vector>

#include "devices/servo_bus.hpp"
#include "ports/device_ports.hpp"

namespace air::dev::testing {

struct BusLog {
  struct Pulse {
    int channel;
    double us;
  };
  std::vector<Pulse> pulses;
  std::vector<std::tuple<int, double, double>> configured;
  std::vector<std::pair<int, double>> speed_limits;
  bool fail = false;  // every call from now on throws DeviceError, as a lost board does
};

class RecordingServoBus final : public ServoBus {
 public:
  explicit RecordingServoBus(std::shared_ptr<BusLog> log) : log_(std::move(log)) {}
  std::string name() const override { return "recording bus"; }
  void configureServo(int channel, double min_us, double max_us) override {
    check();
    log_->configured.emplace_back(channel, min_us, max_us);
  }
  void setPulse(int channel, double us) override {
    check();
    log_->pulses.push_back({channel, us});
  }
  void setSpeedLimit(int channel, double us_per_second) override {
    log_->speed_limits.emplace_back(channel, us_per_second);
  }
  bool connected() const override { return !log_->fail; }

 private:
  void check() const {
    if (log_->fail) throw DeviceError("recording bus: cable pulled");
  }
  std::shared_ptr<BusLog> log_;
};

}  // namespace air::dev::testing
