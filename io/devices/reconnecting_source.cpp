#include "devices/reconnecting_source.hpp"

#include <chrono>
#include <cmath>

#include "geometry/errors.hpp"

namespace air::dev {

std::string ReconnectOptions::invalidReason() const {
  if (!(retry_seconds > 0.0) || !std::isfinite(retry_seconds) || retry_seconds > 3600.0)
    return "retry_seconds: must be in (0, 3600]";
  return "";
}

ReconnectingRgbdSource::ReconnectingRgbdSource(Opener open, ReconnectOptions options,
                                               Listener on_change)
    : open_(std::move(open)), options_(options), on_change_(std::move(on_change)) {
  if (!open_) throw InvalidInput("ReconnectingRgbdSource: no opener");
  if (const std::string why = options_.invalidReason(); !why.empty())
    throw InvalidInput("ReconnectOptions." + why);
  source_ = open_();
  if (!source_) throw DeviceError("ReconnectingRgbdSource: the opener returned no source");
  name_ = source_->name();
  intrinsics_ = source_->intrinsics();
  setStatus({true, "connected: " + name_, 0, 0});
}

ReconnectingRgbdSource::~ReconnectingRgbdSource() = default;

std::string ReconnectingRgbdSource::name() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return name_;
}

RgbdIntrinsics ReconnectingRgbdSource::intrinsics() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return intrinsics_;
}

SourceStatus ReconnectingRgbdSource::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

void ReconnectingRgbdSource::setStatus(const SourceStatus& s) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = s;
  }
  if (on_change_) on_change_(s);
}

void ReconnectingRgbdSource::interrupt() {
  interrupted_ = true;
  wake_.notify_all();
}

std::optional<RgbdFrame> ReconnectingRgbdSource::grab() {
  if (interrupted_) return std::nullopt;
  if (source_) {
    try {
      std::optional<RgbdFrame> f = source_->grab();
      if (f) f->sequence = sequence_++;
      return f;
    } catch (const DeviceError& e) {
      source_.reset();  // closes the device
      lost_reason_ = e.what();
      SourceStatus s = status();
      s.connected = false;
      s.attempts = 0;
      s.message = name() + " lost: " + lost_reason_ + "; reconnecting";
      setStatus(s);
      throw DeviceError(s.message);
    }
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, std::chrono::duration<double>(options_.retry_seconds),
                   [this] { return interrupted_.load(); });
  }
  if (interrupted_) return std::nullopt;
  SourceStatus s = status();
  try {
    std::unique_ptr<RgbdSource> fresh = open_();
    if (!fresh) throw DeviceError("the opener returned no source");
    {
      std::lock_guard<std::mutex> lock(mutex_);
      name_ = fresh->name();
      intrinsics_ = fresh->intrinsics();
    }
    source_ = std::move(fresh);
    s.connected = true;
    s.reconnects += 1;
    s.attempts = 0;
    s.message = "reconnected: " + name();
    setStatus(s);
  } catch (const DeviceError& e) {
    s.attempts += 1;
    s.message = name() + " lost: " + lost_reason_ + "; reconnecting (attempt " +
                std::to_string(s.attempts) + ": " + e.what() + ")";
    setStatus(s);
    throw DeviceError(s.message);
  }
  return grab();
}

}  // namespace air::dev
