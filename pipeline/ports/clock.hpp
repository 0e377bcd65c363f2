#pragma once
// One steady clock for every frame and motor reading (design.md §3). Timestamps are nanoseconds.
#include <atomic>
#include <cstdint>

namespace air {

using Timestamp = std::int64_t;  ///< nanoseconds on the rig's steady clock

constexpr Timestamp kNanosPerSecond = 1'000'000'000;
constexpr double toSeconds(Timestamp t) {
  return static_cast<double>(t) * 1e-9;
}
inline Timestamp fromSeconds(double s) {
  return static_cast<Timestamp>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}

class Clock {
 public:
  virtual ~Clock() = default;
  virtual Timestamp now() const = 0;
};

/// std::chrono::steady_clock: what real devices are stamped with.
class SteadyClock final : public Clock {
 public:
  Timestamp now() const override;
};

/// A clock that only moves when told to: the virtual rig's simulated time, deterministic.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(Timestamp start = 0) : now_(start) {}
  Timestamp now() const override { return now_.load(); }
  void set(Timestamp t) { now_.store(t); }
  void advance(Timestamp dt) { now_.fetch_add(dt); }

 private:
  std::atomic<Timestamp> now_;
};

}  // namespace air
