#include "calibration/graycode_step.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace {

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

}  // namespace

std::string GrayCodeStepOptions::invalidReason() const {
  if (poses_needed < calibration.min_poses)
    return "poses_needed must be at least calibration.min_poses (" +
           std::to_string(calibration.min_poses) + ")";
  if (!(latency_s >= 0.0) || latency_s > 10.0) return "latency_s must be in 0..10 seconds";
  if (max_stale_frames < 0) return "max_stale_frames must not be negative";
  const std::string why = calibration.invalidReason();
  return why.empty() ? why : "calibration: " + why;
}

RigWait sleepingWait() {
  return [](double seconds) {
    if (seconds > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  };
}

GrayCodeProjectorStep::GrayCodeProjectorStep(ProjectorSink& projector, RgbdSource& camera,
                                             const Clock& clock, RigWait wait,
                                             GrayCodeStepOptions options)
    : projector_(projector),
      camera_(camera),
      clock_(clock),
      wait_(std::move(wait)),
      options_(std::move(options)),
      calibrator_(options_.calibration) {
  const std::string why = options_.invalidReason();
  if (!why.empty()) throw InvalidInput("Gray-code step options: " + why);
  if (projector_.resolution() != options_.calibration.projector)
    throw InvalidInput("Gray-code step: " + projector_.name() + " is " +
                       sizeText(projector_.resolution()) + ", the options say " +
                       sizeText(options_.calibration.projector));
  if (!wait_) wait_ = sleepingWait();
  patterns_ = graycodePatterns(options_.calibration.projector);
}

std::string GrayCodeProjectorStep::instructions() const {
  const int accepted = static_cast<int>(accepted_corners_.size());
  if (accepted >= options_.poses_needed) return "All board poses captured: solve";
  const BoardSpec& b = options_.calibration.board;
  return "Place the printed " + std::to_string(b.cols) + "x" + std::to_string(b.rows) +
         " chessboard where the projector lights it and the camera sees it, at a new position "
         "and tilt (pose " +
         std::to_string(accepted + 1) + " of " + std::to_string(options_.poses_needed) +
         "); keep it still while the " + std::to_string(patterns_.size()) + " patterns are shown";
}

GrayCodePose GrayCodeProjectorStep::captureSequence(const std::string& name) {
  GrayCodePose pose;
  pose.name = name;
  pose.images.reserve(patterns_.size());
  const Timestamp latency = fromSeconds(options_.latency_s);
  for (size_t i = 0; i < patterns_.size(); ++i) {
    const Timestamp shown = clock_.now();
    projector_.show(patterns_[i], shown);
    wait_(options_.latency_s);
    // A frame exposed before the image reached the screen shows the previous pattern: drop it.
    for (int stale = 0;; ++stale) {
      std::optional<RgbdFrame> f = camera_.grab();
      if (!f)
        throw DeviceError(camera_.name() + ": the stream ended during the Gray-code sequence");
      if (f->color.empty()) throw DeviceError(camera_.name() + ": delivers no color image");
      if (f->color_time >= shown + latency) {
        cv::Mat grey;
        if (f->color.channels() == 3)
          cv::cvtColor(f->color, grey, cv::COLOR_BGR2GRAY);
        else
          grey = f->color;
        pose.images.push_back(grey);
        break;
      }
      if (stale >= options_.max_stale_frames)
        throw DeviceError(camera_.name() + ": " + std::to_string(stale + 1) +
                          " frames in a row are older than the projected pattern " +
                          std::to_string(i) + " (is the camera's clock the rig's?)");
    }
  }
  // Leave the projector dark, as a wizard step between captures does.
  projector_.show(patterns_.back(), clock_.now());
  return pose;
}

CaptureVerdict GrayCodeProjectorStep::capture(const CaptureInput& /*input*/) {
  CaptureVerdict v;
  if (static_cast<int>(accepted_corners_.size()) >= options_.poses_needed) {
    v.reason = "every board pose is captured";
    return v;
  }
  ++captured_;
  char name[32];
  std::snprintf(name, sizeof(name), "pose_%02d", captured_);
  const GrayCodePose pose = captureSequence(name);
  GrayCodePoseCorners c = calibrator_.decoder().projectorCorners(pose, options_.calibration.board);
  const CaptureQuality& q = options_.quality;
  const BoardDetection& d = c.board;
  auto refuse = [&](const std::string& why) {
    v.reason = std::string(name) + ": " + why;
    ++rejected_;
    return v;
  };
  if (!d.found) return refuse(c.reason);
  v.overlay = d.corners;
  char why[240];
  if (d.sharpness < q.min_sharpness) {
    std::snprintf(why, sizeof(why),
                  "too blurred: sharpness %.0f, at least %.0f needed (hold still, focus)",
                  d.sharpness, q.min_sharpness);
    return refuse(why);
  }
  if (d.coverage < q.min_coverage) {
    std::snprintf(why, sizeof(why),
                  "too little image coverage: the board fills %.1f%% of the image, at least "
                  "%.1f%% needed (bring it closer)",
                  100.0 * d.coverage, 100.0 * q.min_coverage);
    return refuse(why);
  }
  const cv::Size size = pose.images.front().size();
  const std::vector<cv::Point3f> object = options_.calibration.board.objectPoints();
  for (size_t k = 0; k < accepted_corners_.size(); ++k) {
    const std::vector<cv::Point2f>& earlier = accepted_corners_[k];
    if (earlier.size() != d.corners.size()) continue;
    if (!poseChange(object, earlier, d.corners, size).distinct(q))
      return refuse("pose too close to accepted pose " + std::to_string(k + 1) +
                    ": move or tilt the board further");
  }
  if (!c.usable()) return refuse(c.reason);
  const std::vector<cv::Point2f> corners = d.corners;
  const GrayCodePoseReport& r = calibrator_.addCorners(std::move(c), size);
  if (!r.used) {
    // addCorners keeps it (its figures are reported) but calibrate() will not use it.
    return refuse(r.reason);
  }
  accepted_corners_.push_back(corners);
  if (observer_) observer_(pose);
  v.accepted = true;
  v.reason = std::string(name) + ": " + std::to_string(r.corners_used) + " of " +
             std::to_string(r.corners_found) + " corners mapped into the projector";
  return v;
}

StepProgress GrayCodeProjectorStep::progress() const {
  return {static_cast<int>(accepted_corners_.size()), options_.poses_needed, rejected_};
}

StepReport GrayCodeProjectorStep::solve(RigCalibration* rig) {
  const GrayCodeCalibration g = calibrator_.calibrate();  // throws with the reasons
  result_ = g;
  rig->projector = g.projector;
  rig->front_from_projector = rig->front.color_from_depth.inverse() * g.camera_from_projector;
  if (!g.camera_fixed) rig->front.color = g.camera;
  rig->residuals["projector_graycode_rms_px"] = g.projector_rms;
  rig->residuals["projector_graycode_stereo_rms_px"] = g.stereo_rms;
  StepReport rep;
  rep.step = id();
  rep.passed = g.projector_rms < 1.0 && g.stereo_rms < 1.0;
  char verdict[240];
  std::snprintf(verdict, sizeof(verdict),
                "projector calibrated from %zu board poses by Gray code: reprojection RMS %.3f px "
                "(projector), %.3f px (camera), %.3f px (stereo)",
                accepted_corners_.size(), g.projector_rms, g.camera_rms, g.stereo_rms);
  rep.verdict = verdict;
  const Eigen::Vector3d t = rig->front_from_projector.translation();
  rep.figures = {{"fx (px)", g.projector.fx},         {"fy (px)", g.projector.fy},
                 {"cx (px)", g.projector.cx},         {"cy (px)", g.projector.cy},
                 {"RMS (px)", g.projector_rms},       {"camera RMS (px)", g.camera_rms},
                 {"stereo RMS (px)", g.stereo_rms},   {"projector x in front (m)", t.x()},
                 {"projector y in front (m)", t.y()}, {"projector z in front (m)", t.z()}};
  for (const GrayCodePoseReport& p : g.poses)
    if (p.used) rep.per_capture_px.emplace_back(p.name, p.projector_rms);
  return rep;
}

void GrayCodeProjectorStep::reset() {
  calibrator_ = GrayCodeCalibrator(options_.calibration);
  accepted_corners_.clear();
  rejected_ = 0;
  captured_ = 0;
  result_ = {};
}

}  // namespace air
