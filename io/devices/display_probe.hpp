#pragma once
// The displays and the OpenGL this machine offers, as GLFW sees them: the projector needs a
// monitor of its own (design.md §7: fullscreen on a chosen monitor) and the renderer an
// OpenGL 3.3 core context.
#include <string>
#include <vector>

namespace air::dev {

struct MonitorInfo {
  std::string name;
  int width = 0;  ///< current video mode, pixels
  int height = 0;
  int refresh_hz = 0;
  int x = 0;  ///< position on the virtual desktop
  int y = 0;
  bool primary = false;
};

struct DisplayInfo {
  bool available = false;  ///< GLFW could start (a display server is reachable)
  std::string error;       ///< why not, when not
  std::string display;     ///< $DISPLAY / $WAYLAND_DISPLAY
  std::vector<MonitorInfo> monitors;
  bool gl33 = false;  ///< an OpenGL 3.3 core context could be made
  std::string gl_version;
  std::string gl_renderer;
  std::string gl_error;
};

/// Starts GLFW, lists the monitors, makes a hidden 3.3 core context and reads its version.
DisplayInfo probeDisplay();

}  // namespace air::dev
