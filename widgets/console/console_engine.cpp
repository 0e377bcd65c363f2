#include "console/console_engine.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "calibration/graycode_decoder.hpp"
#include "calibration/graycode_result.hpp"
#include "calibration/rig_comparison.hpp"
#include "content/make_content.hpp"
#include "content_files/content_loader.hpp"
#include "geometry/errors.hpp"
#include "live/frame_pipeline.hpp"
#include "ports/device_ports.hpp"
#include "projection/cpu_correction_renderer.hpp"
#include "rig/motor_track.hpp"
#include "sim/scene.hpp"
#include "sim/sim_calibration.hpp"
#include "sim/virtual_rig.hpp"

namespace air::console {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = M_PI / 180.0;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The rear depth as grey (near bright), people tinted green, heads boxed, the primary eye marked.
cv::Mat rearView(const RgbdFrame& rear, const tracking::HeadTracker& tracker,
                 const RigCalibration& rig) {
  if (rear.depth.empty()) return {};
  cv::Mat grey;
  rear.depth.convertTo(grey, CV_8U, -255.0 / 5.0, 255.0);  // 0 m white .. 5 m black
  grey.setTo(0, rear.depth <= 0.0);
  cv::Mat view;
  cv::cvtColor(grey, view, cv::COLOR_GRAY2BGR);
  const cv::Mat& people = tracker.peopleMask();
  if (!people.empty() && people.size() == view.size()) {
    cv::Mat tinted = view.clone();
    tinted.setTo(cv::Scalar(60, 200, 60), people);
    cv::addWeighted(view, 0.45, tinted, 0.55, 0.0, view);
  }
  for (const tracking::HeadMeasurement& m : tracker.last().measurements)
    cv::rectangle(view, m.head_bbox, cv::Scalar(0, 230, 255), 2);
  const tracking::ViewerState& v = tracker.last().viewer;
  if (v.valid) {
    const Eigen::Vector3d p = rig.world_from_rear.inverse() * v.eye;
    if (p.z() > 0.1) {
      const Eigen::Vector2d px = rig.rear.depth.project(p);
      const cv::Point c(static_cast<int>(px.x()), static_cast<int>(px.y()));
      cv::drawMarker(view, c, v.live ? cv::Scalar(40, 40, 255) : cv::Scalar(160, 160, 160),
                     cv::MARKER_CROSS, 18, 2);
    }
  }
  return view;
}

/// A Gray-code pose as decoded: each camera pixel coloured by the projector pixel it saw (hue:
/// the column, brightness: the row) over the board's grey image; shadow and undecoded pixels grey.
cv::Mat decodedView(const GrayCodePose& pose, cv::Size projector) {
  const GrayCodeLayout layout = GrayCodeLayout::of(projector);
  if (static_cast<int>(pose.images.size()) != layout.total_images) return {};
  // Decoded at 640 px wide (nearest-neighbour keeps every bit's value).
  const double s = 640.0 / pose.images.front().cols;
  std::vector<cv::Mat> small(pose.images.size());
  for (size_t i = 0; i < small.size(); ++i)
    cv::resize(pose.images[i], small[i], cv::Size(), s, s, cv::INTER_NEAREST);
  const cv::Mat decoded = GrayCodeDecoder(projector).decodePixels(small);
  cv::Mat hsv(decoded.size(), CV_8UC3);
  const cv::Mat& white = small[static_cast<size_t>(layout.white_index)];
  for (int y = 0; y < decoded.rows; ++y)
    for (int x = 0; x < decoded.cols; ++x) {
      const cv::Vec2i& p = decoded.at<cv::Vec2i>(y, x);
      const auto g = white.at<std::uint8_t>(y, x);
      if (p[0] < 0) {
        hsv.at<cv::Vec3b>(y, x) = {0, 0, static_cast<std::uint8_t>(g / 2)};
      } else {
        hsv.at<cv::Vec3b>(y, x) = {static_cast<std::uint8_t>(170 * p[0] / projector.width), 255,
                                   static_cast<std::uint8_t>(110 + 145 * p[1] / projector.height)};
      }
    }
  cv::Mat view;
  cv::cvtColor(hsv, view, cv::COLOR_HSV2BGR);
  cv::putText(view, pose.name + ": decoded projector column (hue) and row (brightness)",
              cv::Point(6, view.rows - 8), cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return view;
}

cv::Mat wizardCameraView(const RgbdFrame& front, const CaptureVerdict* verdict) {
  if (front.color.empty()) return {};
  // 640 px wide: the size the side view shows it at, so the marks stay crisp.
  const double s = 640.0 / front.color.cols;
  cv::Mat view;
  cv::resize(front.color, view, cv::Size(), s, s, cv::INTER_AREA);
  if (verdict != nullptr) {
    const cv::Scalar c = verdict->accepted ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255);
    std::vector<cv::Point> pts;
    for (const cv::Point2f& p : verdict->overlay)
      pts.emplace_back(static_cast<int>(static_cast<double>(p.x) * s),
                       static_cast<int>(static_cast<double>(p.y) * s));
    if (pts.size() >= 3) {
      std::vector<cv::Point> hull;
      cv::convexHull(pts, hull);
      cv::polylines(view, hull, true, c, 2);
    }
    for (const cv::Point& p : pts) cv::circle(view, p, 3, c, 1);
    const std::string banner = (verdict->accepted ? "ACCEPTED: " : "REFUSED: ") + verdict->reason;
    cv::rectangle(view, cv::Rect(0, view.rows - 22, view.cols, 22), cv::Scalar(0, 0, 0), -1);
    cv::putText(view, banner.substr(0, 90), cv::Point(6, view.rows - 7), cv::FONT_HERSHEY_SIMPLEX,
                0.42, c, 1, cv::LINE_AA);
  }
  return view;
}

}  // namespace

