#pragma once
// The virtual rig's rear camera for head-tracking tests: renders a scene's rear frames once (and
// the same room without its people, for the background), runs a head tracker over them and
// records, per frame, what it said next to the scene's truth (sim::personEyePosition at the
// frame's timestamp and at display time).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/scene.hpp"
#include "tracking/head_tracker.hpp"

namespace air::tracking::test {

/// Rear frames of a scene, rendered once.
struct RearFrames {
  sim::SceneDescription scene;
  std::vector<RgbdFrame> empty_room;  ///< the scene without people
  std::vector<RgbdFrame> frames;      ///< from t = 0, at the sensor's rate
};

/// Renders `frames` rear frames of `scene` (and `empty_frames` of it without people). With
/// `with_color` false the rear colour camera is switched off (faster; nothing here needs it
/// unless faces are detected).
RearFrames renderRear(sim::SceneDescription scene, int frames, int empty_frames = 30,
                      bool with_color = false, std::uint64_t seed = 7);

/// The shipped scene `name`, rendered once per test program and kept.
const RearFrames& cachedRear(const std::string& name, int frames, bool with_color = false);

struct FrameRecord {
  double t = 0.0;                              ///< capture time, seconds
  std::vector<Eigen::Vector3d> truth;          ///< per person: eye at capture time
  std::vector<Eigen::Vector3d> truth_display;  ///< per person: eye at capture time + latency
  std::vector<HeadMeasurement> measurements;
  std::vector<HeadTrack> tracks;
  int primary_id = -1;
  ViewerState viewer;                                     ///< for capture time + latency
  Eigen::Vector3d primary_eye = Eigen::Vector3d::Zero();  ///< filtered, at capture time
  bool has_primary = false;
};

/// Runs a tracker made with `options` over the frames (learning the empty room first when
/// `learn_empty_room`).
std::vector<FrameRecord> track(const RearFrames& rear, const HeadTrackerOptions& options,
                               bool learn_empty_room = true);

/// Index of the person whose eye is nearest `eye` in that frame, and the distance.
int nearestPerson(const FrameRecord& r, const Eigen::Vector3d& eye, double* distance = nullptr);
/// The measurement nearest to person `person`'s true eye within `gate`, or nullptr.
const HeadMeasurement* measurementOf(const FrameRecord& r, int person, double gate = 0.3);

double rms(const std::vector<double>& v);

}  // namespace air::tracking::test
