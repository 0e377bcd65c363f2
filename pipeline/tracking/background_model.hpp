#pragma once
// The static rear depth, per pixel, so that people are what is nearer than it (design.md §5
// "Head"). It keeps the mean of the FARTHEST surface seen at each pixel: a person walking past
// hides the wall for a moment but never pushes it away, so the model can learn while people move,
// and what appears farther than the model (the wall behind someone who was standing there when
// learning began) replaces it at once. Pixels that agree with the model refine it slowly. A pixel
// that stays nearer for a long time outside any tracked person (a chair put down) is absorbed.
#include <opencv2/core.hpp>
#include <string>

#include "tracking/depth_noise.hpp"

namespace air::tracking {

struct BackgroundOptions {
  /// Frames that only teach the model before anything is segmented (1 s at 30 Hz).
  int learning_frames = 30;
  /// A pixel is foreground when nearer than the background by more than
  /// margin_min + margin_sigmas · σ(background depth): 3σ keeps the wall's noise out, the 5 cm
  /// keeps out what the noise model misses (flying pixels, quantization terraces).
  double margin_min = 0.05;
  double margin_sigmas = 3.0;
  DepthNoise noise;
  /// Weight of a new sample in the background's running mean once learned (per frame).
  double adapt_rate = 0.02;
  /// Foreground frames after which a pixel outside tracked people becomes background (10 s).
  int absorb_frames = 300;
  /// update() visits every n-th row per frame, in turn (so each pixel every n frames): the
  /// background changes slowly, and this keeps the update well under a millisecond.
  int update_interleave = 4;

  std::string invalidReason() const;
};

class BackgroundModel {
 public:
  explicit BackgroundModel(const BackgroundOptions& options = {});

  const BackgroundOptions& options() const { return options_; }
  /// Forgets everything learned.
  void reset();
  /// Teaches the model one depth frame (CV_32FC1 metres, 0 = invalid) without segmenting it.
  void learn(const cv::Mat& depth);
  /// At least options().learning_frames frames were learned.
  bool learned() const { return frames_learned_ >= options_.learning_frames; }
  int framesLearned() const { return frames_learned_; }

  /// Foreground of `depth` against the model: CV_8UC1, 255 where a valid depth is nearer than the
  /// background by the margin or where no background is known. Throws InvalidInput for a depth
  /// image of the wrong type or size.
  void foreground(const cv::Mat& depth, cv::Mat& mask) const;
  /// Moves the model on after a frame was segmented. `people` (CV_8UC1, or empty) marks the pixels
  /// of tracked people: they are never absorbed into the background.
  void update(const cv::Mat& depth, const cv::Mat& people);

  /// Background depth (CV_32FC1 metres, 0 where unknown); empty before the first frame.
  const cv::Mat& depth() const { return background_; }
  /// The foreground margin at depth z (metres).
  double margin(double z) const {
    return options_.margin_min + options_.margin_sigmas * options_.noise.sigma(z);
  }
  float marginF(float z) const {
    const float d = z - static_cast<float>(options_.noise.z0);
    return margin_min_ + margin_a_ + margin_b_ * d * d;
  }

 private:
  void checkDepth(const cv::Mat& depth) const;
  void allocate(const cv::Size& size);
  void updateRow(int v, const cv::Mat& depth, const cv::Mat& people, int visits);

  float margin_min_ = 0.0f;  // margin(z) = margin_min_ + margin_a_ + margin_b_ (z - z0)^2
  float margin_a_ = 0.0f;
  float margin_b_ = 0.0f;
  BackgroundOptions options_;
  cv::Mat background_;  // CV_32FC1
  cv::Mat samples_;     // CV_16UC1: samples in the running mean of the farthest surface
  cv::Mat near_age_;    // CV_16UC1: consecutive frames nearer than the background
  cv::Mat threshold_;   // CV_32FC1: background - margin; nearer is foreground (0: unknown)
  int frames_learned_ = 0;
  int update_phase_ = 0;
};

}  // namespace air::tracking
