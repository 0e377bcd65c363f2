#pragma once
// The whole live loop on the virtual rig (`air run --sim`): the rig's sensors, motors and
// projector, the frame pipeline (surface, head, content, both passes), and the projector image
// fed back into the virtual world so the observer at the user's eye sees it.
//
// Lock-step: each iteration grabs the next front and rear frames (the virtual rig's clock steps
// to them), runs the pipeline, shows the result, and optionally renders the observer. The
// virtual rig waits for the loop, so no sensor frame is ever dropped in simulated time; what is
// measured is how fast the loop would run live (wall time per iteration), and the frames a 30 Hz
// sensor would have dropped at that rate are reported as such.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "live/frame_pipeline.hpp"
#include "rig/rig_calibration.hpp"

namespace air::sim {

class VirtualRig;

struct SimRunOptions {
  std::string scene = "living_room";  ///< a shipped scene's name or a scene file
  std::uint64_t seed = 1;
  /// The rig the pipeline believes (a calibrated rig.yaml); nullopt: the scene's true rig.
  std::optional<RigCalibration> rig;
  FramePipelineOptions pipeline;
  int frames = 60;
  /// Render the observer's view (what the user sees) every frame. Off: the loop as a rig runs.
  bool observer = false;
  /// Save projector frames (and observer views) as PNGs under this folder; empty: none.
  std::string out_dir;
  int save_every = 1;  ///< every n-th frame is saved
  /// Correction renderer: false = the CPU reference, true = OpenGL (needs a display).
  bool opengl = false;
  /// Platform sweep while running (degrees, peak to peak, one sweep over the run); 0 = still.
  double pan_sweep_deg = 0.0;
  /// What the content needs (the panorama image, the pipe layout: io/content_files loads them).
  ContentAssets assets;
  /// Called after each frame (progress, a window showing the projector image); returning false
  /// ends the run after that frame.
  std::function<bool(int frame, const FrameOutput& out, const cv::Mat* observer_view)> on_frame;
};

/// Median, mean and maximum of one stage's milliseconds over the run.
struct StageStats {
  double median_ms = 0.0;
  double mean_ms = 0.0;
  double max_ms = 0.0;
};

/// The figures of one stage's milliseconds (an empty list gives zeros).
StageStats stageStats(std::vector<double> ms);

struct SimRunReport {
  std::string scene;
  std::string renderer;  ///< "cpu" or "opengl"
  std::string rig_source;
  int frames = 0;
  double seconds = 0.0;            ///< wall time of the loop, observer included when on
  double frames_per_second = 0.0;  ///< frames / seconds
  int dropped_frames = 0;          ///< 30 Hz front frames a live loop this fast would have missed
  /// Per stage: sensors (front and rear simulation), surface, head, content, correction,
  /// observer, and total (one whole iteration).
  std::vector<std::pair<std::string, StageStats>> stages;
  int frames_with_image = 0;          ///< frames whose projector image shows content
  std::vector<std::string> statuses;  ///< distinct status lines seen, in order
  /// Eye error of the tracked primary user against the nearest person's true eye (metres); NaN
  /// when nobody was tracked.
  double eye_rms_m = 0.0;
  std::vector<std::string> saved;  ///< files written
};

/// The per-frame figures both live loops (virtual rig and real rig) collect, and their summary in
/// the report.
struct LoopStats {
  std::vector<double> sensors, surface, head, content, correction, observer, total;
  /// One frame through the pipeline: its stage times, its status line (kept once), whether its
  /// projector image shows content.
  void add(double sensors_ms, const FrameOutput& out, SimRunReport* report);
  /// seconds, frames per second, the frames a `sensor_rate_hz` sensor would have dropped, and
  /// the stage table (with an observer row where the loop has an observer).
  void summarize(double seconds, double sensor_rate_hz, bool has_observer,
                 SimRunReport* report) const;
};

/// Runs the loop. Throws InvalidInput / FileError for a bad scene, rig or option (naming it).
SimRunReport runSimulation(const SimRunOptions& options);

/// The scene's world as a calibrated rig perceives it: believed world <- scene world. A
/// calibrated rig's world is its front depth camera's frame at commanded pan = tilt = 0 (the
/// calibration's gauge), not the scene's; a point of the scene (an eye, a screen corner) is handed
/// to it, or compared with what it tracks, through this (believedFromTrueWorld, with `truth` the
/// scene's true rig).
Eigen::Isometry3d believedFromScene(const RigCalibration& believed, const RigCalibration& truth);

/// The correction renderer by name ("cpu" or "opengl"); the OpenGL one gets a hidden GLFW window
/// of its own (a display is needed: xvfb-run on a headless machine). Throws DeviceError with the
/// reason when no GL 3.3 context can be made.
std::unique_ptr<CorrectionRenderer> makeCorrectionRenderer(bool opengl);

}  // namespace air::sim
