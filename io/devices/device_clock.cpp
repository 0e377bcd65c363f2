#include "devices/device_clock.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "geometry/errors.hpp"

namespace air::dev {

std::string DeviceClockOptions::invalidReason() const {
  if (!(ticks_per_second > 0.0) || !std::isfinite(ticks_per_second))
    return "ticks_per_second: must be positive";
  if (!(drift_ppm >= 0.0) || drift_ppm > 1e5) return "drift_ppm: must be in [0, 1e5]";
  if (!(restart_seconds > 0.0)) return "restart_seconds: must be positive";
  return "";
}

DeviceClockMapper::DeviceClockMapper(DeviceClockOptions options) : options_(options) {
  if (const std::string why = options_.invalidReason(); !why.empty())
    throw InvalidInput("DeviceClockOptions." + why);
}

void DeviceClockMapper::reset() {
  offset_.reset();
  last_device_ns_ = 0;
}

std::optional<Timestamp> DeviceClockMapper::offset() const {
  return offset_;
}

Timestamp DeviceClockMapper::map(std::uint64_t device_ticks, Timestamp arrival) {
  // long double keeps nanosecond precision for device clocks running for years.
  const auto device_ns =
      static_cast<Timestamp>(std::llround(static_cast<long double>(device_ticks) * 1e9L /
                                          static_cast<long double>(options_.ticks_per_second)));
  const Timestamp observed = arrival - device_ns;
  const auto restart = static_cast<Timestamp>(options_.restart_seconds * 1e9);
  if (!offset_ || device_ns + restart < last_device_ns_) {
    offset_ = observed;
    last_device_ns_ = device_ns;
  } else if (device_ns >= last_device_ns_) {
    const Timestamp elapsed = device_ns - last_device_ns_;
    const auto allowed_growth =
        static_cast<Timestamp>(static_cast<double>(elapsed) * options_.drift_ppm * 1e-6);
    // Grow at most by the allowed drift; shrink at once to any earlier arrival.
    offset_ = std::min(observed, *offset_ + allowed_growth);
    last_device_ns_ = device_ns;
  } else {
    offset_ = std::min(observed, *offset_);  // a frame of another stream, slightly out of order
  }
  return device_ns + *offset_;
}

}  // namespace air::dev
