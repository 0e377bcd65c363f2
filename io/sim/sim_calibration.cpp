#include "sim/sim_calibration.hpp"

#include <chrono>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air::sim {

namespace {

int boardIndex(const SceneDescription& scene, const std::string& name) {
  for (size_t i = 0; i < scene.boards.size(); ++i)
    if (scene.boards[i].name == name) return static_cast<int>(i);
  throw InvalidInput("calibration: scene '" + scene.name + "' has no board named '" + name +
                     "' (see resources/scenes/calibration.yaml)");
}

BoardSpec specOf(const Board& b) {
  BoardSpec s;
  s.cols = b.cols;
  s.rows = b.rows;
  s.square = b.square;
  return s;
}

PanTilt deg(double pan, double tilt) {
  return {degToRad(pan), degToRad(tilt)};
}

class Driver {
 public:
  Driver(VirtualRig& rig, const SimCalibrationOptions& o) : rig_(rig), o_(o) {}

  void hideBoards() {
    for (size_t i = 0; i < rig_.scene().boards.size(); ++i)
      rig_.setBoardPose(static_cast<int>(i), -1);
  }

  void moveTo(const PanTilt& a) {
    rig_.motors().command(a.pan, a.tilt);
    for (int i = 0; i < 400; ++i) {
      if (!rig_.motors().read().moving) return;
      rig_.advance(0.02);
    }
    throw DeviceError("virtual pan/tilt: did not settle at the commanded pose");
  }

  /// Shows `pattern`, or black when it is empty.
  void dark(const cv::Mat& pattern = {}) {
    const cv::Size size = rig_.projector().resolution();
    rig_.projector().show(pattern.empty() ? cv::Mat(size, CV_8UC3, cv::Scalar::all(0)) : pattern,
                          rig_.now());
  }

  CaptureInput grab(bool front, bool rear) {
    CaptureInput in;
    if (front) {
      auto f = rig_.front().grab();
      if (!f) throw DeviceError(rig_.front().name() + ": no frame");
      front_ = std::move(*f);
      in.front = &front_;
    }
    if (rear) {
      auto r = rig_.rear().grab();
      if (!r) throw DeviceError(rig_.rear().name() + ": no frame");
      rear_ = std::move(*r);
      in.rear = &rear_;
    }
    in.motors = rig_.motors().read();
    return in;
  }

  // Captures until the step has what it needs; `before` sets the scene up for capture k.
  void run(CalibrationWizard& w, bool front, bool rear, const std::function<void(int)>& before,
           int max_attempts, SimCalibrationResult* out) {
    WizardStep& step = w.current();
    int attempt = 0;
    while (!step.readyToSolve()) {
      if (attempt >= max_attempts)
        throw InvalidInput("calibration step '" + step.id() + "': only " +
                           std::to_string(step.progress().accepted) + " of " +
                           std::to_string(step.progress().needed) + " captures passed the checks");
      before(step.progress().accepted + step.progress().rejected);
      if (const auto pose = step.requestedPose()) moveTo(*pose);
      const cv::Mat pattern = step.patternToShow();
      dark(pattern);
      const CaptureVerdict v = w.capture(grab(front, rear));
      ++out->captures;
      if (!v.accepted) ++out->rejected;
      if (o_.on_capture) o_.on_capture(step, v);
      ++attempt;
    }
    if (o_.keep_captures) out->rig_before_step.push_back(w.rig());
    const auto t0 = std::chrono::steady_clock::now();
    const StepReport rep = w.solve();
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out->solve_seconds.emplace_back(step.id(), secs);
    if (o_.on_step) o_.on_step(rep);
    w.accept();
  }

 private:
  VirtualRig& rig_;
  const SimCalibrationOptions& o_;
  RgbdFrame front_;
  RgbdFrame rear_;
};

}  // namespace

SimCalibrationOptions defaultSimCalibrationOptions() {
  SimCalibrationOptions o;
  // Turned round to face the rear boards: within the servo's +-170 deg, on its 0.5 deg grid.
  o.rear_poses = {deg(168, 0),  deg(166, 0), deg(168, 0), deg(168, 5),
                  deg(168, -5), deg(164, 0), deg(168, 3), deg(168, 0)};
  o.projector_poses = {deg(0, 0), deg(-20, 0), deg(20, 0), deg(0, 12), deg(0, -12), deg(15, 8)};
  return o;
}

RigCalibration nominalRig(const RigCalibration& truth) {
  RigCalibration r;
  r.front = truth.front;  // factory models of the RGB-D cameras
  r.rear = truth.rear;
  r.projector = PinholeCamera::fromFov(truth.projector.width, truth.projector.height, 40.0);
  r.motors.order = truth.motors.order;
  r.world_from_rear = poseFromRotationVector({0.0, kPi, 0.0}, {0.0, 0.15, -0.05});
  r.world_up = truth.world_up;
  r.source = "nominal (before calibration)";
  return r;
}

