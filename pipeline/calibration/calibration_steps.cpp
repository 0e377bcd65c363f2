#include "calibration/calibration_steps.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/board_geometry.hpp"
#include "calibration/motor_axis_calibration.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace {

__attribute__((format(printf, 1, 2))) std::string fmt(const char* f, ...) {
  char buf[320];
  va_list args;
  va_start(args, f);
  std::vsnprintf(buf, sizeof(buf), f, args);
  va_end(args);
  return buf;
}

std::string angles(const PanTilt& a) {
  return fmt("pan %.1f deg, tilt %.1f deg", radToDeg(a.pan), radToDeg(a.tilt));
}

// Board detection with the capture checks shared by every step.
bool detectChecked(const cv::Mat& color, const BoardSpec& board, const CaptureQuality& q,
                   const char* camera, BoardDetection* d, CaptureVerdict* v) {
  if (color.empty()) {
    v->reason = std::string("no ") + camera + " color image";
    return false;
  }
  *d = detectBoard(color, board);
  if (!d->found) {
    v->reason = std::string("board not found in the ") + camera + " image: " + d->reason;
    return false;
  }
  v->overlay = d->corners;
  if (d->sharpness < q.min_sharpness) {
    v->reason = fmt("too blurred: sharpness %.0f, at least %.0f needed (hold still, focus)",
                    d->sharpness, q.min_sharpness);
    return false;
  }
  if (d->coverage < q.min_coverage) {
    v->reason =
        fmt("too little image coverage: the board fills %.1f%% of the image, at least "
            "%.1f%% needed (bring it closer)",
            100.0 * d->coverage, 100.0 * q.min_coverage);
    return false;
  }
  return true;
}

bool atPose(const MotorReading& m, const PanTilt& want, CaptureVerdict* v) {
  if (m.moving) {
    v->reason = "the platform is still moving: wait until it settles";
    return false;
  }
  if (std::abs(m.pan - want.pan) > 1e-4 || std::abs(m.tilt - want.tilt) > 1e-4) {
    v->reason = "the platform is not at the requested pose (" + angles(want) + "; it reads " +
                angles({m.pan, m.tilt}) + ")";
    return false;
  }
  return true;
}

// Why a new view of the board is too close to one of `earlier` (each view's corners, as `corners`
// lists them), or empty when it is new enough under `q`.
std::string tooCloseToEarlier(const std::vector<cv::Point3f>& object,
                              const std::vector<const std::vector<cv::Point2f>*>& earlier,
                              const std::vector<cv::Point2f>& corners, cv::Size image,
                              const CaptureQuality& q) {
  for (size_t k = 0; k < earlier.size(); ++k) {
    if (earlier[k]->size() != corners.size()) continue;
    if (!poseChange(object, *earlier[k], corners, image).distinct(q))
      return "pose too close to capture " + std::to_string(k + 1) +
             ": move or tilt the board further";
  }
  return {};
}

// ------------------------------------------------------------------ intrinsics

class IntrinsicsStep final : public WizardStep {
 public:
  IntrinsicsStep(WhichCamera cam, const BoardSpec& board, int needed, const CaptureQuality& q)
      : cam_(cam), board_(board), needed_(needed), q_(q) {}

  std::string id() const override {
    return cam_ == WhichCamera::FrontColor ? "front_intrinsics" : "rear_intrinsics";
  }
  std::string title() const override {
    return cam_ == WhichCamera::FrontColor ? "Front color camera intrinsics"
                                           : "Rear color camera intrinsics";
  }
  std::string instructions() const override {
    return "Hold the " + std::to_string(board_.cols) + "x" + std::to_string(board_.rows) +
           " board in view of the " + cameraName() + " camera at a new position and tilt (" +
           std::to_string(views_.size()) + " of " + std::to_string(needed_) +
           " captures): cover the corners of the image too";
  }
  CaptureVerdict capture(const CaptureInput& in) override {
    CaptureVerdict v;
    const RgbdFrame* f = cam_ == WhichCamera::FrontColor ? in.front : in.rear;
    if (!f) {
      v.reason = "no " + cameraName() + " frame";
      ++rejected_;
      return v;
    }
    BoardDetection d;
    if (!detectChecked(f->color, board_, q_, cameraName().c_str(), &d, &v)) {
      ++rejected_;
      return v;
    }
    const std::vector<cv::Point3f> object = board_.objectPoints();
    std::vector<const std::vector<cv::Point2f>*> earlier;
    for (const auto& view : views_) earlier.push_back(&view.image_points);
    v.reason = tooCloseToEarlier(object, earlier, d.corners, f->color.size(), q_);
    if (!v.reason.empty()) {
      ++rejected_;
      return v;
    }
    size_ = f->color.size();
    BoardView bv;
    bv.name = "capture " + std::to_string(views_.size() + 1);
    bv.image_points = d.corners;
    bv.object_points = board_.objectPoints();
    views_.push_back(bv);
    v.accepted = true;
    v.reason = "board found, " + std::to_string(d.corners.size()) + " corners";
    return v;
  }
  StepProgress progress() const override {
    return {static_cast<int>(views_.size()), needed_, rejected_};
  }
  StepReport solve(RigCalibration* rig) override {
    const IntrinsicsResult r = calibrateIntrinsics(views_, size_, {});
    PinholeCamera& target = cam_ == WhichCamera::FrontColor ? rig->front.color : rig->rear.color;
    target = r.camera;
    rig->residuals[id() + "_rms_px"] = r.rms;
    rig->residuals[id() + "_nominal_board_rms_px"] = r.rms_nominal;
    StepReport rep;
    rep.step = id();
    rep.passed = r.rms < 1.0;
    rep.verdict =
        title() + fmt(": reprojection RMS %.3f px over %zu views", r.rms, r.used.size()) +
        (r.board.empty() ? std::string()
                         : "; " + r.board.summary() + " (estimated with the lens)") +
        fmt("; %.3f px with the board taken as printed exactly (OpenCV's figure)", r.rms_nominal) +
        (r.rejected.empty() ? "" : fmt(", %zu rejected", r.rejected.size())) +
        (r.thin_prism ? "; lens: 12 coefficients (thin prism)"
                      : fmt("; lens: 5 coefficients (the thin-prism terms need %d views)",
                            IntrinsicsOptions{}.thin_prism_min_views));
    rep.figures = {
        {"fx (px)", r.camera.fx}, {"fy (px)", r.camera.fy},
        {"cx (px)", r.camera.cx}, {"cy (px)", r.camera.cy},
        {"RMS (px)", r.rms},      {"RMS, the board taken as printed exactly (px)", r.rms_nominal}};
    if (!r.board_shape.empty())
      rep.figures.emplace_back("board out of flat, max (mm)", r.board_flatness_max * 1e3);
    if (r.board.released())
      rep.figures.emplace_back("board print, RMS (mm)", 1e3 * r.board.printRms());
    for (size_t i = 0; i < r.used.size(); ++i)
      rep.per_capture_px.emplace_back(r.used[i], r.per_view_rms[i]);
    return rep;
  }
  void reset() override {
    views_.clear();
    rejected_ = 0;
  }

 private:
  std::string cameraName() const { return cam_ == WhichCamera::FrontColor ? "front" : "rear"; }
  WhichCamera cam_;
  BoardSpec board_;
  int needed_;
  CaptureQuality q_;
  std::vector<BoardView> views_;
  cv::Size size_;
  int rejected_ = 0;
};

// ------------------------------------------------------------------ depth and colour

class DepthColorStep final : public WizardStep {
 public:
  DepthColorStep(WhichCamera cam, const BoardSpec& board, int needed, const CaptureQuality& q,
                 const DepthColorOptions& options)
      : cam_(cam), board_(board), needed_(needed), q_(q), options_(options) {}

