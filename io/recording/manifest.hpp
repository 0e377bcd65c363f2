#pragma once
// manifest.yaml: what a recording holds (design.md §7). Written last and atomically by Recorder,
// so a folder with a manifest is a finished recording; validated on load with errors that name
// the file and the field.
#include <cstddef>
#include <string>
#include <vector>

#include "ports/frames.hpp"
#include "recording/format.hpp"

namespace air::rec {

struct CameraEntry {
  std::string name;    ///< also the camera's folder, relative to the recording
  std::string source;  ///< RgbdSource::name() of the device that was recorded
  RgbdIntrinsics intrinsics;
  std::size_t frames = 0;            ///< lines of frames.txt
  std::size_t depth_frames = 0;      ///< lines of depth.txt (frames with a depth image)
  std::size_t color_frames = 0;      ///< lines of rgb.txt (frames with a color image)
  double depth_scale = kDepthScale;  ///< PNG units per metre; only 5000 is written or read
};

struct Manifest {
  int format_version = kFormatVersion;
  std::string creator;      ///< what wrote the recording, e.g. "air 0.1.0 record --sim"
  std::string description;  ///< free text, may be empty
  std::vector<CameraEntry> cameras;
  std::string motors_file;  ///< relative to the recording; empty when no motor readings
  std::size_t motor_readings = 0;
  std::string rig_file;  ///< relative to the recording; empty when there is no rig.yaml

  /// nullptr when there is no camera of that name.
  const CameraEntry* findCamera(const std::string& name) const;

  /// Writes `path` atomically (temp file, then rename). Throws FileError.
  void save(const std::string& path) const;
  /// Reads and validates; throws FileError naming `path` and the field (missing, wrong type,
  /// invalid value, a format_version newer than this AIR reads, YAML syntax errors with line).
  static Manifest load(const std::string& path);
};

}  // namespace air::rec