struct ConsoleEngine::Impl {
  ConsoleOptions options;
  Clock::time_point started = Clock::now();

  // The live loop.
  std::unique_ptr<sim::VirtualRig> rig;
  RigCalibration believed;
  std::unique_ptr<FramePipeline> pipeline;
  FramePipelineOptions base_options;
  MotorTrack motors;
  ContentAssets assets;  ///< the layout unplaced
  ContentScene layout;
  std::uint64_t frames = 0;
  std::deque<Clock::time_point> frame_times;
  int dropped = 0;
  cv::Mat last_color;
  std::shared_ptr<const ContentScene> content;
  std::uint64_t content_version = 0;
  ContentKind content_kind = ContentKind::Checker;
  Eigen::Vector3d content_eye = Eigen::Vector3d::Constant(1e9);

  // What the operator asked (guarded by `control`).
  mutable std::mutex control;
  ConsoleSettings settings, applied;
  LayoutPlacement placement;
  std::optional<ContentScene> next_layout;
  std::optional<PanoramaContent> next_panorama;
  bool placement_changed = true;
  enum class Command {
    StartAuto,
    StartManual,
    StartGrayCode,
    Stop,
    Auto,
    Manual,
    Capture,
    Accept,
    Redo
  };
  std::deque<Command> commands;
  /// Queues a wizard command for the next frame.
  void post(Command c) {
    std::lock_guard<std::mutex> lock(control);
    commands.push_back(c);
  }

  // The wizard.
  std::unique_ptr<sim::VirtualRig> cal_rig;
  std::unique_ptr<sim::SimCalibrationSession> session;
  bool automatic = false;
  std::optional<CaptureVerdict> last_verdict;
  bool graycode = false;
  cv::Mat graycode_view;  ///< the last accepted pose as decoded

  /// Where the Gray-code wizard saves: beside the rig file, "<name>.graycode.yaml".
  std::string graycodeOut() const {
    std::filesystem::path p(options.wizard_out);
    return (p.parent_path() / (p.stem().string() + ".graycode.yaml")).string();
  }
  std::string saved_to, errors_vs_truth;

  // Output.
  mutable std::mutex slot;
  mutable std::condition_variable fresh;
  std::shared_ptr<const ConsoleFrame> latest;
  mutable std::mutex log_mutex;
  std::deque<ConsoleMessage> log;
  int repeats = 0;  ///< of the last message, not logged again

  std::thread thread;
  std::atomic<bool> running{false};

