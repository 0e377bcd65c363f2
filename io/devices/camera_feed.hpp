#pragma once
// One camera on its own capture thread into a latest-value slot (design.md §5: no unbounded
// queues; old frames are dropped, and counted). The frame loop takes latest(): the newest frame
// and whether it is new. When the source throws DeviceError (a device lost), the slot keeps the
// last frame — so the loop keeps rendering the last surface — and the status says so; a
// ReconnectingRgbdSource underneath brings frames back when the device returns.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "ports/device_ports.hpp"

namespace air::dev {

struct FeedSnapshot {
  std::optional<RgbdFrame> frame;  ///< the newest frame so far (kept while the device is lost)
  bool fresh = false;              ///< not returned by latest() before
  bool live = true;                ///< false while the source reports the device lost
  bool ended = false;              ///< the source ended (end of a recording)
  /// Empty while frames flow; else "<camera>: <why>; holding the last frame" for the status
  /// line.
  std::string status;
  std::uint64_t dropped = 0;  ///< frames replaced in the slot before anyone took them
};

class CameraFeed {
 public:
  /// Starts capturing from `source` (owned) at once; `label` names it in the status line.
  CameraFeed(std::unique_ptr<RgbdSource> source, std::string label);
  /// Stops the thread (interrupting a ReconnectingRgbdSource that waits to retry).
  ~CameraFeed();
  CameraFeed(const CameraFeed&) = delete;
  CameraFeed& operator=(const CameraFeed&) = delete;

  FeedSnapshot latest();
  /// Waits until a frame newer than the last one latest() returned arrives (or `timeout_s`).
  bool waitForFresh(double timeout_s);
  RgbdSource& source() { return *source_; }

 private:
  void run();

  std::unique_ptr<RgbdSource> source_;
  std::string label_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<RgbdFrame> frame_;
  bool fresh_ = false;
  bool live_ = true;
  bool ended_ = false;
  std::string status_;
  std::uint64_t dropped_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace air::dev
