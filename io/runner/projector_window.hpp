#pragma once
// The projector output (design.md §7): a GLFW window showing the corrected image, fullscreen on
// a chosen monitor, windowed where there is only one monitor (the operator's). The image is
// drawn as a texture on a full-window quad, pixel for pixel when the window has the image's size.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace air {

struct ProjectorWindowOptions {
  /// Monitor index (0 = primary) or name; empty: the last monitor when there are several,
  /// otherwise windowed on the only one.
  std::string monitor;
  bool fullscreen = true;  ///< only honoured on a monitor that is not the operator's only one
  int width = 1280;        ///< the projector's resolution (the window's when windowed)
  int height = 800;
  std::string title = "AIR projector";
};

class ProjectorWindow {
 public:
  /// Opens the window. Throws DeviceError when GLFW or an OpenGL 3.3 core context cannot be had
  /// (no display: run under xvfb-run -a), or when the monitor asked for does not exist.
  explicit ProjectorWindow(const ProjectorWindowOptions& options);
  ~ProjectorWindow();
  ProjectorWindow(const ProjectorWindow&) = delete;
  ProjectorWindow& operator=(const ProjectorWindow&) = delete;

  /// Shows an 8-bit BGR image (any size: scaled to the window) and processes window events.
  void show(const cv::Mat& image);
  /// The user closed the window (or pressed Escape).
  bool closed() const;
  /// "fullscreen on <monitor>" or "windowed WxH".
  std::string description() const;

  /// Moves the window while it runs: fullscreen on monitor `monitor` (index or name), or
  /// windowed on "" / "windowed". Throws DeviceError naming the monitor (the window stays where
  /// it was) when there is no such monitor.
  void moveToMonitor(const std::string& monitor);
  /// What GLFW reports when a monitor is unplugged: when it is the one the window is fullscreen
  /// on, the window goes windowed on the operator's monitor and keeps showing. Returns whether it
  /// moved. (Called by GLFW's monitor callback; public so the reaction can be tested.)
  bool monitorDisconnected(const std::string& name);
  /// The monitors now connected, by name, in GLFW's order (index 0 is the primary).
  static std::vector<std::string> monitors();
  /// The window's content as last drawn (BGR, the framebuffer's size): a real screenshot.
  cv::Mat grab();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air
