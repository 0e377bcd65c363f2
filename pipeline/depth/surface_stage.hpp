#pragma once
// The surface stage of the live pipeline (design.md §5 "Surface"): front depth frame + motor
// angles -> world-space surface mesh. In order: the depth filter (temporal, flying pixels,
// edge-preserving spatial), hole filling, fusion of earlier pan/tilt views (beyond the paper,
// off by default), meshing on the pixel grid, and the mesh to world with world_from_front at the
// motor angles interpolated at the frame's depth time.
//
// The temporal filter restarts when the platform turned since the previous frame (pixels no
// longer see the same surface). Deterministic: the same frames and readings give the same mesh
// whatever the number of threads.
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "depth/depth_filter.hpp"
#include "depth/depth_mesher.hpp"
#include "depth/hole_filler.hpp"
#include "depth/surface_fusion.hpp"
#include "geometry/surface_mesh.hpp"
#include "ports/frames.hpp"
#include "rig/motor_track.hpp"
#include "rig/rig_calibration.hpp"

namespace air {

struct SurfaceStageOptions {
  bool filter = true;
  DepthFilterOptions filter_options;
  bool fill = true;
  HoleFillerOptions fill_options;
  bool fusion = false;
  SurfaceFusionOptions fusion_options;
  MeshOptions mesh;  ///< mesh.step 2 for a quarter of the triangles
  /// The temporal filter restarts when pan or tilt changed by more than this since the previous
  /// frame (0.05 deg: a third of a Kinect v2 pixel) or the frames are further apart than
  /// max_frame_gap_s.
  double restart_angle_deg = 0.05;
  double max_frame_gap_s = 0.5;

  /// The same discontinuity rule everywhere (filter, filler, fusion, mesher).
  void setEdges(const DepthDiscontinuity& edges);

  /// For a Kinect v2 (time of flight): its noise, holes at edges filled from the foreground (a
  /// grazing slope belongs to the near object). The defaults.
  static SurfaceStageOptions kinectV2();
  /// For a Kinect 360 (structured light): its noise (Nguyen et al.), holes at edges filled from
  /// the background (the emitter's shadow beside an object falls on what is behind it).
  static SurfaceStageOptions kinect360();
  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

struct SurfaceTimings {
  double filter_ms = 0.0;
  double fill_ms = 0.0;
  double fusion_ms = 0.0;
  double mesh_ms = 0.0;  ///< meshing and the transform to world (one pass)
  double total_ms = 0.0;
};

/// Where each pixel of SurfaceResult::depth came from.
enum class DepthSource : std::uint8_t { None = 0, Measured = 1, Filled = 2, Fused = 3 };

struct SurfaceResult {
  /// Empty on success; otherwise why there is no mesh (e.g. no motor reading near the frame).
  std::string failure;
  SurfaceMesh mesh;  ///< world; filled = 1 for vertices from hole filling; frame's depth_time
  cv::Mat depth;     ///< CV_32FC1 front depth after filtering, filling and fusion; 0 = none
  cv::Mat source;    ///< CV_8UC1 DepthSource per pixel
  PanTilt angles;    ///< commanded angles at the frame's depth time
  Eigen::Isometry3d world_from_front = Eigen::Isometry3d::Identity();
  int pixels_measured = 0;
  int pixels_filled = 0;
  int pixels_fused = 0;
  HoleFillResult holes;  ///< the filler's counts; holes.depth is `depth`, holes.filled the mask
  FusionStats fusion;
  SurfaceTimings timings;

  bool ok() const { return failure.empty(); }
};

class SurfaceStage {
 public:
  /// Uses rig.front.depth (the camera) and rig's kinematics. Throws InvalidInput naming the field
  /// when the camera or the options are invalid.
  explicit SurfaceStage(const RigCalibration& rig, SurfaceStageOptions options = {});

  /// One front frame. The angles are where `motors` puts the platform at frame.depth_time
  /// (MotorTrack::platformAt with the rig's servo model); when it has none there the
  /// result has `failure` set and no mesh. Throws InvalidInput naming the input when the depth
  /// image is empty, not CV_32FC1 or not the depth camera's size.
  SurfaceResult process(const RgbdFrame& frame, const MotorTrack& motors);
  /// The same with the angles given (a fixed platform, a recording with known angles). A moving
  /// platform keeps its views out of the fusion's keyframes.
  SurfaceResult process(const RgbdFrame& frame, const PanTilt& angles, bool moving = false);
  /// The same into `result`, reusing its images and mesh buffers (a live loop's way: no
  /// allocation per frame once the sizes are known).
  void process(const RgbdFrame& frame, const MotorTrack& motors, SurfaceResult& result);
  void process(const RgbdFrame& frame, const PanTilt& angles, bool moving, SurfaceResult& result);

  /// Forgets the temporal filter's state and the fusion's keyframes.
  void reset();

  const SurfaceStageOptions& options() const { return options_; }
  const RigCalibration& rig() const { return rig_; }
  const DepthRays& rays() const { return *rays_; }

 private:
  RigCalibration rig_;
  SurfaceStageOptions options_;
  std::shared_ptr<const DepthRays> rays_;
  DepthFilter filter_;
  HoleFiller filler_;
  SurfaceFusion fusion_;
  DepthMesher mesher_;
  cv::Mat filtered_;   // the filter's output, reused from frame to frame
  cv::Mat corrected_;  // the frame's depth with the depth correction taken out
  std::optional<PanTilt> previous_angles_;
  Timestamp previous_time_ = 0;
};

}  // namespace air