  void addLog(const std::string& text, bool error) {
    int repeated = 0;
    {
      // An error that repeats every frame (a camera gone) is logged once, then once more with
      // its count when something else happens.
      std::lock_guard<std::mutex> lock(log_mutex);
      if (!log.empty() && log.back().text == text && log.back().error == error) {
        ++repeats;
        return;
      }
      repeated = repeats;
      repeats = 0;
    }
    if (repeated > 0)
      addLog("(the message before repeated " + std::to_string(repeated) + " more times)", false);
    ConsoleMessage m;
    m.seconds = std::chrono::duration<double>(Clock::now() - started).count();
    m.error = error;
    m.text = text;
    {
      std::lock_guard<std::mutex> lock(log_mutex);
      log.push_back(m);
      while (log.size() > 200) log.pop_front();
    }
    if (!options.log_file.empty()) {
      std::ofstream f(options.log_file, std::ios::app);
      f << fixedDigits(m.seconds, 2) << (error ? " ERROR " : " ") << text << "\n";
    }
  }

  void applyControls() {
    ConsoleSettings s;
    LayoutPlacement p;
    bool moved = false;
    std::deque<Command> cmds;
    {
      std::lock_guard<std::mutex> lock(control);
      s = settings;
      p = placement;
      moved = placement_changed;
      placement_changed = false;
      cmds.swap(commands);
      if (next_layout) {
        layout = std::move(*next_layout);
        next_layout.reset();
      }
      if (next_panorama) {
        assets.panorama = std::move(next_panorama);
        next_panorama.reset();
      }
    }
    if (frames == 0 || s.surfaceDiffers(applied) || s.app != applied.app ||
        s.eye_below_top_m != applied.eye_below_top_m || s.eye_forward_m != applied.eye_forward_m ||
        s.latency_ms != applied.latency_ms || s.panorama_yaw_deg != applied.panorama_yaw_deg ||
        s.panorama_pitch_deg != applied.panorama_pitch_deg) {
      pipeline->setOptions(applySettings(s, base_options), frames == 0 || s.surfaceDiffers(applied),
                           false);
      content_eye = Eigen::Vector3d::Constant(1e9);
      if (s.app != applied.app) addLog(std::string("application: ") + toString(s.app), false);
    }
    if (frames == 0 || s.pan_deg != applied.pan_deg || s.tilt_deg != applied.tilt_deg)
      rig->motors().command(s.pan_deg * kDeg, s.tilt_deg * kDeg);
    applied = s;
    if (moved) {
      ContentAssets a = assets;
      a.layout = placeScene(layout, p);
      pipeline->setAssets(std::move(a));
      content_eye = Eigen::Vector3d::Constant(1e9);
    }
    for (const Command c : cmds) wizardCommand(c);
  }

  void wizardCommand(Command c) {
    try {
      switch (c) {
        case Command::StartAuto:
        case Command::StartManual:
        case Command::StartGrayCode: {
          cal_rig = std::make_unique<sim::VirtualRig>(sim::loadScene(options.calibration_scene),
                                                      options.seed);
          sim::SimCalibrationOptions so = sim::defaultSimCalibrationOptions();
          graycode = c == Command::StartGrayCode;
          graycode_view.release();
          if (graycode) {
            so.graycode_only = true;
            const cv::Size projector = cal_rig->projector().resolution();
            so.on_graycode_pose = [this, projector](const GrayCodePose& pose) {
              graycode_view = decodedView(pose, projector);
            };
          }
          session = std::make_unique<sim::SimCalibrationSession>(*cal_rig, so);
          automatic = c != Command::StartManual;
          last_verdict.reset();
          saved_to.clear();
          errors_vs_truth.clear();
          addLog(std::string("calibration wizard started on the virtual rig (scene ") +
                     cal_rig->scene().name + (automatic ? ", hands-free)" : ")"),
                 false);
          break;
        }
        case Command::Stop:
          if (session) addLog("calibration wizard closed", false);
          session.reset();
          cal_rig.reset();
          break;
        case Command::Auto:
        case Command::Manual:
          automatic = c == Command::Auto;
          break;
        case Command::Capture:
          if (!session) throw InvalidInput("capture: the wizard is not running (press W)");
          if (session->finished() || session->solved())
            throw InvalidInput("capture: the step is solved; accept (A) or redo (R) it");
          captureOnce();
          break;
        case Command::Accept:
          if (!session || !session->solved())
            throw InvalidInput("accept: no solved step waits for it");
          acceptStep();
          break;
        case Command::Redo:
          if (!session) throw InvalidInput("redo: the wizard is not running");
          session->redo();
          last_verdict.reset();
          addLog("redo: " + session->wizard().current().title() + " starts again", false);
          break;
      }
    } catch (const std::exception& e) {
      addLog(e.what(), true);
    }
  }

