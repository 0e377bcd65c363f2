#pragma once
// One frame of the live pipeline (design.md §5): the front depth with the motor angles becomes
// the world surface, the rear frame the user's eye, the application its content, and the
// two-pass correction the projector image. No threads and no devices here: the caller brings
// frames (from any RgbdSource) and shows the result (on any ProjectorSink); io/ and app/ wire
// them. The stages keep their own state (temporal filter, fusion keyframes, background model,
// tracks), so frames must come in time order.
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "content/make_content.hpp"
#include "depth/surface_stage.hpp"
#include "geometry/virtual_screen.hpp"
#include "projection/correction_renderer.hpp"
#include "projection/virtual_screen_fit.hpp"
#include "rig/motor_track.hpp"
#include "rig/rig_calibration.hpp"
#include "tracking/head_tracker.hpp"

namespace air {

struct FramePipelineOptions {
  SurfaceStageOptions surface;
  tracking::HeadTrackerOptions head;
  ContentKind content = ContentKind::Checker;
  ContentOptions content_options;
  CorrectionOptions correction;
  ScreenFitOptions screen_fit;
  /// Pass-1 (the eye's image) size, pixels. Its aspect also shapes the fitted screen.
  int pass1_width = 1280;
  int pass1_height = 720;
  /// false: no correction at all: the eye's image is shown by the projector as it is (the
  /// baseline the paper's correction is measured against).
  bool correct = true;
  /// The eye to render from, world metres, instead of the head tracker's (the paper's
  /// evaluation gives the observer's position); the tracker still runs when rear frames come.
  std::optional<Eigen::Vector3d> fixed_eye;
  /// Where the eye is assumed before anyone is tracked (and with no rear camera): world metres.
  Eigen::Vector3d default_eye = Eigen::Vector3d(0.0, 0.0, -1.5);
  /// A fixed virtual screen instead of one fitted to the footprint every frame.
  std::optional<VirtualScreen> fixed_screen;
  /// Refit the screen only when the eye moved more than this (metres) or the footprint's
  /// centre more than this since the last fit: a steady screen keeps the content steady.
  double refit_distance = 0.02;
  /// Multiply the image by the tracker's fade (content fades out when the user is lost).
  bool apply_fade = true;

  /// Empty when valid; otherwise "group.field: reason".
  std::string invalidReason() const;
};

struct FrameTimings {
  double surface_ms = 0.0;
  double head_ms = 0.0;
  double content_ms = 0.0;  ///< the screen fit and the content scene
  double correction_ms = 0.0;
  double total_ms = 0.0;
};

struct FrameOutput {
  cv::Mat projector_image;  ///< BGR at the projector's size; black when nothing to show
  /// Why the image is black or held, for the status line; empty when all went well.
  std::string status;
  SurfaceResult surface;  ///< the surface stage's result (its mesh is what pass 2 rendered)
  tracking::ViewerState viewer;
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();  ///< what pass 1 rendered from
  VirtualScreen screen;
  std::vector<Eigen::Vector3d> checker_corners;  ///< world inner corners when the checker runs
  PanTilt angles;                                ///< commanded angles at the front frame's time
  Eigen::Isometry3d world_from_projector = Eigen::Isometry3d::Identity();
  FrameTimings timings;
};

class FramePipeline {
 public:
  /// `renderer` does pass 1 and 2 (CPU reference or OpenGL); `assets` what the content needs
  /// (io/content_files loads them). Throws InvalidInput naming the field for bad options or rig.
  FramePipeline(const RigCalibration& rig, FramePipelineOptions options,
                std::unique_ptr<CorrectionRenderer> renderer, ContentAssets assets = {});
  ~FramePipeline();
  FramePipeline(const FramePipeline&) = delete;
  FramePipeline& operator=(const FramePipeline&) = delete;

  /// One frame: `front` (required: its depth) with the angles from `motors`, `rear` (may be
  /// null: no tracking this frame), shown at `display_time`. Surface and head run in parallel.
  FrameOutput process(const RgbdFrame& front, const MotorTrack& motors, const RgbdFrame* rear,
                      Timestamp display_time);

  /// Teaches the head tracker's background one rear frame (an empty room is best).
  void learnBackground(const RgbdFrame& rear);

  const FramePipelineOptions& options() const { return options_; }
  /// Changes options live. The surface stage (its temporal filter and fusion) is rebuilt only
  /// with `rebuild_surface`, the head tracker (its background model and tracks) only with
  /// `rebuild_tracker`; otherwise only its head model and viewer options change. Throws
  /// InvalidInput naming the field, nothing changed.
  void setOptions(const FramePipelineOptions& options, bool rebuild_surface = true,
                  bool rebuild_tracker = true);
  /// Replaces what the content needs (a moved pipe layout, another panorama) from the next frame.
  void setAssets(ContentAssets assets) { assets_ = std::move(assets); }
  const ContentAssets& assets() const { return assets_; }
  const RigCalibration& rig() const { return rig_; }
  const tracking::HeadTracker& tracker() const { return *tracker_; }
  CorrectionRenderer& renderer() { return *renderer_; }

 private:
  RigCalibration rig_;
  FramePipelineOptions options_;
  std::unique_ptr<CorrectionRenderer> renderer_;
  ContentAssets assets_;
  std::unique_ptr<SurfaceStage> surface_;
  std::unique_ptr<tracking::HeadTracker> tracker_;
  std::optional<VirtualScreen> screen_;
  Eigen::Vector3d screen_eye_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d screen_footprint_centre_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_eye_ = Eigen::Vector3d::Zero();
  bool have_eye_ = false;
};

}  // namespace air
