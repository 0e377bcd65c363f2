#include "tracking/background_model.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>

#include "geometry/errors.hpp"

namespace air::tracking {

std::string BackgroundOptions::invalidReason() const {
  if (learning_frames < 1) return "background.learning_frames: must be at least 1";
  if (!(margin_min >= 0.0)) return "background.margin_min: must be >= 0 metres";
  if (!(margin_sigmas >= 0.0)) return "background.margin_sigmas: must be >= 0";
  if (!(adapt_rate > 0.0 && adapt_rate <= 1.0)) return "background.adapt_rate: must be in (0, 1]";
  if (absorb_frames < 1 || absorb_frames > std::numeric_limits<std::uint16_t>::max())
    return "background.absorb_frames: must be between 1 and 65535";
  if (update_interleave < 1 || update_interleave > 16)
    return "background.update_interleave: must be between 1 and 16";
  const std::string noise_reason = noise.invalidReason();
  if (!noise_reason.empty()) return "background." + noise_reason;
  return {};
}

BackgroundModel::BackgroundModel(const BackgroundOptions& options) : options_(options) {
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("head tracking options: " + reason);
  margin_min_ = static_cast<float>(options_.margin_min);
  margin_a_ = static_cast<float>(options_.margin_sigmas * options_.noise.a);
  margin_b_ = static_cast<float>(options_.margin_sigmas * options_.noise.b);
}

void BackgroundModel::reset() {
  background_.release();
  samples_.release();
  near_age_.release();
  threshold_.release();
  frames_learned_ = 0;
  update_phase_ = 0;
}

void BackgroundModel::checkDepth(const cv::Mat& depth) const {
  if (depth.empty()) throw InvalidInput("rear depth frame: the depth image is empty");
  if (depth.type() != CV_32FC1)
    throw InvalidInput("rear depth frame: the depth image must be CV_32FC1 metres (got type " +
                       std::to_string(depth.type()) + ")");
  if (!background_.empty() && depth.size() != background_.size())
    throw InvalidInput("rear depth frame: the depth image is " + std::to_string(depth.cols) + "x" +
                       std::to_string(depth.rows) + ", the background model " +
                       std::to_string(background_.cols) + "x" + std::to_string(background_.rows));
}

void BackgroundModel::allocate(const cv::Size& size) {
  if (!background_.empty()) return;
  background_ = cv::Mat::zeros(size, CV_32FC1);
  samples_ = cv::Mat::zeros(size, CV_16UC1);
  near_age_ = cv::Mat::zeros(size, CV_16UC1);
  threshold_ = cv::Mat::zeros(size, CV_32FC1);
}

void BackgroundModel::learn(const cv::Mat& depth) {
  checkDepth(depth);
  allocate(depth.size());
  for (int v = 0; v < depth.rows; ++v) {
    const float* z = depth.ptr<float>(v);
    float* b = background_.ptr<float>(v);
    std::uint16_t* n = samples_.ptr<std::uint16_t>(v);
    float* thr = threshold_.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      if (!(z[u] > 0.0f)) continue;
      const float m = marginF(b[u]);
      if (n[u] == 0 || z[u] > b[u] + m) {
        // A farther surface: what was seen here before was in front of the background.
        b[u] = z[u];
        n[u] = 1;
      } else if (z[u] >= b[u] - m) {
        if (n[u] < std::numeric_limits<std::uint16_t>::max()) ++n[u];
        b[u] += (z[u] - b[u]) / static_cast<float>(n[u]);
      }
      thr[u] = b[u] - marginF(b[u]);
    }
  }
  ++frames_learned_;
}

void BackgroundModel::foreground(const cv::Mat& depth, cv::Mat& mask) const {
  checkDepth(depth);
  mask.create(depth.size(), CV_8UC1);
  if (background_.empty()) {
    // Nothing known yet: every valid pixel may be someone.
    cv::compare(depth, 0.0, mask, cv::CMP_GT);
    return;
  }
  for (int v = 0; v < depth.rows; ++v) {
    const float* z = depth.ptr<float>(v);
    const float* thr = threshold_.ptr<float>(v);
    std::uint8_t* out = mask.ptr<std::uint8_t>(v);
    // Branch-free so that it vectorizes: valid and (nearer than the threshold or unknown).
    for (int u = 0; u < depth.cols; ++u)
      out[u] =
          static_cast<std::uint8_t>((z[u] > 0.0f) & ((z[u] < thr[u]) | (thr[u] <= 0.0f)) ? 255 : 0);
  }
}

void BackgroundModel::update(const cv::Mat& depth, const cv::Mat& people) {
  checkDepth(depth);
  if (!people.empty() && (people.size() != depth.size() || people.type() != CV_8UC1))
    throw InvalidInput("background update: the people mask must be CV_8UC1 of the depth's size");
  allocate(depth.size());
  const int step = options_.update_interleave;
  for (int v = update_phase_; v < depth.rows; v += step) updateRow(v, depth, people, step);
  update_phase_ = (update_phase_ + 1) % step;
}

void BackgroundModel::updateRow(int v, const cv::Mat& depth, const cv::Mat& people, int visits) {
  // Each visit stands for `visits` frames.
  const float rate = std::min(1.0f, static_cast<float>(options_.adapt_rate) * visits);
  const int absorb = std::max(1, options_.absorb_frames / visits);
  const float* z = depth.ptr<float>(v);
  const std::uint8_t* person = people.empty() ? nullptr : people.ptr<std::uint8_t>(v);
  float* b = background_.ptr<float>(v);
  float* thr = threshold_.ptr<float>(v);
  std::uint16_t* n = samples_.ptr<std::uint16_t>(v);
  std::uint16_t* age = near_age_.ptr<std::uint16_t>(v);
  for (int u = 0; u < depth.cols; ++u) {
    if (!(z[u] > 0.0f)) continue;
    const bool is_person = person != nullptr && person[u] != 0;
    const float m = marginF(b[u]);
    if (n[u] == 0 || z[u] > b[u] + m) {
      // Nothing known here (no return while learning): static things fill it in, people not.
      // Farther than the background: what was there was in front of it.
      if (n[u] == 0 && is_person) continue;
      b[u] = z[u];
      n[u] = 1;
      age[u] = 0;
    } else if (z[u] >= b[u] - m) {
      b[u] += rate * (z[u] - b[u]);
      if (n[u] < std::numeric_limits<std::uint16_t>::max()) ++n[u];
      age[u] = 0;
    } else if (is_person) {
      age[u] = 0;
      continue;
    } else if (++age[u] >= absorb) {
      b[u] = z[u];
      n[u] = 1;
      age[u] = 0;
    } else {
      continue;
    }
    thr[u] = b[u] - marginF(b[u]);
  }
}

}  // namespace air::tracking
