#pragma once
// Maps a device's own frame timestamps onto the rig's steady clock (design.md §3: every frame
// carries a capture time from one clock). A device stamps frames when it captures them; the host
// sees them later, after a transfer delay that varies frame to frame. The smallest observed
// (arrival - device time) is the best estimate of the offset between the two clocks, since no
// frame arrives before it was captured; the mapped time is device time + that offset. The
// estimate may only grow slowly (drift_ppm) between frames, so the mapping follows a device
// clock that runs slow, and jumps back (never forward in time) whenever a frame arrives earlier
// than the estimate says it could. One mapper serves all streams of a device (they share its
// clock), so frames may come slightly out of order; a device time more than restart_seconds
// before the latest one (a device reset, a file that loops) restarts the estimate.
#include <cstdint>
#include <optional>
#include <string>

#include "ports/clock.hpp"

namespace air::dev {

struct DeviceClockOptions {
  /// Device ticks per second (OpenNI2 stamps in microseconds).
  double ticks_per_second = 1e6;
  /// How fast the offset may grow between frames, in parts per million of elapsed device time:
  /// covers a device crystal running slower than the host's (a few tens of ppm typically).
  double drift_ppm = 200.0;
  /// A step back in device time larger than this (seconds) means the device clock restarted.
  double restart_seconds = 1.0;
  /// Empty when valid; otherwise names the offending field.
  std::string invalidReason() const;
};

class DeviceClockMapper {
 public:
  explicit DeviceClockMapper(DeviceClockOptions options = {});

  /// The capture time, on the steady clock, of a frame stamped `device_ticks` by the device that
  /// arrived at `arrival` (steady clock). Never later than `arrival`.
  Timestamp map(std::uint64_t device_ticks, Timestamp arrival);

  /// Forgets the offset (after a reconnect the device clock starts again).
  void reset();
  /// The current offset estimate (steady time minus device time, ns), if any frame was mapped.
  std::optional<Timestamp> offset() const;

 private:
  DeviceClockOptions options_;
  std::optional<Timestamp> offset_;
  Timestamp last_device_ns_ = 0;
};

}  // namespace air::dev