  void captureOnce() {
    const CaptureVerdict v = session->capture();
    const WizardStep& step = session->wizard().current();
    addLog(step.title() + ": capture " + std::to_string(session->attempts()) + " " +
               (v.accepted ? "accepted" : "refused") + ": " + v.reason,
           false);
    last_verdict = v;
    if (step.readyToSolve()) {
      try {
        const StepReport& r = session->solve();
        addLog(step.title() + " solved: " + r.verdict, false);
      } catch (const std::exception& e) {
        addLog(step.title() + " refused: " + e.what() + " (redo the step: R)", true);
        automatic = false;
      }
    }
  }

  void acceptStep() {
    const std::string title = session->wizard().current().title();
    session->accept();
    addLog(title + " accepted", false);
    last_verdict.reset();
    if (session->finished() && graycode) {
      const GrayCodeCalibration& g = session->graycodeStep()->result();
      const std::string out = graycodeOut();
      saveGrayCodeCalibration(out, g);
      saved_to = out;
      CameraProjectorPair est;
      est.camera = g.camera;
      est.projector = g.projector;
      est.camera_from_projector = g.camera_from_projector;
      const CameraProjectorErrors e =
          compareCameraProjector(est, sim::trueFrontColorAndProjector(cal_rig->truth()));
      errors_vs_truth = "against the true rig: projector fx " + fixedDigits(e.projector_fx_pct, 3) +
                        " %, fy " + fixedDigits(e.projector_fy_pct, 3) + " %, cx " +
                        fixedDigits(e.projector_cx_px, 2) + " px, cy " +
                        fixedDigits(e.projector_cy_px, 2) + " px, rotation " +
                        fixedDigits(e.projector_rotation_deg, 3) + " deg, translation " +
                        fixedDigits(e.projector_translation_mm, 2) + " mm";
      addLog("Gray-code projector calibration saved to " + out + "; " + errors_vs_truth, false);
    } else if (session->finished()) {
      const sim::SimCalibrationResult r = session->result();
      r.rig.save(options.wizard_out);  // keeps an existing file as .bak
      saved_to = options.wizard_out;
      const RigErrors& e = r.errors;
      errors_vs_truth = "against the true rig: pan axis " + fixedDigits(e.pan_direction_deg, 3) +
                        " deg / " + fixedDigits(e.pan_point_mm, 2) + " mm, tilt axis " +
                        fixedDigits(e.tilt_direction_deg, 3) + " deg / " +
                        fixedDigits(e.tilt_point_mm, 2) + " mm, rear " +
                        fixedDigits(e.rear_rotation_deg, 3) + " deg, projector fx " +
                        fixedDigits(e.projector_fx_pct, 3) + " %, end to end " +
                        fixedDigits(e.end_to_end_max_px, 2) + " px max";
      addLog("calibration saved to " + saved_to + "; " + errors_vs_truth, false);
    }
  }

