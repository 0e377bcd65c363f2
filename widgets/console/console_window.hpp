#pragma once
// The operator console's window (design.md §2 widgets/): one VTK render window, built with VTK's
// own widgets only, showing the 3D world view, the warped projector image, the rear camera's
// view (or the calibration wizard's page), the controls and the status line; and the projector
// output in a GLFW window of its own. Its main loop runs on the caller's (main) thread; the frame
// loop runs in the ConsoleEngine's thread. VTK stays inside the .cpp.
#include <memory>
#include <string>
#include <vector>

#include "console/console_engine.hpp"

namespace air::console {

struct ConsoleWindowOptions {
  int width = 1600;
  int height = 900;
  bool projector = true;          ///< open the projector output window
  std::string projector_monitor;  ///< index or name; empty: the last of several, else windowed
  std::string script;             ///< a script to play (console_script.hpp); empty: interactive
  std::string screenshot_dir;     ///< where the script's screenshots go
  std::string settings_file = "air-console.yaml";  ///< what the Save / Load buttons use
  std::string placement_file = "air-placement.yaml";
  double max_fps = 30.0;     ///< the window's redraw rate cap
  int cloud_point_size = 3;  ///< pixels; 3 fills the gaps of the default stride-2 cloud
};

/// Times of the window's own work, for the status line and the benchmark.
struct ConsoleWindowStats {
  std::vector<double> render_ms;  ///< one per redraw: update of the views plus Render()
  int frames_shown = 0;           ///< engine frames that reached the views
};

class ConsoleWindow {
 public:
  /// Opens the windows. Throws DeviceError when there is no display (run under xvfb-run -a) or
  /// the projector's monitor does not exist.
  ConsoleWindow(ConsoleEngine& engine, const ConsoleWindowOptions& options);
  ~ConsoleWindow();
  ConsoleWindow(const ConsoleWindow&) = delete;
  ConsoleWindow& operator=(const ConsoleWindow&) = delete;

  /// The main loop: until the window is closed, q is pressed or the script ends. Returns 0, or
  /// 1 when a script action failed (the failure is in the status line and the log).
  int run();
  /// One redraw from the engine's newest frame (the main loop's body, without events).
  void renderOnce();
  /// The next renderOnce() updates every view from the newest frame even when it was shown.
  void invalidate();

  // The operator's actions, as scripts play them.
  void pressKey(const std::string& key);
  /// Throws InvalidInput naming the slider or the range.
  void setSlider(const std::string& name, double value);
  /// Throws InvalidInput naming the button.
  void clickButton(const std::string& name);
  /// DIR/NAME-console.png and DIR/NAME-projector.png; returns the files written.
  std::vector<std::string> saveScreenshots(const std::string& dir, const std::string& name);

  std::vector<std::string> sliderNames() const;
  std::vector<std::string> buttonNames() const;
  bool helpShown() const;
  const ConsoleWindowStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air::console
