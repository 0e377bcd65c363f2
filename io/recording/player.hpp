#pragma once
// Plays a recording written by Recorder (design.md §7) through the pipeline's own ports: one
// RgbdSource per camera and the motor readings with interpolation. Opening validates the whole
// folder (manifest, index files, that every listed image exists, rig.yaml) and throws
// air::FileError naming the file and the field or line, so a broken recording fails at once and
// not halfway through a run.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ports/device_ports.hpp"
#include "recording/manifest.hpp"
#include "rig/rig_calibration.hpp"

namespace air::rec {

/// One frame as the index files list it (paths relative to the camera folder).
struct FrameIndex {
  std::uint64_t sequence = 0;
  std::optional<Timestamp> depth_time;
  std::optional<Timestamp> color_time;
  std::string depth_file;  ///< empty when the frame has no depth image
  std::string color_file;  ///< empty when the frame has no color image
};

class Player {
 public:
  /// Opens and validates the recording in `folder`. Throws FileError.
  explicit Player(std::string folder);
  ~Player();
  Player(Player&&) noexcept;
  Player& operator=(Player&&) noexcept;

  const std::string& folder() const { return folder_; }
  const Manifest& manifest() const { return manifest_; }
  std::vector<std::string> cameraNames() const;
  /// The frames of camera `name`; throws FileError (manifest, "cameras") for an unknown name.
  const std::vector<FrameIndex>& frames(const std::string& name) const;

  /// A source playing camera `name` from its first frame, as fast as it is asked. Frames carry
  /// their recorded sequence numbers and timestamps exactly; depth is dequantizeDepth() of the
  /// PNG (CV_32FC1 metres), color the PNG (CV_8UC3 BGR). grab() throws FileError for an image
  /// that no longer reads back. Each call gives an independent source.
  std::unique_ptr<RgbdSource> camera(const std::string& name) const;

  /// Motor readings in recorded order (empty when the recording has none).
  const std::vector<MotorReading>& motors() const { return motors_; }
  /// The reading at time `t`: pan and tilt interpolated linearly between the readings around it
  /// (exactly a recorded reading at its own time), held constant before the first and after the
  /// last; moving is true if either neighbour moves. nullopt when there are no readings.
  std::optional<MotorReading> motorsAt(Timestamp t) const;

  bool hasRig() const { return !manifest_.rig_file.empty(); }
  /// Path of rig.yaml (empty when none) and its contents (validated when the player opened).
  std::string rigPath() const;
  const std::optional<RigCalibration>& rig() const { return rig_; }

 private:
  std::string folder_;
  Manifest manifest_;
  std::vector<std::vector<FrameIndex>> frames_;  ///< per manifest camera
  std::vector<MotorReading> motors_;
  std::optional<RigCalibration> rig_;
};

}  // namespace air::rec
