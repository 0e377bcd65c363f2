#pragma once
// The console's frame loop (design.md §5 "Threads"): on a thread of its own it takes the virtual
// rig's sensors through the frame pipeline, or drives the calibration wizard, and publishes each
// result as a ConsoleFrame in a latest-value slot; the window's main loop shows the latest one
// and sends the operator's changes, which take effect at the next frame. No VTK here.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "console/console_frame.hpp"
#include "console/console_settings.hpp"
#include "console/pipe_placement.hpp"

namespace air::console {

struct ConsoleOptions {
  std::string scene = "living_room";  ///< the virtual rig's scene (name or file)
  std::uint64_t seed = 1;
  std::string rig_path;  ///< the rig the pipeline believes; empty: the scene's true rig
  ConsoleSettings settings;
  std::string panorama_file;   ///< empty: the shipped demo panorama
  std::string layout_file;     ///< empty: the shipped demo pipe layout
  std::string placement_file;  ///< a saved placement to start from; empty: the layout as it is
  /// The wizard's virtual rig and where it saves the calibrated rig (an existing file is kept
  /// as .bak).
  std::string calibration_scene = "calibration";
  std::string wizard_out = "rig.yaml";
  int color_every = 6;  ///< the front colour camera renders every n-th frame (1080p is costly)
  /// Every n-th depth pixel (along rows and columns) in the 3D view's cloud. 2 (53k of a
  /// Kinect v2's 217k points) keeps the view above 20 fps on two cores without a GPU, where a
  /// software GL spends ~0.1 us per point; 1 shows every pixel.
  int cloud_stride = 2;
  std::string log_file;  ///< messages are appended here too; empty: kept in memory only
  /// Nice value of the frame loop's threads (0: as the window). Without a GPU the window's
  /// software GL shares the cores with the loop; 19 keeps the operator's view fluid.
  int loop_nice = 19;
};

/// A timestamped message for the status line and the log.
struct ConsoleMessage {
  double seconds = 0.0;  ///< since the engine started
  bool error = false;
  std::string text;
};

class ConsoleEngine {
 public:
  /// Loads the scene, the rig, the content and the placement. Throws FileError / InvalidInput
  /// naming the file or field.
  explicit ConsoleEngine(const ConsoleOptions& options);
  ~ConsoleEngine();
  ConsoleEngine(const ConsoleEngine&) = delete;
  ConsoleEngine& operator=(const ConsoleEngine&) = delete;

  /// Starts the frame loop's thread (idempotent); stop() ends it after the current frame.
  void start();
  void stop();
  /// Runs one frame on the caller's thread (with the loop stopped): tests and benchmarks.
  void stepOnce();

  /// The newest frame; null before the first.
  std::shared_ptr<const ConsoleFrame> latest() const;
  /// Blocks until a frame with index >= `index` exists or `timeout_s` passed; false on timeout.
  bool waitForFrame(std::uint64_t index, double timeout_s) const;

  // Controls: thread-safe, applied at the start of the next frame.
  ConsoleSettings settings() const;
  /// Throws InvalidInput naming the field (nothing changed) when invalid.
  void setSettings(const ConsoleSettings& settings);
  LayoutPlacement placement() const;
  void setPlacement(const LayoutPlacement& placement);
  /// The pipe layout as loaded (before the placement).
  ContentScene layout() const;
  /// Loads another pipe layout (its placement starts again from where the file puts it), or
  /// another equirectangular panorama. Throw FileError naming the file and field; nothing changes.
  void loadLayout(const std::string& path);
  void loadPanorama(const std::string& path);
  /// Finds the wall or floor in the newest cloud and snaps the layout to it (returns and sets
  /// the new placement). Throws InvalidInput saying why (no cloud yet, no such plane).
  LayoutPlacement snapLayout(PlaneKind kind);

  // The calibration wizard on the virtual rig's calibration scene.
  void startWizard(bool automatic);
  /// The projector alone by Gray code, hands-free: the calibration scene's printed board through
  /// its poses; the side view shows each pose as decoded. Saves "<wizard_out stem>.graycode.yaml"
  /// (what `air calibrate projector --graycode` writes).
  void startGrayCodeWizard();
  void stopWizard();
  void setWizardAutomatic(bool automatic);
  void wizardCapture();  ///< manual: capture now
  void wizardAccept();   ///< accept the solved step
  void wizardRedo();     ///< drop the current step's captures and start it again
  bool wizardActive() const;

  /// Adds a message (errors also go to the status line).
  void log(const std::string& text, bool error = false);
  /// Messages so far (the last 200).
  std::vector<ConsoleMessage> messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air::console
