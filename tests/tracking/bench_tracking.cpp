// Speed of the head-tracking stage (pipeline/tracking) on the virtual rig's rear Kinect 360
// frames (640x480) of tracking_walk: a person 1-3 m away. Target (issue 4): one rear frame
// through background, segmentation, head and filter in at most 5 ms (median, 2 cores).
#include <benchmark/benchmark.h>

#include <vector>

#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"
#include "tracking/head_tracker.hpp"

namespace {

using air::RgbdFrame;
using air::tracking::HeadTracker;

struct Recording {
  air::sim::SceneDescription scene;
  std::vector<RgbdFrame> empty;   // the room without its people, for the background
  std::vector<RgbdFrame> frames;  // the walk: 1.0 m to 3.0 m
};

const Recording& recording() {
  static const Recording rec = [] {
    Recording r;
    r.scene = air::sim::loadScene("tracking_walk");
    air::sim::SceneDescription empty = r.scene;
    empty.people.clear();
    air::sim::VirtualRig empty_rig(empty, 11);
    for (int i = 0; i < 30; ++i) r.empty.push_back(*empty_rig.rear().grab());
    air::sim::VirtualRig rig(r.scene, 12);
    for (int i = 0; i < 60; ++i) r.frames.push_back(*rig.rear().grab());  // 2 s: 1.0-3.0 m
    return r;
  }();
  return rec;
}

// Replays the walk's frames forever with timestamps that keep going forward.
class Replay {
 public:
  explicit Replay(const Recording& rec) : rec_(rec) {}
  const RgbdFrame& next() {
    const std::size_t n = rec_.frames.size();
    frame_ = rec_.frames[i_ % n];
    // Back and forth over the walk, so the person moves continuously.
    const std::size_t k = (i_ / n) % 2 == 0 ? i_ % n : n - 1 - i_ % n;
    frame_.depth = rec_.frames[k].depth;
    frame_.color = rec_.frames[k].color;
    frame_.sequence = i_;
    frame_.depth_time = static_cast<air::Timestamp>(i_) * 33'333'333;
    frame_.color_time = frame_.depth_time;
    ++i_;
    return frame_;
  }

 private:
  const Recording& rec_;
  std::size_t i_ = 0;
  RgbdFrame frame_;
};

void BM_HeadStageRearFrame(benchmark::State& state) {
  const Recording& rec = recording();
  HeadTracker tracker(rec.scene.truth);
  for (const RgbdFrame& f : rec.empty) tracker.learnBackground(f);
  Replay replay(rec);
  for (int i = 0; i < 10; ++i) tracker.process(replay.next());  // tracks confirmed
  std::size_t measured = 0;
  for (auto _ : state) {
    const auto& result = tracker.process(replay.next());
    measured += result.measurements.size();
    benchmark::DoNotOptimize(result.viewer.eye.data());
  }
  state.counters["heads_per_frame"] =
      benchmark::Counter(static_cast<double>(measured), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_HeadStageRearFrame)->Unit(benchmark::kMillisecond);

// The stages alone, on the frame where the person is nearest (largest blob, 1.0 m).
void BM_BackgroundForeground(benchmark::State& state) {
  const Recording& rec = recording();
  air::tracking::BackgroundModel model;
  for (const RgbdFrame& f : rec.empty) model.learn(f.depth);
  cv::Mat mask;
  for (auto _ : state) {
    model.foreground(rec.frames.front().depth, mask);
    benchmark::DoNotOptimize(mask.data);
  }
}
BENCHMARK(BM_BackgroundForeground)->Unit(benchmark::kMillisecond);

void BM_BackgroundUpdate(benchmark::State& state) {
  const Recording& rec = recording();
  air::tracking::BackgroundModel model;
  for (const RgbdFrame& f : rec.empty) model.learn(f.depth);
  const cv::Mat people;
  for (auto _ : state) model.update(rec.frames.front().depth, people);
}
BENCHMARK(BM_BackgroundUpdate)->Unit(benchmark::kMillisecond);

void BM_Segmentation(benchmark::State& state) {
  const Recording& rec = recording();
  air::tracking::BackgroundModel model;
  for (const RgbdFrame& f : rec.empty) model.learn(f.depth);
  cv::Mat mask, labels;
  model.foreground(rec.frames.front().depth, mask);
  const air::tracking::PersonSegmenter segmenter(
      rec.scene.truth.rear.depth, rec.scene.truth.world_from_rear, rec.scene.truth.world_up);
  for (auto _ : state) {
    auto blobs = segmenter.segment(rec.frames.front().depth, mask, &labels);
    benchmark::DoNotOptimize(blobs.data());
  }
}
BENCHMARK(BM_Segmentation)->Unit(benchmark::kMillisecond);

void BM_HeadEstimate(benchmark::State& state) {
  const Recording& rec = recording();
  air::tracking::BackgroundModel model;
  for (const RgbdFrame& f : rec.empty) model.learn(f.depth);
  cv::Mat mask;
  model.foreground(rec.frames.front().depth, mask);
  const auto& truth = rec.scene.truth;
  const air::tracking::PersonSegmenter segmenter(truth.rear.depth, truth.world_from_rear,
                                                 truth.world_up);
  const auto blobs = segmenter.segment(rec.frames.front().depth, mask);
  const air::tracking::HeadEstimator estimator(truth.rear.depth.size(), truth.world_up,
                                               truth.world_from_rear.translation());
  for (auto _ : state) {
    auto m = estimator.estimate(blobs.front());
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_HeadEstimate)->Unit(benchmark::kMillisecond);

}  // namespace