  std::string id() const override {
    return cam_ == WhichCamera::FrontColor ? "front_depth" : "rear_depth";
  }
  std::string title() const override {
    return cam_ == WhichCamera::FrontColor ? "Front depth camera and depth-to-colour"
                                           : "Rear depth camera and depth-to-colour";
  }
  std::string instructions() const override {
    return "Hold the " + std::to_string(board_.cols) + "x" + std::to_string(board_.rows) +
           " board flat and still 0.8-2.5 m from the " + cameraName() +
           " camera, near and far in turn over the distances you will project at (the depth "
           "correction is estimated only over the distances the board was held at), tilted a "
           "different way each time, where both its colour and depth images see it whole (" +
           std::to_string(views_.size()) + " of " + std::to_string(needed_) + " captures)";
  }
  CaptureVerdict capture(const CaptureInput& in) override {
    CaptureVerdict v;
    const RgbdFrame* f = cam_ == WhichCamera::FrontColor ? in.front : in.rear;
    if (!f) {
      v.reason = "no " + cameraName() + " frame";
      ++rejected_;
      return v;
    }
    if (f->depth.empty()) {
      v.reason = "no " + cameraName() + " depth image";
      ++rejected_;
      return v;
    }
    BoardDetection d;
    if (!detectChecked(f->color, board_, q_, cameraName().c_str(), &d, &v)) {
      ++rejected_;
      return v;
    }
    const std::vector<cv::Point3f> object = board_.objectPoints();
    std::vector<const std::vector<cv::Point2f>*> earlier;
    for (const auto& view : views_) earlier.push_back(&view.color_points);
    v.reason = tooCloseToEarlier(object, earlier, d.corners, f->color.size(), q_);
    if (!v.reason.empty()) {
      ++rejected_;
      return v;
    }
    DepthBoardView bv;
    bv.label = "capture " + std::to_string(views_.size() + 1);
    bv.object_points = object;
    bv.color_points = d.corners;
    bv.depth = f->depth.clone();
    // A time-of-flight camera's infrared image shows the board too: its corners there fix the
    // depth lens and color_from_depth whatever the depth reads (depth_color_calibration.hpp).
    bool in_ir = false;
    if (!f->ir.empty() && f->ir.size() == f->depth.size()) {
      const BoardDetection ir = detectBoard(f->ir, board_);
      in_ir = ir.found && ir.corners.size() == object.size();
      if (in_ir) bv.ir_points = ir.corners;
    }
    views_.push_back(std::move(bv));
    v.accepted = true;
    v.reason = in_ir ? "board found in colour and infrared, depth kept"
                     : "board found in colour, depth kept";
    return v;
  }
  StepProgress progress() const override {
    return {static_cast<int>(views_.size()), needed_, rejected_};
  }
  StepReport solve(RigCalibration* rig) override {
    RgbdIntrinsics& camera = cam_ == WhichCamera::FrontColor ? rig->front : rig->rear;
    // The board as the colour camera sees it in these views (its shape and print).
    std::vector<CameraBoardView> seen;
    for (const DepthBoardView& v : views_)
      seen.push_back({&camera.color, &v.color_points, &v.object_points});
    const BoardGeometry board = estimateBoardGeometry(seen, {});
    std::vector<DepthBoardView> views = views_;
    if (!board.empty())
      for (DepthBoardView& v : views) v.board_points = board.apply(v.object_points);
    const DepthColorResult r = calibrateDepthToColor(views, camera.color, camera, options_);
    const RgbdIntrinsics before = camera;
    camera.depth = r.depth;
    camera.color_from_depth = r.color_from_depth;
    camera.depth_correction = r.depth_correction;
    rig->residuals[id() + "_rms_mm"] = r.depth_rms_mm;
    StepReport rep;
    rep.step = id();
    // A board's depth scatters by the sensor's noise (1-2 mm at 1 m); a model that fits worse
    // than 5 mm RMS has not found the depth camera.
    rep.passed = r.depth_rms_mm < 5.0 && r.color_rms_px < 1.0;
    rep.verdict =
        title() +
        fmt(": depth on the boards' planes %.2f mm RMS (%.2f mm with the factory "
            "model), colour %.3f px, over %zu views and %d depth pixels; the "
            "board's dark squares read %.1f mm farther than its light ones",
            r.depth_rms_mm, r.start_depth_rms_mm, r.color_rms_px, r.used.size(), r.samples,
            r.dark_offset_mm) +
        (r.depth_offset_estimated
             ? fmt("; the board's corners in %d infrared images (%.2f px RMS) fix the "
                   "lens and color_from_depth; the depth read %.1f mm far on the light "
                   "squares (warm-up drift and their albedo: reported, not applied)",
                   r.ir_views, r.ir_rms_px, r.depth_offset_mm)
         : r.ir_views > 0 ? fmt("; the board's corners in %d infrared images (%.2f px RMS), too "
                                "few to estimate the depth's common offset",
                                r.ir_views, r.ir_rms_px)
                          : std::string("; no infrared image: the depth's common offset stays in "
                                        "the focal length and color_from_depth")) +
        (r.depth_correction.empty()
             ? "; " + r.correction_note
             : fmt("; a range bias of %.1f mm peak to peak over %.2f-%.2f m is corrected",
                   r.depth_correction.peakToPeakMm(), r.depth_correction.z_min,
                   r.depth_correction.z_max)) +
        "; " + board.summary();
    const Eigen::Isometry3d change = r.color_from_depth * before.color_from_depth.inverse();
    rep.figures = {
        {"depth fx (px)", r.depth.fx},
        {"depth fy (px)", r.depth.fy},
        {"depth cx (px)", r.depth.cx},
        {"depth cy (px)", r.depth.cy},
        {"depth k1", r.depth.dist.empty() ? 0.0 : r.depth.dist[0]},
        {"depth k2", r.depth.dist.size() > 1 ? r.depth.dist[1] : 0.0},
        {"depth plane RMS (mm)", r.depth_rms_mm},
        {"depth plane RMS, factory model (mm)", r.start_depth_rms_mm},
        {"dark squares' depth offset (mm)", r.dark_offset_mm},
        {"infrared views", static_cast<double>(r.ir_views)},
        {"infrared corner RMS (px)", r.ir_rms_px},
        {"depth offset on the light squares (mm)", r.depth_offset_mm},
        {"depth correction, peak to peak (mm)", r.depth_correction.peakToPeakMm()},
        {"colour RMS (px)", r.color_rms_px},
        {"board print, RMS (mm)", 1e3 * board.printRms()},
        {"color_from_depth change (deg)", radToDeg(Eigen::AngleAxisd(change.linear()).angle())},
        {"color_from_depth change (mm)", 1000.0 * change.translation().norm()}};
    for (size_t i = 0; i < r.used.size(); ++i)
      rep.per_capture_px.emplace_back(r.used[i], r.per_view_depth_rms_mm[i]);
    rep.series = {{"per-view depth bias (mm)", r.per_view_depth_bias_mm},
                  {"depth against range: bin centre (m)", r.profile_z_m},
                  {"depth against range: measured minus board (mm)", r.profile_measured_mm},
                  {"depth against range: correction (mm)", r.profile_correction_mm}};
    return rep;
  }
  void reset() override {
    views_.clear();
    rejected_ = 0;
  }

 private:
  std::string cameraName() const { return cam_ == WhichCamera::FrontColor ? "front" : "rear"; }
  WhichCamera cam_;
  BoardSpec board_;
  int needed_;
  CaptureQuality q_;
  DepthColorOptions options_;
  std::vector<DepthBoardView> views_;
  int rejected_ = 0;
};

// ------------------------------------------------------------------ motor axes

