#include "runner/sim_run.hpp"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <limits>
#include <numeric>
#include <opencv2/imgcodecs.hpp>

#include "calibration/motor_axis_calibration.hpp"
#include "calibration/rig_comparison.hpp"
#include "geometry/errors.hpp"
#include "ports/device_ports.hpp"
#include "projection/cpu_correction_renderer.hpp"
#include "projection/gl_correction_renderer.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"

namespace air::sim {

namespace {

using WallClock = std::chrono::steady_clock;

double msSince(WallClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - t0).count();
}

/// A GL correction renderer with a hidden GLFW window of its own for its context.
class OwnedGlRenderer final : public CorrectionRenderer {
 public:
  OwnedGlRenderer() {
    if (glfwInit() != GLFW_TRUE)
      throw DeviceError("OpenGL: GLFW could not start (no display? run under xvfb-run -a)");
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window_ = glfwCreateWindow(64, 64, "air correction", nullptr, nullptr);
    if (window_ == nullptr) {
      glfwTerminate();
      throw DeviceError("OpenGL: no 3.3 core context could be made on this display");
    }
    glfwMakeContextCurrent(window_);
    try {
      renderer_ = std::make_unique<GlCorrectionRenderer>();
    } catch (...) {
      glfwDestroyWindow(window_);
      glfwTerminate();
      throw;
    }
  }
  ~OwnedGlRenderer() override {
    glfwMakeContextCurrent(window_);
    renderer_.reset();
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  OwnedGlRenderer(const OwnedGlRenderer&) = delete;
  OwnedGlRenderer& operator=(const OwnedGlRenderer&) = delete;

  cv::Mat render(const CorrectionInputs& inputs) override {
    glfwMakeContextCurrent(window_);
    return renderer_->render(inputs);
  }
  std::string name() const override { return "opengl"; }

 private:
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<GlCorrectionRenderer> renderer_;
};

std::string frameName(int i) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", i);
  return name;
}

}  // namespace

void LoopStats::add(double sensors_ms, const FrameOutput& out, SimRunReport* report) {
  sensors.push_back(sensors_ms);
  surface.push_back(out.timings.surface_ms);
  head.push_back(out.timings.head_ms);
  content.push_back(out.timings.content_ms);
  correction.push_back(out.timings.correction_ms);
  if (!out.status.empty() && std::find(report->statuses.begin(), report->statuses.end(),
                                       out.status) == report->statuses.end())
    report->statuses.push_back(out.status);
  if (cv::countNonZero(out.projector_image.reshape(1)) > 0) ++report->frames_with_image;
}

void LoopStats::summarize(double seconds, double sensor_rate_hz, bool has_observer,
                          SimRunReport* report) const {
  report->seconds = seconds;
  report->frames_per_second = report->frames / std::max(seconds, 1e-9);
  // A 30 Hz sensor delivers a frame every 33.3 ms; a loop slower than that misses the rest.
  const double period_ms = 1000.0 / std::max(1.0, sensor_rate_hz);
  for (double t : total) report->dropped_frames += std::max(0, static_cast<int>(t / period_ms));
  report->stages = {{"sensors", stageStats(sensors)},
                    {"surface", stageStats(surface)},
                    {"head", stageStats(head)},
                    {"content", stageStats(content)},
                    {"correction", stageStats(correction)}};
  if (has_observer) report->stages.emplace_back("observer", stageStats(observer));
  report->stages.emplace_back("total", stageStats(total));
}

StageStats stageStats(std::vector<double> v) {
  StageStats s;
  if (v.empty()) return s;
  s.mean_ms = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  s.max_ms = *std::max_element(v.begin(), v.end());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  s.median_ms = v[v.size() / 2];
  return s;
}

std::unique_ptr<CorrectionRenderer> makeCorrectionRenderer(bool opengl) {
  if (opengl) return std::make_unique<OwnedGlRenderer>();
  return std::make_unique<CpuCorrectionRenderer>();
}

Eigen::Isometry3d believedFromScene(const RigCalibration& believed, const RigCalibration& truth) {
  Eigen::Isometry3d scene_from_gauge = Eigen::Isometry3d::Identity();
  toCommandedZeroGauge(truth.motors, &scene_from_gauge);
  return believedFromTrueWorld(believed, inCommandedZeroGauge(truth)) * scene_from_gauge.inverse();
}