SimCalibrationResult calibrateVirtualRig(VirtualRig& rig, const SimCalibrationOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const SceneDescription& scene = rig.scene();
  const int intr = o.intrinsics ? boardIndex(scene, o.intrinsics_board) : -1;
  const int axis = boardIndex(scene, o.axis_board);
  const int rear = boardIndex(scene, o.rear_board);
  const Board& intr_board = scene.boards[static_cast<size_t>(std::max(intr, 0))];

  RigCalibration start_rig = nominalRig(rig.truth());
  if (o.intrinsics) {
    // Before calibrating, only a nominal model of the color lens.
    start_rig.front.color = PinholeCamera::fromFov(
        rig.truth().front.color.width, rig.truth().front.color.height,
        radToDeg(2.0 *
                 std::atan(0.5 * rig.truth().front.color.width / rig.truth().front.color.fx)));
  }
  auto wizard = std::make_shared<CalibrationWizard>(start_rig);
  CalibrationWizard& w = *wizard;
  const cv::Size projector_size = rig.projector().resolution();
  if (o.intrinsics)
    w.add(makeIntrinsicsStep(WhichCamera::FrontColor, specOf(intr_board),
                             static_cast<int>(intr_board.poses.size()) - 2));
  w.add(makeMotorAxesStep(specOf(scene.boards[static_cast<size_t>(axis)]), o.sweep));
  w.add(makeRearCameraStep(specOf(scene.boards[static_cast<size_t>(rear)]), o.rear_poses));
  w.add(makeProjectorStep(projector_size, o.projector_poses));

  SimCalibrationResult out;
  Driver d(rig, o);
  if (o.intrinsics) {
    d.hideBoards();
    d.moveTo({0.0, 0.0});
    const int poses = static_cast<int>(intr_board.poses.size());
    d.run(
        w, true, false, [&](int k) { rig.setBoardPose(intr, k % poses); }, poses, &out);
  }
  d.hideBoards();
  rig.setBoardPose(axis, 0);
  d.run(
      w, true, false, [](int) {}, 60, &out);
  d.hideBoards();
  const int rear_poses = static_cast<int>(scene.boards[static_cast<size_t>(rear)].poses.size());
  d.run(
      w, true, true, [&](int k) { rig.setBoardPose(rear, k % rear_poses); },
      static_cast<int>(o.rear_poses.size()) + 4, &out);
  d.hideBoards();
  d.run(
      w, true, false, [](int) {}, static_cast<int>(2 * o.projector_poses.size()) + 4, &out);
  d.dark();
  d.moveTo({0.0, 0.0});

  out.rig = w.rig();
  out.rig.source = "calibrated on the virtual rig (scene " + scene.name + ")";
  out.reports = w.reports();
  out.errors = compareRigs(out.rig, rig.truth());
  if (o.keep_captures) out.wizard = wizard;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

CameraProjectorPair trueFrontColorAndProjector(const RigCalibration& truth) {
  CameraProjectorPair p;
  p.camera = truth.front.color;
  p.projector = truth.projector;
  p.camera_from_projector = truth.front.color_from_depth * truth.front_from_projector;
  return p;
}

SimGrayCodeResult calibrateGrayCodeOnVirtualRig(VirtualRig& rig, const SimGrayCodeOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const SceneDescription& scene = rig.scene();
  const int board = boardIndex(scene, o.board);
  const Board& b = scene.boards[static_cast<size_t>(board)];
  const int available = static_cast<int>(b.poses.size());
  if (o.poses < 0 || o.poses > available)
    throw InvalidInput("Gray code on the virtual rig: " + std::to_string(o.poses) +
                       " poses asked, board '" + b.name + "' of scene '" + scene.name + "' has " +
                       std::to_string(available));
  GrayCodeStepOptions so;
  so.calibration.board = specOf(b);
  so.calibration.projector = rig.projector().resolution();
  so.calibration.camera = o.camera;
  so.poses_needed = o.poses > 0 ? o.poses : available;
  so.latency_s = o.latency_s;
  GrayCodeProjectorStep step(
      rig.projector(), rig.front(), rig.clock(), [&rig](double s) { rig.advance(s); }, so);
  if (o.on_pose) step.setPoseObserver(o.on_pose);

  SimCalibrationOptions unused;
  Driver d(rig, unused);
  d.hideBoards();
  d.dark();
  d.moveTo(o.platform);
  SimGrayCodeResult out;
  std::string refusals;
  for (int k = 0; k < available && !step.readyToSolve(); ++k) {
    rig.setBoardPose(board, k);
    const CaptureVerdict v = step.capture({});
    ++out.captures;
    if (!v.accepted) {
      ++out.rejected;
      refusals += (refusals.empty() ? "" : "; ") + v.reason;
    }
    if (o.on_capture) o.on_capture(step, v);
  }
  d.hideBoards();
  if (!step.readyToSolve())
    throw InvalidInput(
        "Gray code on the virtual rig: only " + std::to_string(step.progress().accepted) + " of " +
        std::to_string(step.progress().needed) + " board poses passed the checks: " + refusals);
  RigCalibration calibrated = nominalRig(rig.truth());
  if (o.camera) calibrated.front.color = *o.camera;
  out.report = step.solve(&calibrated);
  out.calibration = step.result();
  out.truth = trueFrontColorAndProjector(rig.truth());
  CameraProjectorPair est;
  est.camera = out.calibration.camera;
  est.projector = out.calibration.projector;
  est.camera_from_projector = out.calibration.camera_from_projector;
  out.errors = compareCameraProjector(est, out.truth);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace air::sim
