#pragma once
// The live loop on a real rig (`air run --front DEVICE ...`): an RGB-D camera in front, an
// optional one behind for the head, an optional pan/tilt drive (without one the platform is taken
// to stand at fixed angles), through the same FramePipeline as the virtual rig. Every device is
// opened by the name `air devices` lists (io/devices' device factory), with the intrinsics of the
// calibrated rig.yaml where the device reports none.
#include <functional>
#include <string>

#include "live/frame_pipeline.hpp"
#include "rig/pan_tilt_kinematics.hpp"
#include "rig/rig_calibration.hpp"
#include "runner/sim_run.hpp"

namespace air::sim {

struct LiveRunOptions {
  RigCalibration rig;  ///< the calibrated rig (required: a real rig has no truth to fall back on)
  std::string front;   ///< RGB-D device spec, e.g. openni2, openni2:Dummy, take.oni, freenect:0
  std::string rear;    ///< the same for the head camera; empty: no head tracking (default eye)
  std::string drive;   ///< pan/tilt spec, e.g. firmata:/dev/ttyACM0; empty: a fixed platform
  PanTilt fixed;       ///< the platform's commanded angles when there is no drive
  FramePipelineOptions pipeline;
  ContentAssets assets;
  bool opengl = false;  ///< correction renderer: CPU reference or OpenGL
  int frames = 90;      ///< stop after this many (or when on_frame says so, or a recording ends)
  /// Called after each frame (a window showing the projector image); false ends the run.
  std::function<bool(int frame, const FrameOutput& out)> on_frame;
};

/// Runs the loop on the devices. `scene` in the report names the front device. Throws
/// InvalidInput for a bad spec or option and DeviceError for a device that fails, naming it.
SimRunReport runLive(const LiveRunOptions& options);

}  // namespace air::sim