SimRunReport runSimulation(const SimRunOptions& options) {
  if (options.frames < 1) throw InvalidInput("run: --frames must be at least 1");
  if (options.save_every < 1) throw InvalidInput("run: save_every must be at least 1");
  VirtualRig rig(loadScene(options.scene), options.seed);
  // The loop needs depth only; the observer renders its own colour image.
  rig.setColorEnabled(false, options.pipeline.head.face.enabled);
  rig.setInfraredEnabled(false, false);
  const RigCalibration believed = options.rig ? *options.rig : rig.truth();
  FramePipeline pipeline(believed, options.pipeline, makeCorrectionRenderer(options.opengl),
                         options.assets);

  SimRunReport report;
  report.scene = rig.scene().name;
  report.renderer = pipeline.renderer().name();
  report.rig_source = options.rig ? believed.source : "the scene's true rig";
  // The tracked eye is in the believed rig's world; the people walk in the scene's.
  const Eigen::Isometry3d believed_from_scene =
      options.rig ? believedFromScene(believed, rig.truth()) : Eigen::Isometry3d::Identity();
  namespace fs = std::filesystem;
  if (!options.out_dir.empty()) {
    fs::create_directories(fs::path(options.out_dir) / "projector");
    if (options.observer) fs::create_directories(fs::path(options.out_dir) / "observer");
  }

  MotorTrack motors;
  LoopStats stats;
  double eye_sq = 0.0;
  int eye_n = 0;

  // One frame of the sensors: the platform command of the run's sweep, the motor readings around
  // the front frame, both cameras.
  struct Sensed {
    std::vector<MotorReading> readings;
    std::optional<RgbdFrame> front, rear;
    double ms = 0.0;
  };
  auto sense = [&](int i) {
    const auto t0 = WallClock::now();
    Sensed s;
    if (options.pan_sweep_deg > 0.0) {
      const double phase = options.frames > 1 ? static_cast<double>(i) / (options.frames - 1) : 0;
      const double pan = (phase - 0.5) * options.pan_sweep_deg * M_PI / 180.0;
      rig.motors().command(pan, rig.motors().read().tilt);
    }
    s.readings.push_back(rig.motors().read());
    s.front = rig.front().grab();
    s.readings.push_back(rig.motors().read());
    s.rear = rig.rear().grab();
    if (!s.front || !s.rear) throw DeviceError("virtual rig: a camera returned no frame");
    s.ms = msSince(t0);
    return s;
  };
  // The sensors run beside the pipeline, as a rig's cameras do: the next frame is simulated while
  // this one is processed. The virtual rig serialises its ports; its depth cameras do not see the
  // projector, so the order of a show and the next grab changes no depth frame. With the
  // observer on, the loop is sequential: the observer's view must show this frame's projection.
  const bool overlap = !options.observer;
  std::future<Sensed> next;
  const auto run_start = WallClock::now();
  Sensed current = sense(0);
  for (int i = 0; i < options.frames; ++i) {
    const auto t0 = WallClock::now();
    if (i > 0) current = overlap ? next.get() : sense(i);
    for (const MotorReading& r : current.readings) motors.push(r);
    if (overlap && i + 1 < options.frames) next = std::async(std::launch::async, sense, i + 1);
    const RgbdFrame* front = &*current.front;
    const RgbdFrame* rear = &*current.rear;

    const FrameOutput out = pipeline.process(*front, motors, rear, front->depth_time);
    rig.projector().show(out.projector_image, rig.now());
    stats.add(current.ms, out, &report);

    // The tracked eye against the nearest person's true eye at the frame's time.
    if (out.viewer.live && !rig.scene().people.empty()) {
      double best = std::numeric_limits<double>::infinity();
      for (const Person& p : rig.scene().people)
        best = std::min(best,
                        (believed_from_scene *
                             personEyePosition(p, toSeconds(rear->depth_time), rig.truth().world_up,
                                               rig.truth().world_from_rear.translation()) -
                         out.viewer.eye)
                            .norm());
      eye_sq += best * best;
      ++eye_n;
    }

    cv::Mat view;
    if (options.observer) {
      const auto t_obs = WallClock::now();
      view = rig.renderObserver();
      stats.observer.push_back(msSince(t_obs));
    }
    if (!options.out_dir.empty() && i % options.save_every == 0) {
      const std::string p = (fs::path(options.out_dir) / "projector" / frameName(i)).string();
      if (!cv::imwrite(p, out.projector_image)) throw FileError(p, "", "could not be written");
      report.saved.push_back(p);
      if (!view.empty()) {
        const std::string o = (fs::path(options.out_dir) / "observer" / frameName(i)).string();
        if (!cv::imwrite(o, view)) throw FileError(o, "", "could not be written");
        report.saved.push_back(o);
      }
    }
    stats.total.push_back(msSince(t0));
    ++report.frames;
    if (options.on_frame && !options.on_frame(i, out, view.empty() ? nullptr : &view)) break;
  }
  stats.summarize(msSince(run_start) / 1000.0, rig.scene().front_sensor.rate_hz, true, &report);
  report.eye_rms_m = eye_n > 0 ? std::sqrt(eye_sq / eye_n) : std::nan("");
  return report;
}

}  // namespace air::sim