class MotorAxesStep final : public WizardStep {
 public:
  MotorAxesStep(const BoardSpec& board, const SweepPlan& plan, const CaptureQuality& q)
      : board_(board), q_(q) {
    plan_ = plan.poses();
  }
  std::string id() const override { return "motor_axes"; }
  std::string title() const override { return "Motor axes"; }
  std::string instructions() const override {
    if (next_ >= plan_.size()) return "All sweep captures taken: solve";
    return "Keep the board fixed about 1.5 m away where the front camera sees it, turned 20-30 "
           "deg from square on (a frontal or far board hides where the axes are); the platform "
           "turns to " +
           angles(plan_[next_].pose) + " (" + std::to_string(next_ + 1) + " of " +
           std::to_string(plan_.size()) + ")";
  }
  std::optional<PanTilt> requestedPose() const override {
    if (next_ >= plan_.size()) return std::nullopt;
    return plan_[next_].pose;
  }
  CaptureVerdict capture(const CaptureInput& in) override {
    CaptureVerdict v;
    if (next_ >= plan_.size()) {
      v.reason = "the sweep is complete";
      return v;
    }
    const SweepPose& p = plan_[next_];
    BoardDetection d;
    if (!in.front || !atPose(in.motors, p.pose, &v) ||
        !detectChecked(in.front->color, board_, q_, "front", &d, &v)) {
      if (!in.front) v.reason = "no front frame";
      ++rejected_;
      return v;
    }
    AxisSample s;
    s.label = angles(p.pose);
    s.commanded = p.pose;
    s.pan_direction = in.motors.pan_direction;
    s.tilt_direction = in.motors.tilt_direction;
    s.pan_stop = in.motors.pan_moves;  // captures at one stop share where it stopped
    s.tilt_stop = in.motors.tilt_moves;
    // Poses visited twice (the return pass) are told apart by the side they were reached from.
    const int came = p.sweep == Kind::Pan ? s.pan_direction : s.tilt_direction;
    if (p.sweep != Kind::Extra && came < 0) s.label += ", from above";
    s.image_points = d.corners;
    s.object_points = board_.objectPoints();
    (p.sweep == Kind::Pan    ? input_.pan_sweep
     : p.sweep == Kind::Tilt ? input_.tilt_sweep
                             : input_.extra)
        .push_back(s);
    ++next_;
    v.accepted = true;
    v.reason = "board found at " + s.label;
    return v;
  }
  StepProgress progress() const override {
    return {static_cast<int>(next_), static_cast<int>(plan_.size()), rejected_};
  }
  StepReport solve(RigCalibration* rig) override {
    input_.camera = rig->front.color;
    input_.color_from_front = rig->front.color_from_depth;
    input_.order = rig->motors.order;
    // The board as the front camera sees it over the sweeps (its shape and print).
    MotorCalibrationInput input = input_;
    std::vector<CameraBoardView> seen;
    for (const auto* sweep : {&input_.pan_sweep, &input_.tilt_sweep, &input_.extra})
      for (const AxisSample& a : *sweep)
        seen.push_back({&input_.camera, &a.image_points, &a.object_points});
    const BoardGeometry board = estimateBoardGeometry(seen, {});
    if (!board.empty())
      for (auto* sweep : {&input.pan_sweep, &input.tilt_sweep, &input.extra})
        for (AxisSample& a : *sweep) a.object_points = board.apply(a.object_points);
    const MotorCalibrationResult r = calibrateMotorAxes(input);
    // The servo's lag is not seen by captures at rest: a later step measures it.
    const double pan_lag = rig->motors.pan.lag_s;
    const double tilt_lag = rig->motors.tilt.lag_s;
    rig->motors = r.full.kinematics;
    rig->motors.pan.lag_s = pan_lag;
    rig->motors.tilt.lag_s = tilt_lag;
    rig->front.color = r.full.camera;  // refined with the axes (see MotorCalibrationOptions)
    rig->residuals["motors_full_rms_px"] = r.full.rms_px;
    rig->residuals["motors_paper_rms_px"] = r.paper.rms_px;
    // What the servo-lag step weighs its gains from the moving platform against.
    rig->residuals["pan_gain_sd"] = r.full.pan_gain_sd;
    rig->residuals["tilt_gain_sd"] = r.full.tilt_gain_sd;
    StepReport rep;
    rep.step = id();
    // The servos stop anywhere in part of their dead band, so even a perfect model leaves the
    // captures at rest off by that scatter (r.full.rms_px, what the live loop will see at a
    // stop): the model passes when the corners fit with each stop's deviation and the stops
    // scatter no more than a servo's repeatability allows (three times the prior's).
    const double max_stop_deg = 3.0 * MotorCalibrationOptions{}.servo_repeatability_deg;
    rep.passed = r.full.rms_with_stops_px < 1.0 && r.full.stop_rms_deg <= max_stop_deg;
    rep.verdict =
        r.verdict +
        fmt("; with each stop where the servo left it %.3f px, the stops %.3f deg RMS off "
            "the servo model (its dead band; %.2f at most)",
            r.full.rms_with_stops_px, r.full.stop_rms_deg, max_stop_deg) +
        "; " + board.summary();
    const PanTiltKinematics& k = r.full.kinematics;
    const PanTiltKinematics& pk = r.paper.kinematics;
    rep.figures = {{"full model RMS (px)", r.full.rms_px},
                   {"full model RMS, each stop where it stopped (px)", r.full.rms_with_stops_px},
                   {"servo stops off the model, RMS (deg)", r.full.stop_rms_deg},
                   {"paper model RMS (px)", r.paper.rms_px},
                   {"pan gain", k.pan.gain},
                   {"tilt gain", k.tilt.gain},
                   {"pan gain, standard error (%)", 100.0 * r.full.pan_gain_sd / k.pan.gain},
                   {"tilt gain, standard error (%)", 100.0 * r.full.tilt_gain_sd / k.tilt.gain},
                   {"pan axis off vertical (deg)",
                    radToDeg(std::acos(std::min(1.0, std::abs(k.pan.direction.y()))))},
                   {"tilt axis off horizontal x (deg)",
                    radToDeg(std::acos(std::min(1.0, std::abs(k.tilt.direction.x()))))},
                   {"pan hysteresis: dead band + backlash (deg)", radToDeg(k.pan.hysteresis)},
                   {"tilt hysteresis: dead band + backlash (deg)", radToDeg(k.tilt.hysteresis)},
                   {"pan axis point distance (mm)", 1000.0 * k.pan.point.norm()},
                   {"tilt axis point distance (mm)", 1000.0 * k.tilt.point.norm()},
                   {"pan wobble (deg)", radToDeg(k.pan.wobble)},
                   {"tilt wobble (deg)", radToDeg(k.tilt.wobble)},
                   {"paper vs full pan direction (deg)",
                    radToDeg(std::acos(std::min(1.0, pk.pan.direction.dot(k.pan.direction))))}};
    for (const SampleResidual& s : r.full.samples)
      rep.per_capture_px.emplace_back(s.label, s.rms_px);
    rep.series = {{"pan axis residual (deg)", r.pan_axis_residual_deg},
                  {"tilt axis residual (deg)", r.tilt_axis_residual_deg}};
    std::vector<double> paper_px;
    for (const SampleResidual& s : r.paper.samples) paper_px.push_back(s.rms_px);
    rep.series.emplace_back("paper model per-capture RMS (px)", paper_px);
    return rep;
  }
  void reset() override {
    input_ = {};
    next_ = 0;
    rejected_ = 0;
  }

 private:
  using Kind = SweepPose::Sweep;
  BoardSpec board_;
  CaptureQuality q_;
  std::vector<SweepPose> plan_;
  size_t next_ = 0;
  int rejected_ = 0;
  MotorCalibrationInput input_;
};

// ------------------------------------------------------------------ servo lag

