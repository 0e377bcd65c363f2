#pragma once
// An RGB-D source that survives its device being unplugged: it opens the device through a
// factory, and when grab() meets a DeviceError (unplugged, stalled) it closes the device, says
// so (status(), the callback), and from then on every grab() waits up to retry_seconds, tries to
// open the device again, and throws DeviceError ("... lost: ...; reconnecting") until that
// works; then frames flow again, their sequence numbers continuing. So a frame loop that keeps
// its last surface on a DeviceError and shows the message recovers by itself when the device
// returns (CameraFeed does this on a capture thread).
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "ports/device_ports.hpp"

namespace air::dev {

struct SourceStatus {
  bool connected = false;
  /// What happened last, for a status line: "connected: <name>", "<name> lost: <why>;
  /// reconnecting (attempt 3)", "reconnected: <name>".
  std::string message;
  int reconnects = 0;  ///< successful reopenings after a loss
  int attempts = 0;    ///< failed reopenings since the last loss
};

struct ReconnectOptions {
  double retry_seconds = 1.0;  ///< between attempts to reopen a lost device
  std::string invalidReason() const;
};

class ReconnectingRgbdSource final : public RgbdSource {
 public:
  using Opener = std::function<std::unique_ptr<RgbdSource>()>;
  using Listener = std::function<void(const SourceStatus&)>;

  /// Opens the device once; a device missing at start throws its DeviceError (the user should
  /// plug it in before starting). `on_change` hears every status change (any thread).
  explicit ReconnectingRgbdSource(Opener open, ReconnectOptions options = {},
                                  Listener on_change = {});
  ~ReconnectingRgbdSource() override;

  std::string name() const override;
  /// The intrinsics of the device as last opened.
  RgbdIntrinsics intrinsics() const override;
  /// A frame; DeviceError while the device is lost (see above); nullopt at the end of a stream
  /// or after interrupt().
  std::optional<RgbdFrame> grab() override;

  SourceStatus status() const;
  /// Makes a grab() waiting to retry return nullopt at once, and later ones too.
  void interrupt();

 private:
  void setStatus(const SourceStatus& s);

  Opener open_;
  ReconnectOptions options_;
  Listener on_change_;
  std::unique_ptr<RgbdSource> source_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> interrupted_{false};
  std::string name_;
  RgbdIntrinsics intrinsics_;
  SourceStatus status_;
  std::uint64_t sequence_ = 0;
  std::string lost_reason_;
};

}  // namespace air::dev
