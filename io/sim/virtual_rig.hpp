#pragma once
// The virtual rig (design.md §6): a simulated world standing in for every device, with known
// ground truth. It implements the device ports: front and rear RGB-D cameras, the pan/tilt drive
// and the projector. Time is simulated (a ManualClock) so runs are deterministic for a seed.
//
// Timing: each camera has a frame period (1 / rate_hz). grab() moves the rig's clock forward to
// that camera's next frame time if the clock is behind it (never backwards), moves the world
// (people, sheets, servos) to that time, renders, and stamps the frame with it. advance() moves
// the clock by hand. Servos move towards their last command at their speed limit, then settle.
//
// Sensors (sim/depth_sensor_model.hpp, sim/color_renderer.hpp): the front camera uses
// scene.front_sensor's model at the true servo pose, the rear one scene.rear_sensor's at
// truth().world_from_rear; colour images see albedo x (ambient + projector light, with shadows)
// through each sensor's image formation (sim/color_imaging.hpp: defocus, motion blur over the
// exposure, which is centred on the frame's stamp, vignetting, shot and read noise, JPEG or
// Bayer), or with Imperfections::color_imaging off, scene.color_noise grey levels (times the
// sensor's noise_scale). The depth cameras carry the scene's systematic errors
// (Imperfections::activeDepthErrors()): a unit's fixed pattern and wiggling phase are drawn from
// (seed, sensor) alone, the warm-up drift follows the simulated time. Random numbers are a
// function of (seed, sensor, frame sequence, pixel): frames do not depend on thread count.
// Pan/tilt: limits +-170 deg pan, +-60 deg tilt (commands beyond are clamped), quantized to
// scene.servos.quantization; read() reports the angles sent (the ramp towards the command, in
// commanded units) and `moving` until settle_time after the ramp arrives; the platform itself
// lags, stops within its dead band and has backlash (sim/virtual_servo.hpp). The ports may be used
// from several threads (one lock serialises them); world() is not guarded.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>

#include "ports/device_ports.hpp"
#include "rig/rig_calibration.hpp"
#include "sim/scene.hpp"

namespace air::sim {

class World;

class VirtualRig {
 public:
  explicit VirtualRig(SceneDescription scene, std::uint64_t seed = 1);
  ~VirtualRig();
  VirtualRig(const VirtualRig&) = delete;
  VirtualRig& operator=(const VirtualRig&) = delete;

  const SceneDescription& scene() const;
  /// The scene's true rig: what a perfect calibration would find.
  const RigCalibration& truth() const;
  const Clock& clock() const;
  Timestamp now() const;
  /// Moves simulated time forward by `seconds` (world and servos follow).
  void advance(double seconds);

  /// Whether the cameras render colour images (both do by default). A live loop that only needs
  /// depth (the surface and the head stages) turns colour off: 1080p colour costs ten depth frames.
  void setColorEnabled(bool front_color, bool rear_color);
  /// Whether a time-of-flight camera gives its infrared amplitude image with each depth image
  /// (RgbdFrame::ir; on by default, as a Kinect v2 does; a structured-light camera has none).
  /// The calibration's depth step finds the board in it; a live loop has no use for it.
  void setInfraredEnabled(bool front, bool rear);
  // Device ports, owned by the rig.
  RgbdSource& front();
  RgbdSource& rear();
  PanTiltDrive& motors();
  ProjectorSink& projector();

  /// True servo angles now, in the commanded units (where the platform physically is: after
  /// quantization, speed limit, lag, dead band and backlash; the truth, for scoring);
  /// truth().motors.worldFromFront(servoPosition()) is the front camera's true pose. The drive
  /// port reports only the angles sent.
  PanTilt servoPosition() const;
  Eigen::Isometry3d trueWorldFromFront() const;
  /// What the projector currently shows (BGR, projector resolution); black at start.
  const cv::Mat& projectedImage() const;

  /// The observer's view now (BGR, the observer camera's size): an ideal camera at the user's eye
  /// seeing albedo x (ambient + projector light), nothing nearer than 0.2 m (its own head).
  /// Default pose from the scene file.
  cv::Mat renderObserver();
  void setObserver(const Eigen::Isometry3d& world_from_eye, const PinholeCamera& camera);
  Eigen::Isometry3d worldFromObserver() const;
  /// Moves board `board` to its placement `pose` (-1 hides it).
  void setBoardPose(int board, int pose);

  World& world();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air::sim
