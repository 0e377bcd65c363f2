#pragma once
// What the operator tunes in the console (issue: the operator console): platform angles, depth
// filtering and hole filling, the head model and prediction latency, the application and its
// panorama view. Saved to and loaded from a small YAML file; applied to the frame pipeline.
#include <string>

#include "content/make_content.hpp"
#include "live/frame_pipeline.hpp"

namespace air::console {

struct ConsoleSettings {
  ContentKind app = ContentKind::Pipes;
  double pan_deg = 0.0;   ///< commanded pan, degrees (servo range +-170)
  double tilt_deg = 0.0;  ///< commanded tilt, degrees (servo range +-60)
  bool depth_filter = true;
  int temporal_frames = 8;  ///< frames the temporal filter averages, 1..30
  bool hole_fill = true;
  double max_hole_radius_px = 12.0;  ///< holes wider than this stay empty, pixels, 0..60
  double eye_below_top_m = 0.11;     ///< eye below the top of the head, metres, 0..0.25
  double eye_forward_m = 0.09;       ///< eye in front of the head's axis, metres, -0.1..0.15
  double latency_ms = 50.0;          ///< capture-to-display latency predicted over, ms, 0..300
  double panorama_yaw_deg = 0.0;     ///< -180..180
  double panorama_pitch_deg = 0.0;   ///< -80..80

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
  /// Whether two settings differ in what the surface stage is built from.
  bool surfaceDiffers(const ConsoleSettings& other) const;
};

/// Writes `text` to `path` atomically (a temp file beside it, then rename), so a failed write never
/// leaves a half file. Throws FileError naming the file. The console's settings and placement
/// files use it.
void writeTextAtomically(const std::string& path, const std::string& text);

/// Writes `settings` as YAML (atomically: a temp file, then rename). Throws FileError naming the
/// file when it cannot be written.
void saveConsoleSettings(const ConsoleSettings& settings, const std::string& path);
/// Reads a settings file; keys left out keep their defaults. Throws FileError naming the file,
/// the field and the reason (missing file, YAML syntax, unknown key, wrong type, out of range).
ConsoleSettings loadConsoleSettings(const std::string& path);

/// The pipeline options with the settings applied on top of `base`.
FramePipelineOptions applySettings(const ConsoleSettings& settings, FramePipelineOptions base);

}  // namespace air::console