  void wizardFrame(ConsoleFrame* f) {
    const auto t0 = Clock::now();
    if (!session->finished()) {
      if (automatic) {
        try {
          if (session->solved())
            acceptStep();
          else
            captureOnce();
        } catch (const std::exception& e) {
          // Out of attempts, a camera gone, rig.yaml not writable: stop and let the operator
          // redo (R) or close (X) the wizard.
          automatic = false;
          addLog(std::string(e.what()) + " (hands-free stopped: redo the step with R)", true);
        }
      }
    }
    WizardView& w = f->wizard;
    w.active = true;
    w.automatic = automatic;
    w.finished = session->finished();
    w.solved = session->solved();
    const CalibrationWizard& wiz = session->wizard();
    w.step = static_cast<int>(wiz.stepIndex());
    for (size_t i = 0; i < wiz.stepCount(); ++i)
      w.steps.push_back({wiz.steps()[i]->title(), i < wiz.stepIndex()    ? "done"
                                                  : i == wiz.stepIndex() ? "now"
                                                                         : "to do"});
    if (!w.finished) {
      const WizardStep& step = session->wizard().current();
      w.title = step.title();
      w.instructions = step.instructions();
      const StepProgress p = step.progress();
      w.accepted = p.accepted;
      w.needed = p.needed;
      w.rejected = p.rejected;
    } else {
      w.title = "done";
      w.instructions = "Calibration finished and saved to " + saved_to + ".";
    }
    if (last_verdict) {
      w.last_accepted = last_verdict->accepted;
      w.last_verdict =
          std::string(last_verdict->accepted ? "accepted: " : "refused: ") + last_verdict->reason;
    }
    const StepReport* report = session->solved()        ? &session->pendingReport()
                               : !wiz.reports().empty() ? &wiz.reports().back()
                                                        : nullptr;
    if (report != nullptr) {
      w.report_step = report->step;
      w.report_verdict = report->step + ": " + report->verdict;
      w.report_figures = report->figures;
      w.per_capture_px = report->per_capture_px;
    }
    w.saved_to = saved_to;
    w.errors_vs_truth = errors_vs_truth;
    const RgbdFrame& front = session->lastFront();
    // The camera the step looks through: the rear one for its own intrinsics and depth steps.
    const RgbdFrame& seen = session->lastSeen();
    w.camera = graycode ? graycode_view.clone()
                        : wizardCameraView(seen, last_verdict ? &*last_verdict : nullptr);
    w.graycode = graycode;
    const MotorReading m = cal_rig->motors().read();
    f->angles = {m.pan, m.tilt};
    f->stage_ms = {{"wizard action", msSince(t0)}};
    const RigCalibration& known = wiz.rig();
    f->lines = rigLines(known, f->angles);
    f->cloud =
        worldCloud(front.depth, front.color, known.front, known.worldFromFront(m.pan, m.tilt),
                   known.world_up, options.cloud_stride);
    f->projector_image = cal_rig->projectedImage().clone();
    f->device_state = "virtual rig: " + cal_rig->scene().name + " (calibration wizard)";
    f->calibration_state = known.source;
    f->status = w.finished ? "calibration saved to " + saved_to
                           : "calibrating: " + w.title + " " + std::to_string(w.accepted) + "/" +
                                 std::to_string(w.needed);
  }

  void liveFrame(ConsoleFrame* f) {
    const auto t0 = Clock::now();
    const bool colour =
        options.color_every > 0 && frames % static_cast<std::uint64_t>(options.color_every) == 0;
    rig->setColorEnabled(colour, false);
    motors.push(rig->motors().read());
    std::optional<RgbdFrame> front = rig->front().grab();
    motors.push(rig->motors().read());
    std::optional<RgbdFrame> rear = rig->rear().grab();
    if (!front || !rear) throw DeviceError("virtual rig: a camera returned no frame");
    const double sensors_ms = msSince(t0);
    if (!front->color.empty()) last_color = front->color;
    const FrameOutput out = pipeline->process(*front, motors, &*rear, front->depth_time);
    rig->projector().show(out.projector_image, rig->now());
    const auto t1 = Clock::now();

    f->angles = out.angles;
    f->lines = rigLines(believed, out.angles);
    const Eigen::Isometry3d world_from_front =
        out.surface.ok() ? out.surface.world_from_front
                         : believed.worldFromFront(out.angles.pan, out.angles.tilt);
    f->cloud = worldCloud(front->depth, last_color, believed.front, world_from_front,
                          believed.world_up, options.cloud_stride);
    addUserFrustum(&f->lines, out.eye, out.screen.lower_left, out.screen.lower_right,
                   out.screen.upper_left);
    addFootprint(&f->lines, &f->cloud, believed.projector, out.world_from_projector,
                 out.projector_image);
    f->eye = out.eye;
    const tracking::HeadTracker& tracker = pipeline->tracker();
    for (const tracking::HeadTrack& t : tracker.last().tracks)
      if (t.id == tracker.last().primary_id) {
        f->head_valid = true;
        f->head_radius = t.head_radius > 0.02 ? t.head_radius : 0.1;
        f->head = t.eye + believed.world_up * (applied.eye_below_top_m - f->head_radius);
      }
    f->rear_view = rearView(*rear, tracker, believed);
    f->projector_image = out.projector_image;
    f->status = out.status;
    // The content in world, rebuilt when it changes (the checker follows the screen, the
    // panorama the eye).
    const ContentKind kind = pipeline->options().content;
    const bool follows = kind != ContentKind::Pipes;
    if (kind != content_kind || (out.eye - content_eye).norm() > (follows ? 0.02 : 1e8) ||
        !content) {
      ContentOptions co = pipeline->options().content_options;
      co.panorama.radius_m = 0.35;  // a small globe round the eye: at 10 m it would wrap the view
      co.panorama.longitude_segments = 48;
      co.panorama.latitude_segments = 24;
      content = std::make_shared<const ContentScene>(
          makeContent(kind, pipeline->assets(), co, out.eye, out.screen));
      content_kind = kind;
      content_eye = out.eye;
      ++content_version;
    }
    f->content = content;
    f->content_version = content_version;
    f->content_inside = kind == ContentKind::Panorama;
    f->stage_ms = {{"sensors", sensors_ms},
                   {"surface", out.timings.surface_ms},
                   {"head", out.timings.head_ms},
                   {"content", out.timings.content_ms},
                   {"correction", out.timings.correction_ms},
                   {"views", msSince(t1)},
                   {"total", msSince(t0)}};
    const double period_ms = 1000.0 / std::max(1.0, rig->scene().front_sensor.rate_hz);
    dropped += std::max(0, static_cast<int>(msSince(t0) / period_ms));
    f->dropped_frames = dropped;
    f->device_state = "virtual rig: " + rig->scene().name;
    f->calibration_state = believed.source;
  }