class ServoLagStep final : public WizardStep {
 public:
  ServoLagStep(const BoardSpec& board, const ServoLagPlan& plan, const CaptureQuality& q)
      : board_(board), q_(q), speed_(degToRad(plan.speed_deg_s)) {
    for (const bool pan : {true, false}) {
      const double from = degToRad(pan ? plan.pan_from_deg : plan.tilt_from_deg);
      const double to = degToRad(pan ? plan.pan_to_deg : plan.tilt_to_deg);
      const PanTilt a = pan ? PanTilt{from, 0.0} : PanTilt{0.0, from};
      const PanTilt b = pan ? PanTilt{to, 0.0} : PanTilt{0.0, to};
      // Come to rest at `from` the way the first move goes (from 2 deg short of it): that move
      // then sets off as the platform rests, so its trail is the lag alone, measured against
      // the rest, whatever the dead band left; the move back reverses and shows the shortfall.
      const double back = degToRad(to > from ? -2.0 : 2.0);
      plan_.push_back(
          {pan, Kind::Rest, pan ? PanTilt{from + back, 0.0} : PanTilt{0.0, from + back}, 0});
      plan_.push_back({pan, Kind::Rest, a, 0});
      for (int move = 1; move <= 2; ++move)
        for (int f = 0; f < plan.frames_per_move; ++f)
          plan_.push_back({pan, f == 0 ? Kind::Start : Kind::Frame, move == 1 ? b : a, move});
    }
  }
  std::string id() const override { return "servo_lag"; }
  std::string title() const override { return "Servo lag (the platform moving)"; }
  std::string instructions() const override {
    if (next_ >= plan_.size()) return "All captures taken: solve";
    const Planned& p = plan_[next_];
    return std::string("Keep the motor-axis board fixed in view; the platform ") +
           (p.kind == Kind::Rest ? "comes to rest at " + angles(p.pose)
                                 : (speed_ > 0.0 ? fmt("moves at %.0f deg/s to ", radToDeg(speed_))
                                                 : std::string("moves at full speed to ")) +
                                       angles(p.pose)) +
           " while the front camera captures (" + std::to_string(next_ + 1) + " of " +
           std::to_string(plan_.size()) + ")";
  }
  std::optional<PanTilt> requestedPose() const override {
    if (next_ >= plan_.size() || plan_[next_].kind == Kind::Frame) return std::nullopt;
    return plan_[next_].pose;
  }
  bool waitsForPose() const override {
    return next_ >= plan_.size() || plan_[next_].kind == Kind::Rest;
  }
  double requestedSpeed() const override {
    return next_ < plan_.size() && plan_[next_].kind == Kind::Start ? speed_ : 0.0;
  }
  CaptureVerdict capture(const CaptureInput& in) override {
    CaptureVerdict v;
    if (next_ >= plan_.size()) {
      v.reason = "all captures taken";
      return v;
    }
    const Planned& p = plan_[next_];
    if (!in.front || !in.rig) {
      v.reason = "needs a front frame and the rig so far";
      ++rejected_;
      return v;
    }
    if (p.kind == Kind::Rest && !atPose(in.motors, p.pose, &v)) {
      ++rejected_;
      return v;
    }
    BoardDetection d;
    Sample s;
    s.time = in.front->color_time;
    s.reading = in.motors;
    s.move = p.move;
    s.pan = p.pan;
    CaptureVerdict dv;
    const bool seen = detectChecked(in.front->color, board_, q_, "front", &d, &dv);
    if (seen) {
      v.overlay = d.corners;
      s.corners = d.corners;
      if (const auto pose =
              cameraFromBoard(board_.objectPoints(), d.corners, in.rig->front.color)) {
        s.color_from_board = *pose;
      } else {
        s.seen = false;
        dv.reason = "no board pose from its corners";
      }
    }
    s.seen = s.seen && seen;
    if (p.kind == Kind::Rest && !s.seen) {
      v.reason = "the board must be seen at rest: " + dv.reason;
      ++rejected_;
      return v;
    }
    // Frames in motion are kept whatever they show (time does not wait): one without the board
    // only gives its reading.
    samples_.push_back(s);
    ++next_;
    v.accepted = true;
    v.reason = p.kind == Kind::Rest ? "at rest, board found"
               : s.seen             ? "moving, board found"
                                    : "moving, board not found (" + dv.reason + "): reading kept";
    return v;
  }
  StepProgress progress() const override {
    return {static_cast<int>(next_), static_cast<int>(plan_.size()), rejected_};
  }
  StepReport solve(RigCalibration* rig) override {
    StepReport rep;
    rep.step = id();
    rep.passed = true;
    std::string verdict = speed_ > 0.0 ? fmt("servo lag (moves at %.0f deg/s):", radToDeg(speed_))
                                       : std::string("servo lag at full speed:");
    // The board's poses from its shape and print as these frames see it (estimated with them),
    // not as nominal: the board's 0.1 mm print and its bow change how a pose from the nominal
    // board errs as the board crosses the image. On the virtual rig at seed 3 the pan's gain
    // from the first move, read from the poses' rotations (session 21), was 0.090 % low from
    // the nominal board and 0.069 % from the estimated one; most of that was the rotations
    // themselves (fitAxis reads the angles from the corners' bearing since session 22).
    std::vector<CameraBoardView> views;
    const std::vector<cv::Point3f> nominal = board_.objectPoints();
    for (const Sample& x : samples_)
      if (x.seen && !x.corners.empty()) views.push_back({&rig->front.color, &x.corners, &nominal});
    const BoardGeometry geometry = estimateBoardGeometry(views, {});
    const std::vector<cv::Point3f> points = geometry.empty() ? nominal : geometry.apply(nominal);
    for (Sample& x : samples_)
      if (x.seen && !x.corners.empty())
        if (const auto pose = cameraFromBoard(points, x.corners, rig->front.color))
          x.color_from_board = *pose;
    // Both axes fitted on the motor step's model, then updated.
    AxisFit fits[2];
    for (const bool pan : {true, false}) {
      const auto sd = rig->residuals.find(std::string(pan ? "pan" : "tilt") + "_gain_sd");
      fits[pan ? 0 : 1] = fitAxis(*rig, pan, sd != rig->residuals.end() ? sd->second : 0.0, points);
    }
    for (const bool pan : {true, false}) {
      const AxisFit& f = fits[pan ? 0 : 1];
      MotorAxis& axis = pan ? rig->motors.pan : rig->motors.tilt;
      const double rest_gain = axis.gain;
      axis.lag_s = f.lag_s;
      axis.shortfall = f.shortfall;
      axis.gain *= f.gain_ratio;
      const std::string name = pan ? "pan" : "tilt";
      // Beside the motor step's own (which a solve again from the same captures weighs anew).
      if (f.gain_sd > 0.0) rig->residuals[name + "_gain_weighed_sd"] = f.gain_sd;
      rep.figures.emplace_back(name + " gain at rest (motor axes)", rest_gain);
      if (f.gain_moving > 0.0) {
        rep.figures.emplace_back(name + " gain while moving", f.gain_moving);
        rep.figures.emplace_back(name + " gain while moving, standard error (%)",
                                 100.0 * f.gain_moving_sd / f.gain_moving);
      }
      rep.figures.emplace_back(name + " gain, both weighed", axis.gain);
      rig->residuals[name + "_moving_rms_deg"] = f.rms_after_deg;
      rep.figures.emplace_back(name + " lag (ms)", 1000.0 * f.lag_s);
      rep.figures.emplace_back(name + " speed (deg/s)", radToDeg(f.speed));
      rep.figures.emplace_back(name + " dead band's shortfall (deg)", radToDeg(f.shortfall));
      rep.figures.emplace_back(name + " backlash (deg)", radToDeg(axis.backlash()));
      rep.figures.emplace_back(name + " believed angle while moving, no lag model: RMS (deg)",
                               f.rms_before_deg);
      rep.figures.emplace_back(name + " believed angle while moving: RMS (deg)", f.rms_after_deg);
      rep.figures.emplace_back(name + " frames in motion used", f.frames);
      rep.series.emplace_back(name + " believed minus measured while moving (deg)", f.errors_deg);
      // A platform believed a degree off while it moves smears every surface it meets.
      rep.passed = rep.passed && f.rms_after_deg < 0.5;
      verdict +=
          fmt(" %s %.1f ms, of its %.2f deg hysteresis %.2f deg backlash and %.2f the dead "
              "band's shortfall x 2 (believed angle while moving %.3f deg RMS, %.3f "
              "without), gain %.5f (%.5f at rest, %.5f while moving)",
              name.c_str(), 1000.0 * f.lag_s, radToDeg(axis.hysteresis), radToDeg(axis.backlash()),
              radToDeg(2.0 * f.shortfall), f.rms_after_deg, f.rms_before_deg, axis.gain, rest_gain,
              f.gain_moving);
      verdict += pan ? ";" : "";
    }
    rep.verdict = verdict + "; " + geometry.summary();
    return rep;
  }
  void reset() override {
    samples_.clear();
    next_ = 0;
    rejected_ = 0;
  }

 private:
  enum class Kind { Rest, Start, Frame };
  struct Planned {
    bool pan;
    Kind kind;
    PanTilt pose;
    int move;  // 0 at rest, 1 out, 2 back
  };
  struct Sample {
    Timestamp time = 0;
    MotorReading reading;
    bool seen = true;
    Eigen::Isometry3d color_from_board = Eigen::Isometry3d::Identity();
    std::vector<cv::Point2f> corners;  // the board's, when seen
    int move = 0;
    bool pan = true;
  };
  struct Ramp {
    double from = 0, to = 0;  // commanded radians
    double speed = 0;         // rad/s, signed
    double start = 0;         // seconds: when the sent angle left `from`
  };
  struct AxisFit {
    double lag_s = 0, shortfall = 0, speed = 0, rms_before_deg = 0, rms_after_deg = 0;
    double frames = 0;
    std::vector<double> errors_deg;
    double gain_ratio = 1.0;  ///< the gain taken: this times the motor step's
    double gain_sd = 0.0;     ///< its standard error (0: not known)
    double gain_moving = 0.0, gain_moving_sd = 0.0;  ///< from the first move alone (0: none)
  };

