#include "depth/surface_stage.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "depth/depth_checks.hpp"
#include "geometry/errors.hpp"

namespace air {

namespace {

using StageClock = std::chrono::steady_clock;

double millisecondsSince(StageClock::time_point start) {
  return std::chrono::duration<double, std::milli>(StageClock::now() - start).count();
}

std::shared_ptr<const DepthRays> raysFor(const RigCalibration& rig) {
  const std::string reason = rig.front.depth.invalidReason();
  if (!reason.empty()) throw InvalidInput("surface stage: rig front.depth: " + reason);
  return std::make_shared<const DepthRays>(rig.front.depth);
}

const SurfaceStageOptions& validated(const SurfaceStageOptions& options) {
  const std::string reason = options.invalidReason();
  if (!reason.empty()) throw InvalidInput("SurfaceStageOptions: " + reason);
  return options;
}

}  // namespace

void SurfaceStageOptions::setEdges(const DepthDiscontinuity& edges) {
  filter_options.edges = edges;
  fill_options.edges = edges;
  fusion_options.edges = edges;
  mesh.edges = edges;
}

SurfaceStageOptions SurfaceStageOptions::kinectV2() {
  SurfaceStageOptions o;
  o.filter_options.noise = DepthNoise::kinectV2();
  o.fill_options.at_discontinuity = DiscontinuityFill::Foreground;
  return o;
}

SurfaceStageOptions SurfaceStageOptions::kinect360() {
  SurfaceStageOptions o;
  o.filter_options.noise = DepthNoise::kinect360();
  o.fill_options.at_discontinuity = DiscontinuityFill::Background;
  return o;
}

std::string SurfaceStageOptions::invalidReason() const {
  if (std::string r = filter_options.invalidReason(); !r.empty()) return "filter_options." + r;
  if (std::string r = fill_options.invalidReason(); !r.empty()) return "fill_options." + r;
  if (std::string r = fusion_options.invalidReason(); !r.empty()) return "fusion_options." + r;
  if (std::string r = mesh.invalidReason(); !r.empty()) return "mesh." + r;
  if (!(restart_angle_deg >= 0.0)) return "restart_angle_deg: must not be negative";
  if (!(max_frame_gap_s > 0.0)) return "max_frame_gap_s: must be positive";
  return {};
}

SurfaceStage::SurfaceStage(const RigCalibration& rig, SurfaceStageOptions options)
    : rig_(rig),
      options_(validated(options)),
      rays_(raysFor(rig)),
      filter_(options_.filter_options),
      filler_(rays_, options_.fill_options),
      fusion_(rays_, options_.fusion_options),
      mesher_(rays_, options_.mesh) {}

void SurfaceStage::reset() {
  filter_.reset();
  fusion_.clear();
  previous_angles_.reset();
}

SurfaceResult SurfaceStage::process(const RgbdFrame& frame, const MotorTrack& motors) {
  SurfaceResult result;
  process(frame, motors, result);
  return result;
}

SurfaceResult SurfaceStage::process(const RgbdFrame& frame, const PanTilt& angles, bool moving) {
  SurfaceResult result;
  process(frame, angles, moving, result);
  return result;
}

void SurfaceStage::process(const RgbdFrame& frame, const MotorTrack& motors,
                           SurfaceResult& result) {
  // Where the platform stands at the frame's time: the readings are what was sent, the servo
  // model (lag, hysteresis) says where that put the platform.
  const std::optional<PanTilt> angles = motors.platformAt(frame.depth_time, rig_.motors);
  if (angles) {
    process(frame, *angles, motors.movingAt(frame.depth_time), result);
    return;
  }
  depth_detail::requireDepthImage(frame.depth, "surface stage front depth",
                                  rig_.front.depth.size());
  result = SurfaceResult();
  result.failure =
      "no motor reading within " + std::to_string(motors.options().max_extrapolation / 1'000'000) +
      " ms of the front depth frame at t = " + std::to_string(toSeconds(frame.depth_time)) +
      " s (" + std::to_string(motors.size()) + " readings kept)";
  result.mesh.clear();
  result.mesh.timestamp_ns = frame.depth_time;
}

void SurfaceStage::process(const RgbdFrame& frame, const PanTilt& angles, bool moving,
                           SurfaceResult& result) {
  const StageClock::time_point start = StageClock::now();
  depth_detail::requireDepthImage(frame.depth, "surface stage front depth",
                                  rig_.front.depth.size());
  result.failure.clear();
  result.angles = angles;
  result.world_from_front = rig_.worldFromFront(angles.pan, angles.tilt);
  result.mesh.timestamp_ns = frame.depth_time;
  result.pixels_measured = result.pixels_filled = result.pixels_fused = 0;
  result.fusion = FusionStats();
  result.timings = SurfaceTimings();

  // The temporal state is only valid while every pixel keeps looking at the same surface.
  const double restart = options_.restart_angle_deg * 3.14159265358979323846 / 180.0;
  if (previous_angles_ &&
      (std::abs(angles.pan - previous_angles_->pan) > restart ||
       std::abs(angles.tilt - previous_angles_->tilt) > restart ||
       frame.depth_time < previous_time_ ||
       frame.depth_time - previous_time_ > fromSeconds(options_.max_frame_gap_s)))
    filter_.reset();
  previous_angles_ = angles;
  previous_time_ = frame.depth_time;

  StageClock::time_point step = StageClock::now();
  // The depth camera's range bias (rig.yaml front.depth_correction) out first: every later
  // stage works on the corrected depth.
  const cv::Mat* measured_depth = &frame.depth;
  if (!rig_.front.depth_correction.empty()) {
    rig_.front.depth_correction.apply(frame.depth, corrected_);
    measured_depth = &corrected_;
  }
  const cv::Mat& depth_in = *measured_depth;
  cv::Mat& filtered = filtered_;
  if (options_.filter) {
    filter_.apply(depth_in, filtered);
  } else {
    filtered.create(depth_in.size(), CV_32FC1);
    for (int v = 0; v < filtered.rows; ++v) {
      const float* in = depth_in.ptr<float>(v);
      float* out = filtered.ptr<float>(v);
      for (int u = 0; u < filtered.cols; ++u) out[u] = depth_detail::measured(in[u]) ? in[u] : 0.0f;
    }
  }
  result.timings.filter_ms = millisecondsSince(step);

  step = StageClock::now();
  if (options_.fill) {
    filler_.fill(filtered, result.holes);
  } else {
    result.holes = HoleFillResult();
    result.holes.depth = filtered.clone();
    result.holes.filled = cv::Mat(filtered.size(), CV_8UC1, cv::Scalar(0));
  }
  result.depth = result.holes.depth;
  cv::Mat& filled = result.holes.filled;
  result.timings.fill_ms = millisecondsSince(step);

  step = StageClock::now();
  cv::Mat fused;
  if (options_.fusion) {
    const cv::Mat measured = filtered > 0.0;
    result.fusion = fusion_.fuse(result.world_from_front, frame.depth_time, result.depth, filled,
                                 measured, fused);
    if (!moving) fusion_.insert(filtered, result.world_from_front, angles, frame.depth_time);
    result.fusion.keyframes = static_cast<int>(fusion_.keyframes());
  }
  result.timings.fusion_ms = millisecondsSince(step);

  // Where each pixel came from, and how many of each, row by row in parallel.
  result.source.create(filtered.size(), CV_8UC1);
  std::vector<std::array<int, 3>> per_row(static_cast<std::size_t>(filtered.rows));
  cv::parallel_for_(cv::Range(0, filtered.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* m = filtered.ptr<float>(v);
      const std::uint8_t* f = filled.ptr<std::uint8_t>(v);
      const std::uint8_t* g = fused.empty() ? nullptr : fused.ptr<std::uint8_t>(v);
      std::uint8_t* s = result.source.ptr<std::uint8_t>(v);
      std::array<int, 3> counts{0, 0, 0};  // measured, filled, fused
      for (int u = 0; u < result.source.cols; ++u) {
        DepthSource source = DepthSource::None;
        if (m[u] > 0.0f) {
          source = DepthSource::Measured;
        } else if (g != nullptr && g[u]) {
          source = DepthSource::Fused;
        } else if (f[u]) {
          source = DepthSource::Filled;
        }
        s[u] = static_cast<std::uint8_t>(source);
        counts[0] += source == DepthSource::Measured;
        counts[1] += source == DepthSource::Filled;
        counts[2] += source == DepthSource::Fused;
      }
      per_row[static_cast<std::size_t>(v)] = counts;
    }
  });
  for (const std::array<int, 3>& counts : per_row) {
    result.pixels_measured += counts[0];
    result.pixels_filled += counts[1];
    result.pixels_fused += counts[2];
  }

  step = StageClock::now();
  mesher_.mesh(result.depth, filled, result.world_from_front, result.mesh);
  result.timings.mesh_ms = millisecondsSince(step);
  result.timings.total_ms = millisecondsSince(start);
}

}  // namespace air