  void frame() {
    applyControls();
    auto f = std::make_shared<ConsoleFrame>();
    try {
      if (session)
        wizardFrame(f.get());
      else
        liveFrame(f.get());
    } catch (const std::exception& e) {
      addLog(e.what(), true);
      f->status = e.what();
    }
    const auto now = Clock::now();
    frame_times.push_back(now);
    while (frame_times.size() > 2 && now - frame_times.front() > std::chrono::seconds(1))
      frame_times.pop_front();
    if (frame_times.size() >= 2)
      f->loop_fps = static_cast<double>(frame_times.size() - 1) /
                    std::chrono::duration<double>(frame_times.back() - frame_times.front()).count();
    if (!f->projector_image.empty()) {
      const double s = std::min(1.0, 480.0 / f->projector_image.cols);
      cv::resize(f->projector_image, f->preview, cv::Size(), s, s, cv::INTER_AREA);
    }
    {
      std::lock_guard<std::mutex> lock(slot);
      f->index = ++frames;
      latest = std::move(f);
    }
    fresh.notify_all();
  }
};

ConsoleEngine::ConsoleEngine(const ConsoleOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  if (const std::string why = options.settings.invalidReason(); !why.empty())
    throw InvalidInput("console settings." + why);
  m.rig = std::make_unique<sim::VirtualRig>(sim::loadScene(options.scene), options.seed);
  m.believed = options.rig_path.empty() ? m.rig->truth() : RigCalibration::load(options.rig_path);
  if (options.rig_path.empty()) m.believed.source = "the scene's true rig (" + options.scene + ")";
  m.base_options = FramePipelineOptions();
  m.assets = loadContentAssets(ContentKind::Pipes, options.layout_file, sim::resourceDir());
  m.assets.panorama =
      loadContentAssets(ContentKind::Panorama, options.panorama_file, sim::resourceDir()).panorama;
  m.layout = m.assets.layout;
  m.placement.pivot = sceneCentre(m.layout);
  if (!options.placement_file.empty()) m.placement = loadLayoutPlacement(options.placement_file);
  m.settings = options.settings;
  m.pipeline =
      std::make_unique<FramePipeline>(m.believed, applySettings(m.settings, m.base_options),
                                      std::make_unique<CpuCorrectionRenderer>(), m.assets);
  m.addLog(
      "console on the virtual rig, scene " + m.rig->scene().name + "; rig: " + m.believed.source,
      false);
}

ConsoleEngine::~ConsoleEngine() {
  stop();
}

void ConsoleEngine::start() {
  if (impl_->running.exchange(true)) return;
  impl_->thread = std::thread([this] {
    // The frame loop yields to the window: on a machine without a GPU the window's software GL
    // and the loop share the cores, and the operator's view must stay fluid. (Linux: nice is
    // per thread and inherited by the threads the pipeline starts.)
    if (impl_->options.loop_nice > 0)
      setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), impl_->options.loop_nice);
    while (impl_->running.load()) impl_->frame();
  });
}

void ConsoleEngine::stop() {
  impl_->running.store(false);
  if (impl_->thread.joinable()) impl_->thread.join();
}

void ConsoleEngine::stepOnce() {
  if (impl_->running.load()) throw InvalidInput("console: stepOnce while the loop runs");
  impl_->frame();
}

std::shared_ptr<const ConsoleFrame> ConsoleEngine::latest() const {
  std::lock_guard<std::mutex> lock(impl_->slot);
  return impl_->latest;
}