  static double angleOf(const PanTilt& a, bool pan) { return pan ? a.pan : a.tilt; }

  AxisFit fitAxis(const RigCalibration& rig, bool pan, double motor_gain_sd,
                  const std::vector<cv::Point3f>& points) const {
    const std::string name = pan ? "pan" : "tilt";
    std::vector<const Sample*> s;
    for (const Sample& x : samples_)
      if (x.pan == pan) s.push_back(&x);
    if (s.empty() || s.front()->move != 0)
      throw InvalidInput("servo lag: no capture at rest before the " + name + " moves");
    const MotorAxis& axis = pan ? rig.motors.pan : rig.motors.tilt;
    const Eigen::Isometry3d front_from_color = rig.front.color_from_depth.inverse();
    // The rest the moves set off from: the last before the first move.
    const Sample* last_rest = s.front();
    for (const Sample* x : s)
      if (x->move == 0) last_rest = x;
    const Sample& rest = *last_rest;
    const Eigen::Isometry3d world_from_board =
        rig.motors.worldFromFront(rig.motors.resting(rest.reading)) * front_from_color *
        rest.color_from_board;
    // The sent ramps: each move's readings strictly between its ends lie on one line.
    Ramp ramps[2];
    for (int m = 1; m <= 2; ++m) {
      Ramp& r = ramps[m - 1];
      r.from = m == 1 ? angleOf(rest.reading.pan, rest.reading.tilt, pan) : ramps[0].to;
      r.to = angleOf(planTarget(pan, m), pan);
      std::vector<std::pair<double, double>> mid;
      for (const Sample* x : s) {
        if (x->move != m) continue;
        const double a = pan ? x->reading.pan : x->reading.tilt;
        if (std::abs(a - r.from) > 1e-9 && std::abs(a - r.to) > 1e-9)
          mid.emplace_back(toSeconds(x->reading.time), a);
      }
      if (mid.size() < 2)
        throw InvalidInput(
            fmt("servo lag: the %s move %d was seen mid-way in %zu readings, at "
                "least 2 needed (a longer move, or a faster camera)",
                name.c_str(), m, mid.size()));
      // Times about their mean: a steady clock counts from boot, and squares of 1e6 s would
      // cancel the fit away.
      double t_mean = 0.0;
      double a_mean = 0.0;
      for (const auto& [t, a] : mid) {
        t_mean += t;
        a_mean += a;
      }
      const double n = static_cast<double>(mid.size());
      t_mean /= n;
      a_mean /= n;
      double stt = 0.0;
      double sta = 0.0;
      for (const auto& [t, a] : mid) {
        stt += (t - t_mean) * (t - t_mean);
        sta += (t - t_mean) * (a - a_mean);
      }
      r.speed = sta / std::max(1e-12, stt);
      if (std::abs(r.speed) < 1e-6)
        throw InvalidInput("servo lag: the " + name + " readings do not move");
      r.start = t_mean + (r.from - a_mean) / r.speed;
    }
    const int rest_direction = pan ? rest.reading.pan_direction : rest.reading.tilt_direction;
    // Where the servo model puts the platform at time t with lag `lag` and the dead band's
    // shortfall `shortfall` (commanded units; MotorAxis::followingCommand), and whether the sent
    // angle it follows was mid-ramp.
    auto model = [&](double t, double lag, double shortfall, bool* mid_ramp) {
      MotorAxis a = axis;
      a.shortfall = shortfall;
      const double tau = t - lag;
      bool mid = false;
      int leg = -1;
      for (int i = 0; i < 2; ++i)
        if (tau >= ramps[i].start) leg = i;
      if (leg < 0) {
        if (mid_ramp) *mid_ramp = false;
        return a.restingCommand(ramps[0].from, rest_direction);
      }
      const Ramp& r = ramps[leg];
      const double end = r.start + (r.to - r.from) / r.speed;
      const double sent = tau >= end ? r.to : r.from + r.speed * (tau - r.start);
      mid = tau > r.start + 0.005 && tau < end - 0.005;
      if (mid_ramp) *mid_ramp = mid;
      const int dir = r.speed > 0 ? 1 : -1;
      const int previous = leg == 0 ? rest_direction : (ramps[0].speed > 0 ? 1 : -1);
      return a.followingCommand(sent, dir, r.from, previous, r.to);
    };
    // What each frame's board says: the platform's angle (commanded units, by the motor step's
    // gain), anchored at the rest the moves set off from (world_from_board comes from it).
    struct Seen {
      double t = 0, a = 0;
      int move = 0;
    };
    std::vector<Seen> measured;
    // Each frame's angles from where the board's corners land through the rig's model, the
    // board fixed where the rest saw it (anglesFromCorners: its bearing, not its pose's own
    // rotation, which read the travel up to 0.05 % short), from the pose's angles.
    for (const Sample* x : s) {
      if (x->move == 0 || !x->seen || x->corners.size() != points.size()) continue;
      const Eigen::Isometry3d world_from_front =
          world_from_board * (front_from_color * x->color_from_board).inverse();
      const auto guess = rig.motors.anglesFor(world_from_front.linear(), 0.02);
      if (!guess) continue;
      const auto a = anglesFromCorners(rig.motors, rig.front.color_from_depth, rig.front.color,
                                       world_from_board, points, x->corners, *guess);
      if (a) measured.push_back({toSeconds(x->time), angleOf(*a, pan), x->move});
    }
    // A gain `k` times the motor step's: the measured angles' travel from the rest is k times what
    // that step's gain makes of it.
    const double rest_command = axis.restingCommand(ramps[0].from, rest_direction);
    auto scaled = [&](double t, double lag, double shortfall, double k, bool* mid_ramp) {
      return rest_command + k * (model(t, lag, shortfall, mid_ramp) - rest_command);
    };
    auto costOver = [&](const std::vector<Seen>& frames, double lag, double shortfall, double k) {
      double ss = 0.0;
      for (const Seen& f : frames) {
        const double e = scaled(f.t, lag, shortfall, k, nullptr) - f.a;
        ss += e * e;
      }
      return frames.empty() ? 1e9 : ss / static_cast<double>(frames.size());
    };
    // Coarse over every frame (lag, and the shortfall between none and all of half the
    // hysteresis), then fine over the frames in motion (see ServoLagPlan).
    constexpr double kMaxLag = 0.4;  // seconds searched: a servo loop lags tens of ms
    const double max_shortfall = 0.5 * axis.hysteresis;
    constexpr int kShortfallSteps = 25;
    double best = 0.0;
    double best_shortfall = 0.0;
    double best_cost = costOver(measured, 0.0, 0.0, 1.0);
    for (int k = 0; k <= (max_shortfall > 0.0 ? kShortfallSteps : 0); ++k) {
      const double sf = max_shortfall * k / kShortfallSteps;
      for (double lag = 0.0; lag <= kMaxLag; lag += 0.001)
        if (const double c = costOver(measured, lag, sf, 1.0); c < best_cost) {
          best_cost = c;
          best = lag;
          best_shortfall = sf;
        }
    }
    if (best >= kMaxLag - 0.002)
      throw InvalidInput(
          fmt("servo lag: the %s platform lags its commands by more than %.0f ms "
              "(or the board moved): check the servo and its power supply",
              name.c_str(), 1000.0 * kMaxLag));
    std::vector<Seen> moving;  // the frames in motion at that lag
    std::vector<Seen> first;   // those of the first move
    for (const Seen& f : measured) {
      bool mid = false;
      model(f.t, best, best_shortfall, &mid);
      if (!mid) continue;
      moving.push_back(f);
      if (f.move == 1) first.push_back(f);
    }
    if (moving.size() < 2)
      throw InvalidInput(
          fmt("servo lag: only %zu frames saw the board while the %s moved, at "
              "least 2 needed",
              moving.size(), name.c_str()));
    const auto golden = [](double lo, double hi, const auto& f) {
      for (int it = 0; it < 60; ++it) {
        const double a = hi - 0.618 * (hi - lo);
        const double b = lo + 0.618 * (hi - lo);
        if (f(a) < f(b))
          hi = b;
        else
          lo = a;
      }
      return 0.5 * (lo + hi);
    };
    AxisFit f;
    double lag = best;
    double shortfall = best_shortfall;
    // The gain from the first move. It sets off the way the platform came to rest, so it trails
    // the sent ramp by a constant (the lag and where the rest stopped, which the anchor takes
    // out): its travel against the ramp's is the gain alone. The captures at rest the motor step
    // fitted its gain from each stop somewhere in the dead band, which limits that gain to the
    // sweep's span and count (MotorModelFit::pan_gain_sd); the two are weighed by their errors.
    // Read from the corners' bearing (above), the frames scatter by about 0.0005 % of the gain, so
    // the travel's gain all but decides (on the virtual rig at seeds 2 and 3 its error was 0.003-
    // 0.027 %, the gain at rest's 0.04-0.13 %). Neither standard error counts the front colour
    // camera's focal error: both gains measure angles through it and share it (seed 3's camera is
    // 0.028 % long, its gains 0.020 and 0.027 % low), so it does not change their weighing.
    double k = 1.0;
    if (first.size() >= 4) {
      auto travel = [&](double l, double* k_out, double* spread) {
        double sdr = 0.0, sdd = 0.0, sd = 0.0, n = 0.0;
        for (const Seen& x : first) {
          const double d = model(x.t, l, shortfall, nullptr) - rest_command;
          sdr += d * (x.a - rest_command);
          sdd += d * d;
          sd += d;
          n += 1.0;
        }
        *k_out = sdd > 0.0 ? sdr / sdd : 1.0;
        if (spread) *spread = sdd - sd * sd / n;  // the travel's spread about its mean
      };
      const double l = golden(std::max(0.0, lag - 0.003), lag + 0.003, [&](double x) {
        double kk = 1.0;
        travel(x, &kk, nullptr);
        return costOver(first, x, shortfall, kk);
      });
      double spread = 0.0;
      double k_moving = 1.0;
      travel(l, &k_moving, &spread);
      const double sigma = std::sqrt(costOver(first, l, shortfall, k_moving));
      // Two parameters (the gain and the lag) from these frames.
      const double dof = static_cast<double>(first.size()) - 2.0;
      const double sd_moving =
          spread > 0.0
              ? sigma * std::sqrt(static_cast<double>(first.size()) / dof) / std::sqrt(spread)
              : 0.0;
      f.gain_moving = k_moving * axis.gain;
      f.gain_moving_sd = sd_moving * axis.gain;
      const double sd_rest = motor_gain_sd / axis.gain;  // relative, as sd_moving
      if (sd_moving > 0.0 && std::isfinite(sd_moving)) {
        if (sd_rest > 0.0) {
          const double w_moving = 1.0 / (sd_moving * sd_moving);
          const double w_rest = 1.0 / (sd_rest * sd_rest);
          k = (w_moving * k_moving + w_rest) / (w_moving + w_rest);
          f.gain_sd = axis.gain / std::sqrt(w_moving + w_rest);
        } else {
          k = k_moving;
          f.gain_sd = f.gain_moving_sd;
        }
      }
    }
    f.gain_ratio = k;
    const double step = max_shortfall / kShortfallSteps;
    for (int round = 0; round < 3; ++round) {
      lag = golden(std::max(0.0, lag - 0.003), lag + 0.003,
                   [&](double l) { return costOver(moving, l, shortfall, k); });
      if (max_shortfall > 0.0)
        shortfall =
            golden(std::max(0.0, shortfall - step), std::min(max_shortfall, shortfall + step),
                   [&](double sf) { return costOver(moving, lag, sf, k); });
    }
    f.lag_s = lag;
    f.shortfall = shortfall;
    f.speed = std::abs(ramps[0].speed);
    f.frames = static_cast<double>(moving.size());
    // Before: no lag and the platform moving as it rests (the servo model of the motor step).
    const double gain = k * axis.gain;
    f.rms_before_deg = radToDeg(axis.gain * std::sqrt(costOver(moving, 0.0, 0.0, 1.0)));
    f.rms_after_deg = radToDeg(gain * std::sqrt(costOver(moving, lag, shortfall, k)));
    for (const Seen& x : moving)
      f.errors_deg.push_back(radToDeg(gain * (scaled(x.t, lag, shortfall, k, nullptr) - x.a)));
    return f;
  }
  static double angleOf(double pan_value, double tilt_value, bool pan) {
    return pan ? pan_value : tilt_value;
  }
  PanTilt planTarget(bool pan, int move) const {
    for (const Planned& p : plan_)
      if (p.pan == pan && p.move == move) return p.pose;
    return {};
  }

