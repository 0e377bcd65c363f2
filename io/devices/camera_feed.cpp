#include "devices/camera_feed.hpp"

#include <chrono>

#include "devices/reconnecting_source.hpp"

namespace air::dev {

CameraFeed::CameraFeed(std::unique_ptr<RgbdSource> source, std::string label)
    : source_(std::move(source)), label_(std::move(label)) {
  thread_ = std::thread([this] { run(); });
}

CameraFeed::~CameraFeed() {
  stop_ = true;
  if (auto* r = dynamic_cast<ReconnectingRgbdSource*>(source_.get())) r->interrupt();
  thread_.join();
}

void CameraFeed::run() {
  while (!stop_) {
    try {
      std::optional<RgbdFrame> f = source_->grab();
      std::lock_guard<std::mutex> lock(mutex_);
      if (!f) {
        ended_ = true;
        changed_.notify_all();
        return;
      }
      if (fresh_) ++dropped_;
      frame_ = std::move(f);
      fresh_ = true;
      live_ = true;
      status_.clear();
      changed_.notify_all();
    } catch (const DeviceError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      live_ = false;
      status_ = label_ + ": " + e.what() + "; holding the last frame";
      changed_.notify_all();
      // A plain source that lost its device throws at once every time: do not spin on it.
      if (dynamic_cast<ReconnectingRgbdSource*>(source_.get()) == nullptr) {
        ended_ = true;
        return;
      }
    }
  }
}

FeedSnapshot CameraFeed::latest() {
  std::lock_guard<std::mutex> lock(mutex_);
  FeedSnapshot s;
  s.frame = frame_;
  s.fresh = fresh_;
  s.live = live_;
  s.ended = ended_;
  s.status = status_;
  s.dropped = dropped_;
  fresh_ = false;
  return s;
}

bool CameraFeed::waitForFresh(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] {
    return fresh_ || ended_;
  }) && fresh_;
}

}  // namespace air::dev
