#pragma once
// The projector output (design.md §7): a GLFW window showing the corrected image, fullscreen on
// a chosen monitor, windowed where there is only one monitor (the operator's). The image is
// drawn as a texture on a full-window quad, pixel for pixel when the window has the image's size.
#include <memory>
#include <opencv2/core.hpp>
#include <string>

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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air
