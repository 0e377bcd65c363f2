#include "live/frame_pipeline.hpp"

#include <chrono>
#include <future>
#include <opencv2/imgproc.hpp>

#include "content/checker_content.hpp"
#include "geometry/errors.hpp"
#include "projection/cpu_correction_renderer.hpp"
#include "projection/off_axis_view.hpp"
#include "projection/projector_footprint.hpp"

namespace air {

namespace {

using WallClock = std::chrono::steady_clock;

double msSince(WallClock::time_point start) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - start).count();
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  return points.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(points.size()));
}

}  // namespace

std::string FramePipelineOptions::invalidReason() const {
  if (std::string why = surface.invalidReason(); !why.empty()) return "surface." + why;
  if (std::string why = head.invalidReason(); !why.empty()) return "head." + why;
  if (std::string why = correction.invalidReason(); !why.empty()) return "correction." + why;
  if (std::string why = screen_fit.invalidReason(); !why.empty()) return "screen_fit." + why;
  if (std::string why = content_options.checker.invalidReason(); !why.empty())
    return "content_options.checker." + why;
  if (pass1_width < 16 || pass1_height < 16 || pass1_width > 8192 || pass1_height > 8192)
    return "pass1_width/pass1_height: must be 16..8192 pixels";
  if (!(refit_distance >= 0.0)) return "refit_distance: must not be negative";
  if (fixed_eye && !fixed_eye->allFinite()) return "fixed_eye: not finite";
  if (!default_eye.allFinite()) return "default_eye: not finite";
  return "";
}

FramePipeline::FramePipeline(const RigCalibration& rig, FramePipelineOptions options,
                             std::unique_ptr<CorrectionRenderer> renderer, ContentAssets assets)
    : rig_(rig),
      options_(std::move(options)),
      renderer_(std::move(renderer)),
      assets_(std::move(assets)) {
  if (renderer_ == nullptr) throw InvalidInput("frame pipeline: no correction renderer given");
  if (const std::string why = options_.invalidReason(); !why.empty())
    throw InvalidInput("frame pipeline options." + why);
  if (const std::string why = rig_.invalidReason(); !why.empty())
    throw InvalidInput("frame pipeline rig: " + why);
  options_.content_options.world_up = rig_.world_up;
  surface_ = std::make_unique<SurfaceStage>(rig_, options_.surface);
  tracker_ = std::make_unique<tracking::HeadTracker>(rig_, options_.head);
}

FramePipeline::~FramePipeline() = default;

void FramePipeline::setOptions(const FramePipelineOptions& options, bool rebuild_surface,
                               bool rebuild_tracker) {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("frame pipeline options." + why);
  // SurfaceStage takes its options only at construction.
  auto surface = rebuild_surface ? std::make_unique<SurfaceStage>(rig_, options.surface) : nullptr;
  if (rebuild_tracker)
    tracker_ = std::make_unique<tracking::HeadTracker>(rig_, options.head);
  else
    tracker_->setLiveOptions(options.head.head, options.head.viewer);
  if (surface) surface_ = std::move(surface);
  options_ = options;
  options_.content_options.world_up = rig_.world_up;
  screen_.reset();
}

void FramePipeline::learnBackground(const RgbdFrame& rear) {
  tracker_->learnBackground(rear);
}

