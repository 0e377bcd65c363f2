#pragma once
// The live loop on a real rig (`air run --front DEVICE ...`): an RGB-D camera in front, an
// optional one behind for the head, an optional pan/tilt drive (commanded to `fixed` at the start
// and parked at the end; without one the platform is taken to stand at `fixed`), through the same
// FramePipeline as the virtual rig. Every device is opened by the name `air devices` lists
// (io/devices' device factory), with the intrinsics of the calibrated rig.yaml where the device
// reports none.
#include <functional>
#include <memory>
#include <string>

#include "live/frame_pipeline.hpp"
#include "ports/device_ports.hpp"
#include "rig/pan_tilt_kinematics.hpp"
#include "rig/rig_calibration.hpp"
#include "runner/sim_run.hpp"

namespace air::sim {

struct LiveRunOptions {
  RigCalibration rig;  ///< the calibrated rig (required: a real rig has no truth to fall back on)
  std::string front;   ///< RGB-D device spec, e.g. openni2, openni2:Dummy, take.oni, freenect:0
  std::string rear;    ///< the same for the head camera; empty: no head tracking (default eye)
  std::string drive;   ///< pan/tilt spec, e.g. firmata:/dev/ttyACM0; empty: a fixed platform
  PanTilt fixed;       ///< where the drive is sent at the start; without one, where it stands
  FramePipelineOptions pipeline;
  ContentAssets assets;
  bool opengl = false;  ///< correction renderer: CPU reference or OpenGL
  int frames = 90;      ///< stop after this many (or when on_frame says so, or a recording ends)
  /// Called after each frame (a window showing the projector image); false ends the run.
  std::function<bool(int frame, const FrameOutput& out)> on_frame;
  /// Where the drive's lines go: the move to `fixed` at the start, a command clamped to a limit,
  /// a lost connection, the park at the end (the app prints them).
  std::function<void(const std::string&)> log;
  /// Seconds between attempts to reopen a camera that was lost.
  double reconnect_seconds = 1.0;
  /// How the devices are opened: empty means by name through io/devices (openRgbdSource,
  /// openPanTiltDrive with the servo options' limits, speed and park). Set to open other
  /// implementations of the same ports (tests unplug a camera or a servo board this way).
  std::function<std::unique_ptr<RgbdSource>(const std::string& spec,
                                            const RgbdIntrinsics& from_rig)>
      open_camera;
  std::function<std::unique_ptr<PanTiltDrive>(const std::string& spec,
                                              std::function<void(const std::string&)> log)>
      open_drive;
};

/// Runs the loop on the devices. `scene` in the report names the front device. Throws
/// InvalidInput for a bad spec or option and DeviceError for a device that fails, naming it.
SimRunReport runLive(const LiveRunOptions& options);

}  // namespace air::sim