  BoardSpec board_;
  CaptureQuality q_;
  double speed_;  // rad/s of the moves
  std::vector<Planned> plan_;
  std::vector<Sample> samples_;
  size_t next_ = 0;
  int rejected_ = 0;
};

// ------------------------------------------------------------------ rear camera

class RearCameraStep final : public WizardStep {
 public:
  RearCameraStep(const BoardSpec& board, std::vector<PanTilt> poses, const CaptureQuality& q)
      : board_(board), poses_(std::move(poses)), q_(q) {}
  std::string id() const override { return "rear_camera"; }
  std::string title() const override { return "Rear camera"; }
  std::string instructions() const override {
    if (next_ >= poses_.size()) return "All captures taken: solve";
    return "Place the board where both the rear camera and the turned front camera see it; the "
           "platform turns to " +
           angles(poses_[next_]) + " (" + std::to_string(next_ + 1) + " of " +
           std::to_string(poses_.size()) + ")";
  }
  std::optional<PanTilt> requestedPose() const override {
    if (next_ >= poses_.size()) return std::nullopt;
    return poses_[next_];
  }
  CaptureVerdict capture(const CaptureInput& in) override {
    CaptureVerdict v;
    if (next_ >= poses_.size()) {
      v.reason = "all captures taken";
      return v;
    }
    if (!in.front || !in.rear) {
      v.reason = "needs a front and a rear frame";
      ++rejected_;
      return v;
    }
    BoardDetection df;
    BoardDetection dr;
    if (!atPose(in.motors, poses_[next_], &v) ||
        !detectChecked(in.front->color, board_, q_, "front", &df, &v)) {
      ++rejected_;
      return v;
    }
    CaptureVerdict vr;
    if (!detectChecked(in.rear->color, board_, q_, "rear", &dr, &vr)) {
      v.reason = vr.reason;
      ++rejected_;
      return v;
    }
    v.overlay_rear = dr.corners;
    SharedBoardView s;
    s.label = angles(poses_[next_]);
    // Where the platform rests for this command: the servo model of the motor step before
    // (its hysteresis) applied to the side each axis came from.
    s.commanded = in.rig ? in.rig->motors.resting(in.motors) : poses_[next_];
    s.object_points = board_.objectPoints();
    s.front_points = df.corners;
    s.rear_points = dr.corners;
    views_.push_back(s);
    ++next_;
    v.accepted = true;
    v.reason = "board seen by both cameras";
    return v;
  }
  StepProgress progress() const override {
    return {static_cast<int>(next_), static_cast<int>(poses_.size()), rejected_};
  }
  StepReport solve(RigCalibration* rig) override {
    // The board as both cameras see it (its shape and print).
    std::vector<CameraBoardView> seen;
    for (const SharedBoardView& v : views_) {
      seen.push_back({&rig->front.color, &v.front_points, &v.object_points});
      seen.push_back({&rig->rear.color, &v.rear_points, &v.object_points});
    }
    const BoardGeometry board = estimateBoardGeometry(seen, {});
    std::vector<SharedBoardView> views = views_;
    if (!board.empty())
      for (SharedBoardView& v : views) v.object_points = board.apply(v.object_points);
    const RearCalibrationResult r = calibrateRearCamera(views, rig->motors, rig->front, rig->rear);
    rig->world_from_rear = r.world_from_rear;
    rig->residuals["rear_front_rms_px"] = r.front_rms_px;
    rig->residuals["rear_rear_rms_px"] = r.rear_rms_px;
    StepReport rep;
    rep.step = id();
    rep.passed = r.rear_rms_px < 1.0 && r.front_rms_px < 1.0;
    rep.verdict = fmt("rear camera placed in world: RMS %.3f px (rear), %.3f px (front); ",
                      r.rear_rms_px, r.front_rms_px) +
                  board.summary();
    const Eigen::Vector3d t = r.world_from_rear.translation();
    rep.figures = {{"rear RMS (px)", r.rear_rms_px},
                   {"front RMS (px)", r.front_rms_px},
                   {"rear x (m)", t.x()},
                   {"rear y (m)", t.y()},
                   {"rear z (m)", t.z()}};
    for (size_t i = 0; i < views_.size(); ++i)
      rep.per_capture_px.emplace_back(views_[i].label, r.per_view_rms_px[i]);
    return rep;
  }
  void reset() override {
    views_.clear();
    next_ = 0;
    rejected_ = 0;
  }

