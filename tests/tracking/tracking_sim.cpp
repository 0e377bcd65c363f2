#include "tracking_sim.hpp"

#include <cmath>
#include <memory>

#include "sim/virtual_rig.hpp"

namespace air::tracking::test {

RearFrames renderRear(sim::SceneDescription scene, int frames, int empty_frames, bool with_color,
                      std::uint64_t seed) {
  if (!with_color) scene.truth.rear.color = PinholeCamera{};  // width 0: the rig renders none
  RearFrames out;
  out.scene = scene;
  if (empty_frames > 0) {
    sim::SceneDescription empty = scene;
    empty.people.clear();
    sim::VirtualRig rig(empty, seed + 1000);
    for (int i = 0; i < empty_frames; ++i) out.empty_room.push_back(*rig.rear().grab());
  }
  sim::VirtualRig rig(scene, seed);
  for (int i = 0; i < frames; ++i) out.frames.push_back(*rig.rear().grab());
  return out;
}

const RearFrames& cachedRear(const std::string& name, int frames, bool with_color) {
  // One scene at a time: 150 frames of depth are ~180 MB.
  static std::string key;
  static std::unique_ptr<RearFrames> slot;
  const std::string wanted = name + "/" + std::to_string(frames) + (with_color ? "/c" : "");
  if (!slot || key != wanted) {
    slot.reset();
    slot = std::make_unique<RearFrames>(renderRear(sim::loadScene(name), frames, 30, with_color));
    key = wanted;
  }
  return *slot;
}

std::vector<FrameRecord> track(const RearFrames& rear, const HeadTrackerOptions& options,
                               bool learn_empty_room) {
  HeadTracker tracker(rear.scene.truth, options);
  if (learn_empty_room)
    for (const RgbdFrame& f : rear.empty_room) tracker.learnBackground(f);
  const Eigen::Vector3d up = rear.scene.truth.world_up;
  const double latency = options.viewer.display_latency;
  std::vector<FrameRecord> out;
  for (const RgbdFrame& frame : rear.frames) {
    const HeadTrackingResult& res = tracker.process(frame);
    FrameRecord r;
    r.t = toSeconds(frame.depth_time);
    for (const sim::Person& p : rear.scene.people) {
      const Eigen::Vector3d rear_camera = rear.scene.truth.world_from_rear.translation();
      r.truth.push_back(sim::personEyePosition(p, r.t, up, rear_camera));
      r.truth_display.push_back(sim::personEyePosition(p, r.t + latency, up, rear_camera));
    }
    r.measurements = res.measurements;
    r.tracks = res.tracks;
    r.primary_id = res.primary_id;
    r.viewer = res.viewer;
    for (const HeadTrack& tr : res.tracks)
      if (tr.id == res.primary_id) {
        r.has_primary = true;
        r.primary_eye = tr.eye;
      }
    out.push_back(std::move(r));
  }
  return out;
}

int nearestPerson(const FrameRecord& r, const Eigen::Vector3d& eye, double* distance) {
  int best = -1;
  double best_d = 1e9;
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    const double d = (r.truth[i] - eye).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  if (distance != nullptr) *distance = best_d;
  return best;
}

const HeadMeasurement* measurementOf(const FrameRecord& r, int person, double gate) {
  const HeadMeasurement* best = nullptr;
  double best_d = gate;
  for (const HeadMeasurement& m : r.measurements) {
    const double d = (m.eye - r.truth[static_cast<std::size_t>(person)]).norm();
    if (d < best_d) {
      best_d = d;
      best = &m;
    }
  }
  return best;
}

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace air::tracking::test
