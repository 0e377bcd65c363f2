#include "ports/clock.hpp"

#include <chrono>

namespace air {

Timestamp SteadyClock::now() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace air