 private:
  BoardSpec board_;
  std::vector<PanTilt> poses_;
  CaptureQuality q_;
  std::vector<SharedBoardView> views_;
  size_t next_ = 0;
  int rejected_ = 0;
};

// ------------------------------------------------------------------ projector (Kimura)

class ProjectorStep final : public WizardStep {
 public:
  ProjectorStep(cv::Size projector, const std::vector<PanTilt>& poses, const CaptureQuality& q)
      : size_(projector), q_(q) {
    // At every pose an all-white and an all-black projection first (the surface's shading,
    // divided out of the patterns: normalisedProjection), then two pattern sizes, as Kimura et
    // al. project boards of several sizes.
    for (const PanTilt& p : poses) {
      plan_.push_back({p, {}, Shown::White});
      plan_.push_back({p, {}, Shown::Black});
      for (const cv::Size inner : {cv::Size(9, 6), cv::Size(13, 8)})
        plan_.push_back({p, inner, Shown::Pattern});
    }
  }
  std::string id() const override { return "projector"; }
  std::string title() const override { return "Projector (projected chessboards with depth)"; }
  std::string instructions() const override {
    if (next_ >= plan_.size()) return "All captures taken: solve";
    const Planned& p = plan_[next_];
    const std::string what =
        p.shown == Shown::White ? std::string("an all-white image")
        : p.shown == Shown::Black
            ? std::string("an all-black image")
            : std::to_string(p.inner.width) + "x" + std::to_string(p.inner.height) + " chessboard";
    return "Keep a flat surface in front of the rig and nothing else in the projection; the "
           "projector shows " +
           what + " at " + angles(p.pose) + " (" + std::to_string(next_ + 1) + " of " +
           std::to_string(plan_.size()) + ")";
  }
  std::optional<PanTilt> requestedPose() const override {
    if (next_ >= plan_.size()) return std::nullopt;
    return plan_[next_].pose;
  }
  cv::Mat patternToShow() const override {
    if (next_ >= plan_.size()) return {};
    const Planned& p = plan_[next_];
    if (p.shown != Shown::Pattern)
      return cv::Mat(size_, CV_8UC3, cv::Scalar::all(p.shown == Shown::White ? 255 : 0));
    std::vector<cv::Point2f> corners;
    return projectorChessboard(size_, p.inner.width, p.inner.height, &corners);
  }
  CaptureVerdict capture(const CaptureInput& in) override {
    CaptureVerdict v;
    if (next_ >= plan_.size()) {
      v.reason = "all captures taken";
      return v;
    }
    const Planned& p = plan_[next_];
    if (!in.front || in.front->depth.empty() || in.front->color.empty() || !in.rig) {
      v.reason = "needs a front color and depth frame and the rig so far";
      ++rejected_;
      return v;
    }
    if (!atPose(in.motors, p.pose, &v)) {
      ++rejected_;
      return v;
    }
    if (p.shown == Shown::White) {
      white_ = in.front->color.clone();
      ++next_;
      v.accepted = true;
      v.reason = "white reference taken (the surface's shading under the projector's light)";
      return v;
    }
    if (p.shown == Shown::Black) {
      double lit = 0.0;
      if (white_.size() != in.front->color.size() || white_.type() != in.front->color.type()) {
        v.reason = "the white reference is missing or of another size: taking it again";
        next_ -= 1;  // back to this pose's white
        ++rejected_;
        return v;
      }
      normalisedProjection(white_, white_, in.front->color, kCameraGamma, kMinContrast, &lit);
      if (lit < 0.02) {
        v.reason =
            fmt("the projector's white and black differ in only %.1f%% of the image: is "
                "the projector on and its light on a surface the camera sees? (taking the "
                "white again)",
                100.0 * lit);
        next_ -= 1;
        ++rejected_;
        return v;
      }
      black_ = in.front->color.clone();
      ++next_;
      v.accepted = true;
      v.reason =
          fmt("black reference taken: the projector lights %.0f%% of the image", 100.0 * lit);
      return v;
    }
    BoardSpec spec;
    spec.cols = p.inner.width;
    spec.rows = p.inner.height;
    BoardDetection d;
    if (white_.size() != in.front->color.size() || white_.type() != in.front->color.type() ||
        black_.size() != white_.size() || black_.type() != white_.type()) {
      v.reason =
          "the pattern's image is not of the white and black references' size and type: taking "
          "the references again";
      while (next_ > 0 && plan_[next_].shown != Shown::White) --next_;
      ++rejected_;
      return v;
    }
    const cv::Mat seen =
        normalisedProjection(in.front->color, white_, black_, kCameraGamma, kMinContrast);
    if (!detectChecked(seen, spec, q_, "front", &d, &v)) {
      v.reason = "projected pattern: " + v.reason;
      ++rejected_;
      return v;
    }
    std::vector<cv::Point2f> proj_corners;
    projectorChessboard(size_, spec.cols, spec.rows, &proj_corners);
    ProjectorView view;
    view.label =
        std::to_string(spec.cols) + "x" + std::to_string(spec.rows) + " at " + angles(p.pose);
    for (size_t i = 0; i < d.corners.size(); ++i) {
      Eigen::Vector3d pt;
      if (cornerPointFromDepth(d.corners[i], in.front->depth, in.rig->front, &pt)) {
        view.projector_points.push_back(proj_corners[i]);
        view.front_points.push_back(pt);
      }
    }
    if (view.front_points.size() < d.corners.size() * 8 / 10) {
      v.reason = "only " + std::to_string(view.front_points.size()) + " of " +
                 std::to_string(d.corners.size()) +
                 " corners have valid depth around them (a slope the depth camera misses?)";
      ++rejected_;
      return v;
    }
    views_.push_back(view);
    ++next_;
    v.accepted = true;
    v.reason = std::to_string(view.front_points.size()) + " projected corners lifted to 3D";
    return v;
  }
  StepProgress progress() const override {
    return {static_cast<int>(next_), static_cast<int>(plan_.size()), rejected_};
  }
  StepReport solve(RigCalibration* rig) override {
    const ProjectorCalibrationResult r = calibrateProjector(views_, size_);
    rig->projector = r.projector;
    rig->front_from_projector = r.front_from_projector;
    rig->residuals["projector_rms_px"] = r.rms_px;
    StepReport rep;
    rep.step = id();
    rep.passed = r.rms_px < 1.0;
    rep.verdict = fmt("projector calibrated from %.0f views: reprojection RMS %.3f px",
                      static_cast<double>(views_.size()), r.rms_px);
    const Eigen::Vector3d t = r.front_from_projector.translation();
    rep.figures = {{"fx (px)", r.projector.fx},
                   {"fy (px)", r.projector.fy},
                   {"cx (px)", r.projector.cx},
                   {"cy (px)", r.projector.cy},
                   {"RMS (px)", r.rms_px},
                   {"projector x in front (m)", t.x()},
                   {"projector y in front (m)", t.y()},
                   {"projector z in front (m)", t.z()}};
    for (size_t i = 0; i < views_.size(); ++i)
      rep.per_capture_px.emplace_back(views_[i].label, r.per_view_rms_px[i]);
    rep.error_at = r.residual_at;
    rep.error_vec = r.residual;
    return rep;
  }
  void reset() override {
    views_.clear();
    white_.release();
    black_.release();
    next_ = 0;
    rejected_ = 0;
  }

