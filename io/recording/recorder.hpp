#pragma once
// Writes a recording (design.md §7): one folder; each camera in the TUM RGB-D layout
//   <camera>/rgb/<t>.png     8-bit BGR color          <camera>/rgb.txt    "<t> rgb/<t>.png"
//   <camera>/depth/<t>.png   16-bit, 5000 per metre   <camera>/depth.txt  "<t> depth/<t>.png"
//   <camera>/frames.txt      "<sequence> <depth time ns> <color time ns>" pairs them exactly
// where <t> is the capture time in seconds with nine decimals (exact nanoseconds); plus
// motors.txt (commanded pan/tilt), rig.yaml and manifest.yaml. The manifest is written last and
// atomically by finish(): a folder without one is an unfinished recording that Player refuses.
#include <map>
#include <memory>
#include <string>

#include "ports/frames.hpp"
#include "recording/manifest.hpp"
#include "rig/rig_calibration.hpp"

namespace air::rec {

struct RecorderOptions {
  /// Write into a folder that is not empty. The old manifest.yaml is removed first (so the
  /// folder never looks finished while it is rewritten), then motors.txt, rig.yaml and the
  /// folders of the cameras added; other files are left alone.
  bool overwrite = false;
  std::string creator = "air";  ///< manifest "creator"
  std::string description;      ///< manifest "description"
  int png_compression = 3;      ///< zlib level 0-9 of every PNG (lossless at any level)
};

class Recorder {
 public:
  /// Creates `folder` (and parents). Throws FileError when it exists and is not an empty
  /// folder and options.overwrite is false, or when it cannot be created.
  explicit Recorder(std::string folder, RecorderOptions options = {});
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  const std::string& folder() const { return folder_; }

  /// Adds a camera stored in <folder>/<name>. `source` is the RgbdSource::name() recorded.
  /// Throws InvalidInput for a bad or repeated name or invalid intrinsics.
  void addCamera(const std::string& name, const std::string& source,
                 const RgbdIntrinsics& intrinsics);

  /// Appends a frame of camera `name`. Depth (CV_32FC1 metres) is stored quantized as
  /// quantizeDepth() does; color must be CV_8UC3; either may be empty; sizes must match the
  /// intrinsics. Depth times and color times must each increase strictly. Throws InvalidInput
  /// for a frame that breaks these rules, FileError when a file cannot be written.
  void write(const std::string& camera, const RgbdFrame& frame);

  /// Appends a motor reading; times must not decrease. Throws InvalidInput / FileError.
  void writeMotors(const MotorReading& reading);

  /// Saves `rig` as <folder>/rig.yaml (RigCalibration::save).
  void saveRig(const RigCalibration& rig);
  /// Copies an existing rig.yaml byte for byte (what a re-recording of a playback does).
  void copyRig(const std::string& rig_yaml);

  /// Closes every file and writes manifest.yaml atomically; returns what it wrote. Nothing can
  /// be written afterwards. Throws FileError.
  Manifest finish();
  bool finished() const { return finished_; }

 private:
  struct CameraWriter;
  void requireOpen() const;
  CameraWriter& camera(const std::string& name);

  std::string folder_;
  RecorderOptions options_;
  std::map<std::string, std::unique_ptr<CameraWriter>> cameras_;
  std::vector<std::string> camera_order_;
  struct MotorWriter;
  std::unique_ptr<MotorWriter> motors_;
  std::string rig_file_;
  bool finished_ = false;
};

}  // namespace air::rec