bool ConsoleEngine::waitForFrame(std::uint64_t index, double timeout_s) const {
  std::unique_lock<std::mutex> lock(impl_->slot);
  return impl_->fresh.wait_for(lock, std::chrono::duration<double>(timeout_s),
                               [&] { return impl_->latest && impl_->latest->index >= index; });
}

ConsoleSettings ConsoleEngine::settings() const {
  std::lock_guard<std::mutex> lock(impl_->control);
  return impl_->settings;
}

void ConsoleEngine::setSettings(const ConsoleSettings& s) {
  if (const std::string why = s.invalidReason(); !why.empty())
    throw InvalidInput("console settings." + why);
  std::lock_guard<std::mutex> lock(impl_->control);
  impl_->settings = s;
}

LayoutPlacement ConsoleEngine::placement() const {
  std::lock_guard<std::mutex> lock(impl_->control);
  return impl_->placement;
}

void ConsoleEngine::setPlacement(const LayoutPlacement& p) {
  if (const std::string why = p.invalidReason(); !why.empty())
    throw InvalidInput("pipe placement." + why);
  std::lock_guard<std::mutex> lock(impl_->control);
  impl_->placement = p;
  impl_->placement_changed = true;
}

ContentScene ConsoleEngine::layout() const {
  std::lock_guard<std::mutex> lock(impl_->control);
  return impl_->layout;
}

void ConsoleEngine::loadLayout(const std::string& path) {
  ContentScene scene = loadContentAssets(ContentKind::Pipes, path, sim::resourceDir()).layout;
  LayoutPlacement p;
  p.pivot = sceneCentre(scene);
  {
    std::lock_guard<std::mutex> lock(impl_->control);
    impl_->next_layout = std::move(scene);
    impl_->placement = p;
    impl_->placement_changed = true;
  }
  log("pipe layout loaded from " + path);
}

void ConsoleEngine::loadPanorama(const std::string& path) {
  ContentAssets a = loadContentAssets(ContentKind::Panorama, path, sim::resourceDir());
  {
    std::lock_guard<std::mutex> lock(impl_->control);
    impl_->next_panorama = std::move(a.panorama);
    impl_->placement_changed = true;  // the assets are handed over with the placement
  }
  log("panorama loaded from " + path);
}

LayoutPlacement ConsoleEngine::snapLayout(PlaneKind kind) {
  const auto f = latest();
  if (!f || f->cloud.points.empty())
    throw InvalidInput(std::string("snap to ") + toString(kind) + ": no live cloud yet");
  const PlaneFit plane =
      findPlane(f->cloud.points, kind, impl_->believed.world_up,
                impl_->believed.worldFromFront(f->angles.pan, f->angles.tilt).translation());
  LayoutPlacement p = snapToPlane(layout(), placement(), plane, 0.0);
  setPlacement(p);
  log(std::string("pipes snapped to the ") + toString(kind) + " (" + std::to_string(plane.inliers) +
      " of " + std::to_string(plane.points) + " points on it)");
  return p;
}

void ConsoleEngine::startWizard(bool automatic) {
  impl_->post(automatic ? Impl::Command::StartAuto : Impl::Command::StartManual);
}
void ConsoleEngine::startGrayCodeWizard() {
  impl_->post(Impl::Command::StartGrayCode);
}
void ConsoleEngine::stopWizard() {
  impl_->post(Impl::Command::Stop);
}
void ConsoleEngine::setWizardAutomatic(bool automatic) {
  impl_->post(automatic ? Impl::Command::Auto : Impl::Command::Manual);
}
void ConsoleEngine::wizardCapture() {
  impl_->post(Impl::Command::Capture);
}
void ConsoleEngine::wizardAccept() {
  impl_->post(Impl::Command::Accept);
}
void ConsoleEngine::wizardRedo() {
  impl_->post(Impl::Command::Redo);
}
bool ConsoleEngine::wizardActive() const {
  const auto f = latest();
  return f && f->wizard.active;
}

void ConsoleEngine::log(const std::string& text, bool error) {
  impl_->addLog(text, error);
}

std::vector<ConsoleMessage> ConsoleEngine::messages() const {
  std::lock_guard<std::mutex> lock(impl_->log_mutex);
  return {impl_->log.begin(), impl_->log.end()};
}

}  // namespace air::console