 private:
  // The front colour camera's encoding (sRGB-like) and the share of the brightest range below
  // which a pixel counts as unlit (normalisedProjection).
  static constexpr double kCameraGamma = 2.2;
  static constexpr double kMinContrast = 0.05;
  enum class Shown { White, Black, Pattern };
  struct Planned {
    PanTilt pose;
    cv::Size inner;
    Shown shown = Shown::Pattern;
  };
  cv::Mat white_;
  cv::Mat black_;
  cv::Size size_;
  CaptureQuality q_;
  std::vector<Planned> plan_;
  std::vector<ProjectorView> views_;
  size_t next_ = 0;
  int rejected_ = 0;
};

}  // namespace

PoseChange poseChange(const std::vector<cv::Point3f>& object, const std::vector<cv::Point2f>& a,
                      const std::vector<cv::Point2f>& b, cv::Size image) {
  PoseChange c;
  if (a.size() != b.size() || a.empty()) return c;
  for (size_t i = 0; i < a.size(); ++i) c.shift += cv::norm(a[i] - b[i]);
  c.shift /= static_cast<double>(a.size()) * std::hypot(image.width, image.height);
  if (object.size() != a.size() || a.size() < 4) return c;
  const double f = 0.6 * image.width;
  const cv::Matx33d k(f, 0, 0.5 * image.width, 0, f, 0.5 * image.height, 0, 0, 1);
  cv::Matx33d r[2];
  const std::vector<cv::Point2f>* views[2] = {&a, &b};
  for (int v = 0; v < 2; ++v) {
    cv::Vec3d rvec;
    cv::Vec3d tvec;
    if (!cv::solvePnP(object, *views[v], k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE))
      return c;
    cv::Rodrigues(rvec, r[v]);
  }
  const cv::Matx33d rel = r[0].t() * r[1];
  const double cos_turn = std::clamp((rel(0, 0) + rel(1, 1) + rel(2, 2) - 1.0) / 2.0, -1.0, 1.0);
  c.turn_deg = std::acos(cos_turn) * 180.0 / M_PI;
  return c;
}

CaptureQuality fixedBoardQuality() {
  CaptureQuality q;
  q.min_coverage = 0.002;
  return q;
}

std::unique_ptr<WizardStep> makeIntrinsicsStep(WhichCamera camera, const BoardSpec& board,
                                               int views_needed, const CaptureQuality& quality) {
  return std::make_unique<IntrinsicsStep>(camera, board, views_needed, quality);
}

std::unique_ptr<WizardStep> makeDepthColorStep(WhichCamera camera, const BoardSpec& board,
                                               int views_needed, const CaptureQuality& quality,
                                               const DepthColorOptions& options) {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("depth-to-colour step: options: " + why);
  if (views_needed < options.min_views)
    throw InvalidInput(fmt("depth-to-colour step: %d views planned, at least %d needed",
                           views_needed, options.min_views));
  return std::make_unique<DepthColorStep>(camera, board, views_needed, quality, options);
}

std::vector<SweepPose> SweepPlan::poses() const {
  // Angles on a 0.5 deg grid, so hobby-servo command quantization adds no error.
  auto grid = [](double deg) { return degToRad(std::round(deg * 2.0) / 2.0); };
  std::vector<SweepPose> out;
  // Each sweep up through its poses, then (return_pass) back down through every other one: the
  // servos come at those from the other side, which is what their hysteresis shows in.
  for (const SweepPose::Sweep sweep : {SweepPose::Sweep::Pan, SweepPose::Sweep::Tilt}) {
    const bool pan = sweep == SweepPose::Sweep::Pan;
    const double span = pan ? pan_span_deg : tilt_span_deg;
    auto pose = [&](int i) {
      const double f = steps > 1 ? double(i) / (steps - 1) - 0.5 : 0.0;
      const double a = grid(f * span);
      return pan ? PanTilt{a, 0.0} : PanTilt{0.0, a};
    };
    for (int i = 0; i < steps; ++i) out.push_back({sweep, pose(i)});
    if (return_pass)
      for (int i = steps - 2; i >= 1; i -= 2) out.push_back({sweep, pose(i)});
  }
  if (extra_corners)
    for (double f : {1.0 / 3.0, 2.0 / 3.0})
      for (double sp : {-1.0, 1.0})
        for (double st : {-1.0, 1.0})
          out.push_back({SweepPose::Sweep::Extra,
                         {grid(sp * f * pan_span_deg / 2), grid(st * f * tilt_span_deg / 2)}});
  return out;
}

std::string SweepPlan::invalidReason(const MotorCalibrationOptions& o) const {
  // The step puts its angles on a 0.5 deg grid: the span it reaches is the gridded one.
  auto gridded = [](double span) { return std::round(span); };
  if (steps < o.min_samples)
    return fmt("steps: %d captures per sweep, at least %d needed", steps, o.min_samples);
  for (const auto& [name, span] : {std::pair<const char*, double>{"pan", pan_span_deg},
                                   std::pair<const char*, double>{"tilt", tilt_span_deg}})
    if (!(gridded(span) >= o.min_sweep_deg))
      return fmt(
          "%s_span_deg: the %s sweep spans %.1f deg, at least %.1f deg needed for a "
          "well-determined axis",
          name, name, gridded(span), o.min_sweep_deg);
  return {};
}

std::unique_ptr<WizardStep> makeMotorAxesStep(const BoardSpec& board, const SweepPlan& plan,
                                              const CaptureQuality& quality) {
  const std::string why = plan.invalidReason();
  if (!why.empty()) throw InvalidInput("motor axes: sweep plan: " + why);
  return std::make_unique<MotorAxesStep>(board, plan, quality);
}

std::string ServoLagPlan::invalidReason() const {
  if (frames_per_move < 4) return "frames_per_move: at least 4";
  if (!(speed_deg_s >= 0.0) || !std::isfinite(speed_deg_s))
    return "speed_deg_s: must not be negative (0: full speed)";
  if (std::abs(pan_to_deg - pan_from_deg) < 10.0) return "pan move: at least 10 deg";
  if (std::abs(tilt_to_deg - tilt_from_deg) < 10.0) return "tilt move: at least 10 deg";
  return {};
}

std::unique_ptr<WizardStep> makeServoLagStep(const BoardSpec& board, const ServoLagPlan& plan,
                                             const CaptureQuality& quality) {
  if (const std::string why = plan.invalidReason(); !why.empty())
    throw InvalidInput("servo lag: plan: " + why);
  return std::make_unique<ServoLagStep>(board, plan, quality);
}

std::unique_ptr<WizardStep> makeRearCameraStep(const BoardSpec& board, std::vector<PanTilt> poses,
                                               const CaptureQuality& quality) {
  return std::make_unique<RearCameraStep>(board, std::move(poses), quality);
}

std::unique_ptr<WizardStep> makeProjectorStep(cv::Size projector, const std::vector<PanTilt>& poses,
                                              const CaptureQuality& quality) {
  return std::make_unique<ProjectorStep>(projector, poses, quality);
}

cv::Mat projectorChessboard(cv::Size projector, int cols, int rows,
                            std::vector<cv::Point2f>* corners) {
  // (cols + 1) x (rows + 1) squares with a white border one square wide, as large as fits.
  const int square =
      std::max(4, std::min(projector.width / (cols + 3), projector.height / (rows + 3)));
  const int w = square * (cols + 1);
  const int h = square * (rows + 1);
  const int ox = (projector.width - w) / 2;
  const int oy = (projector.height - h) / 2;
  cv::Mat img(projector, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c <= cols; ++c)
      if ((r + c) % 2 == 0)
        cv::rectangle(img, cv::Rect(ox + c * square, oy + r * square, square, square),
                      cv::Scalar(0, 0, 0), cv::FILLED);
  corners->clear();
  // A square edge at integer pixel x lies at x - 0.5 in pixel-centre coordinates.
  for (int r = 1; r <= rows; ++r)
    for (int c = 1; c <= cols; ++c)
      corners->emplace_back(static_cast<float>(ox + c * square) - 0.5f,
                            static_cast<float>(oy + r * square) - 0.5f);
  return img;
}

}  // namespace air