FrameOutput FramePipeline::process(const RgbdFrame& front, const MotorTrack& motors,
                                   const RgbdFrame* rear, Timestamp display_time) {
  const auto start = WallClock::now();
  FrameOutput out;
  out.projector_image =
      cv::Mat(rig_.projector.height, rig_.projector.width, CV_8UC3, cv::Scalar::all(0));

  // Surface and head are independent: the head stage runs beside the surface stage.
  std::future<double> head;
  if (rear != nullptr)
    head = std::async(std::launch::async, [this, rear] {
      const auto t0 = WallClock::now();
      tracker_->process(*rear);
      return msSince(t0);
    });
  const auto t_surface = WallClock::now();
  out.surface = surface_->process(front, motors);
  out.timings.surface_ms = msSince(t_surface);
  if (head.valid()) out.timings.head_ms = head.get();
  out.viewer = tracker_->viewer(display_time);
  out.angles = out.surface.angles;

  // The eye: given, tracked (held while lost), or the default before anyone was seen.
  if (options_.fixed_eye) {
    out.eye = *options_.fixed_eye;
  } else if (out.viewer.valid) {
    out.eye = out.viewer.eye;
  } else if (have_eye_) {
    out.eye = last_eye_;
  } else {
    out.eye = options_.default_eye;
  }
  last_eye_ = out.eye;
  have_eye_ = true;

  if (!out.surface.ok()) {
    out.status = "no surface: " + out.surface.failure;
    out.timings.total_ms = msSince(start);
    return out;
  }
  out.world_from_projector = rig_.worldFromProjector(out.angles.pan, out.angles.tilt);

  // The virtual screen: fixed, or fitted to the footprint as the eye sees it (kept while
  // neither moved much, so the content does not swim).
  const auto t_content = WallClock::now();
  if (options_.fixed_screen) {
    out.screen = *options_.fixed_screen;
  } else {
    const std::vector<Eigen::Vector3d> footprint =
        projectorFootprint(out.surface.mesh, rig_.projector, out.world_from_projector);
    if (footprint.empty()) {
      out.status = "the projector sees no surface";
      out.timings.total_ms = msSince(start);
      return out;
    }
    const Eigen::Vector3d centre = centroid(footprint);
    if (!screen_ || (out.eye - screen_eye_).norm() > options_.refit_distance ||
        (centre - screen_footprint_centre_).norm() > options_.refit_distance) {
      ScreenFitOptions fit = options_.screen_fit;
      fit.aspect = static_cast<double>(options_.pass1_width) / options_.pass1_height;
      screen_ = fitVirtualScreen(out.eye, footprint, rig_.world_up, fit);
      screen_eye_ = out.eye;
      screen_footprint_centre_ = centre;
    }
    out.screen = *screen_;
  }

  ContentScene content;
  if (options_.content == ContentKind::Checker) {
    CheckerContent checker = makeCheckerContent(out.screen, options_.content_options.checker);
    out.checker_corners = std::move(checker.inner_corners);
    content = std::move(checker.scene);
  } else {
    content = makeContent(options_.content, assets_, options_.content_options, out.eye, out.screen);
  }
  const OffAxisView view =
      OffAxisView::make(out.eye, out.screen, options_.pass1_width, options_.pass1_height);
  if (const std::string why = view.invalidReason(); !why.empty()) {
    out.status = "no view from the eye: " + why;
    out.timings.total_ms = msSince(start);
    return out;
  }
  out.timings.content_ms = msSince(t_content);

  const auto t_correction = WallClock::now();
  if (options_.correct) {
    CorrectionInputs in;
    in.content = &content;
    in.view = view;
    in.surface = &out.surface.mesh;
    in.projector = rig_.projector;
    in.world_from_projector = out.world_from_projector;
    in.options = options_.correction;
    out.projector_image = renderer_->render(in);
  } else {
    // No correction: the projector shows the eye's image as it is.
    CpuCorrectionRenderer pass1;
    const cv::Mat eye_image = pass1.renderPass1(content, view, options_.correction.ambient);
    cv::resize(eye_image, out.projector_image, out.projector_image.size(), 0, 0, cv::INTER_AREA);
  }
  if (options_.apply_fade && !options_.fixed_eye && out.viewer.valid && out.viewer.fade < 1.0)
    out.projector_image.convertTo(out.projector_image, CV_8UC3, std::max(0.0, out.viewer.fade));
  if (!options_.fixed_eye && rear != nullptr && !out.viewer.live)
    out.status = out.viewer.valid ? "user lost: holding the last view" : "no user tracked yet";
  out.timings.correction_ms = msSince(t_correction);
  out.timings.total_ms = msSince(start);
  return out;
}

}  // namespace air
