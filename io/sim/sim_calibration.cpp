#include "sim/sim_calibration.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <utility>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "sim/virtual_servo.hpp"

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
  explicit Driver(VirtualRig& rig) : rig_(rig) {}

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
    rear_only_ = rear && !front;
    return in;
  }

  const RgbdFrame& lastFront() const { return front_; }
  /// The frame the last capture's detections are drawn on: the front one, or the rear one for a
  /// capture of the rear camera alone.
  const RgbdFrame& lastSeen() const { return rear_only_ ? rear_ : front_; }

 private:
  VirtualRig& rig_;
  RgbdFrame front_;
  RgbdFrame rear_;
  bool rear_only_ = false;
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

RigCalibration nominalRig(VirtualRig& rig) {
  RigCalibration r;
  r.front = rig.front().intrinsics();  // factory models of the RGB-D cameras
  r.rear = rig.rear().intrinsics();
  const cv::Size projector = rig.projector().resolution();
  r.projector = PinholeCamera::fromFov(projector.width, projector.height, 40.0);
  // The chain order is how the platform was built: known to whoever assembled it.
  r.motors.order = rig.truth().motors.order;
  r.world_from_rear = poseFromRotationVector({0.0, kPi, 0.0}, {0.0, 0.15, -0.05});
  r.world_up = Eigen::Vector3d(0.0, -1.0, 0.0);
  r.source = "nominal (before calibration)";
  return r;
}

/// One step of the plan: how the scene is set up when the step begins, what is done before
/// capture k, which cameras it needs, and how many attempts it may take.
struct SimCalibrationSession::StepPlan {
  std::function<void()> setup;
  std::function<void(int)> before;
  bool front = true;
  bool rear = false;
  int max_attempts = 1;
};

struct SimCalibrationSession::Impl {
  Impl(VirtualRig& r, SimCalibrationOptions opt) : rig(r), o(std::move(opt)), driver(rig) {}
  VirtualRig& rig;
  SimCalibrationOptions o;
  Driver driver;
  std::shared_ptr<CalibrationWizard> wizard;
  std::vector<StepPlan> plans;
  SimCalibrationResult out;
  int attempts = 0;
  bool prepared = false;
  bool solved = false;
  StepReport pending;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  const GrayCodeProjectorStep* graycode = nullptr;
  RigCalibration start_rig;  // before the first step
};

SimCalibrationSession::SimCalibrationSession(VirtualRig& rig, const SimCalibrationOptions& o)
    : impl_(std::make_unique<Impl>(rig, o)) {
  Impl& m = *impl_;
  const SceneDescription& scene = rig.scene();
  if (o.graycode_only) {
    addGrayCodeOnly();
    return;
  }
  const int intr = o.intrinsics ? boardIndex(scene, o.intrinsics_board) : -1;
  const int axis = boardIndex(scene, o.axis_board);
  const int rear = boardIndex(scene, o.rear_board);

  RigCalibration start_rig = nominalRig(rig);
  m.start_rig = start_rig;
  m.wizard = std::make_shared<CalibrationWizard>(start_rig);
  CalibrationWizard& w = *m.wizard;
  const cv::Size projector_size = rig.projector().resolution();
  Driver& d = m.driver;
  VirtualRig* r = &rig;
  if (o.intrinsics) {
    // Each RGB-D camera: its colour lens from the board's poses, then its depth camera and
    // color_from_depth from the same poses seen in both images.
    const int rear_intr = boardIndex(scene, o.rear_intrinsics_board);
    bool has_depth_board = false;
    for (const Board& b : scene.boards) has_depth_board |= b.name == o.depth_board;
    for (const bool front : {true, false}) {
      const int board = front ? intr : rear_intr;
      const Board& b = scene.boards[static_cast<size_t>(board)];
      const int poses = static_cast<int>(b.poses.size());
      // The front depth step also holds the board farther (the depth board's poses, the same
      // print), where the scene has them: its depth correction needs distances over the range.
      const int far = front && has_depth_board ? boardIndex(scene, o.depth_board) : -1;
      const int far_poses =
          far >= 0 ? static_cast<int>(scene.boards[static_cast<size_t>(far)].poses.size()) : 0;
      const auto same = [](const BoardSpec& x, const BoardSpec& y) {
        return x.cols == y.cols && x.rows == y.rows && std::abs(x.square - y.square) < 1e-9;
      };
      if (far >= 0 && !same(specOf(scene.boards[static_cast<size_t>(far)]), specOf(b)))
        throw InvalidInput("calibration: scene '" + scene.name + "': board '" + o.depth_board +
                           "' must be the same print as '" + b.name + "' (its square size)");
      const WhichCamera which = front ? WhichCamera::FrontColor : WhichCamera::RearColor;
      w.add(makeIntrinsicsStep(which, specOf(b), poses - 2));
      // The range bias is a time-of-flight camera's (its wiggling period, which the device model
      // gives, not the scene's truth); a structured-light camera has none.
      DepthColorOptions depth_options;
      const SensorConfig& sensor = front ? scene.front_sensor : scene.rear_sensor;
      if (sensor.model != DepthModel::KinectV2) depth_options.correction_period_m = 0.0;
      w.add(makeDepthColorStep(which, specOf(b), poses - 4 + std::max(0, far_poses - 2), {},
                               depth_options));
      m.plans.push_back({[&d] {
                           d.hideBoards();
                           d.moveTo({0.0, 0.0});
                         },
                         [r, board, poses](int k) { r->setBoardPose(board, k % poses); }, front,
                         !front, poses});
      m.plans.push_back({[&d] {
                           d.hideBoards();
                           d.moveTo({0.0, 0.0});
                         },
                         [r, board, poses, far, far_poses](int k) {
                           const int all = poses + far_poses;
                           const int i = k % all;
                           if (i < poses) {
                             if (far >= 0) r->setBoardPose(far, -1);
                             r->setBoardPose(board, i);
                           } else {
                             r->setBoardPose(board, -1);
                             r->setBoardPose(far, i - poses);
                           }
                         },
                         front, !front, poses + far_poses});
    }
  }
  w.add(makeMotorAxesStep(specOf(scene.boards[static_cast<size_t>(axis)]), o.sweep));
  m.plans.push_back({[&d, r, axis] {
                       d.hideBoards();
                       r->setBoardPose(axis, 0);
                     },
                     [](int) {}, true, false,
                     // the plan's captures and a few refused (60 for the default plan)
                     static_cast<int>(o.sweep.poses().size()) + 14});
  w.add(makeServoLagStep(specOf(scene.boards[static_cast<size_t>(axis)]), o.servo_lag));
  const int lag_captures = 2 * (2 + 2 * o.servo_lag.frames_per_move);
  m.plans.push_back({[&d, r, axis] {
                       d.hideBoards();
                       r->setBoardPose(axis, 0);
                     },
                     [](int) {}, true, false, lag_captures + 4});
  w.add(makeRearCameraStep(specOf(scene.boards[static_cast<size_t>(rear)]), o.rear_poses));
  const int rear_poses = static_cast<int>(scene.boards[static_cast<size_t>(rear)].poses.size());
  m.plans.push_back({[&d] { d.hideBoards(); },
                     [r, rear, rear_poses](int k) { r->setBoardPose(rear, k % rear_poses); }, true,
                     true, static_cast<int>(o.rear_poses.size()) + 4});
  w.add(makeProjectorStep(projector_size, o.projector_poses));
  m.plans.push_back({[&d] { d.hideBoards(); }, [](int) {}, true, false,
                     static_cast<int>(4 * o.projector_poses.size()) + 4});
  m.plans.front().setup();
}

void SimCalibrationSession::addGrayCodeOnly() {
  Impl& m = *impl_;
  VirtualRig* r = &m.rig;
  const SceneDescription& scene = r->scene();
  const int board = boardIndex(scene, m.o.graycode_board);
  const Board& b = scene.boards[static_cast<size_t>(board)];
  RigCalibration start_rig = m.o.start ? *m.o.start : nominalRig(*r);
  m.start_rig = start_rig;
  m.wizard = std::make_shared<CalibrationWizard>(start_rig);
  GrayCodeStepOptions so;
  so.calibration.board = specOf(b);
  so.calibration.projector = r->projector().resolution();
  // A calibrated colour camera (`start`) is kept fixed; a factory model is not trusted: the
  // camera is calibrated from the same poses with the projector.
  if (m.o.start) so.calibration.camera = start_rig.front.color;
  const int poses = static_cast<int>(b.poses.size());
  so.poses_needed = std::max(3, poses - 2);
  so.latency_s = 0.05;
  auto step = std::make_unique<GrayCodeProjectorStep>(
      r->projector(), r->front(), r->clock(), [r](double s) { r->advance(s); }, so);
  if (m.o.on_graycode_pose) step->setPoseObserver(m.o.on_graycode_pose);
  m.graycode = step.get();
  m.wizard->add(std::move(step));
  Driver& d = m.driver;
  m.plans.push_back({[&d] {
                       d.hideBoards();
                       d.dark();
                       d.moveTo({0.0, 0.0});
                     },
                     [r, board, poses](int k) { r->setBoardPose(board, k % poses); }, false, false,
                     poses});
  m.plans.front().setup();
}

const GrayCodeProjectorStep* SimCalibrationSession::graycodeStep() const {
  return impl_->graycode;
}

SimCalibrationSession::~SimCalibrationSession() = default;

CalibrationWizard& SimCalibrationSession::wizard() {
  return *impl_->wizard;
}
const CalibrationWizard& SimCalibrationSession::wizard() const {
  return *impl_->wizard;
}
bool SimCalibrationSession::finished() const {
  return impl_->wizard->finished();
}
bool SimCalibrationSession::solved() const {
  return impl_->solved;
}
const StepReport& SimCalibrationSession::pendingReport() const {
  return impl_->pending;
}
const RgbdFrame& SimCalibrationSession::lastFront() const {
  return impl_->driver.lastFront();
}
const RgbdFrame& SimCalibrationSession::lastSeen() const {
  return impl_->driver.lastSeen();
}
int SimCalibrationSession::attempts() const {
  return impl_->attempts;
}
int SimCalibrationSession::maxAttempts() const {
  return finished() ? 0 : impl_->plans.at(impl_->wizard->stepIndex()).max_attempts;
}

void SimCalibrationSession::prepareCapture() {
  Impl& m = *impl_;
  if (finished()) throw InvalidInput("calibration: every step is done");
  WizardStep& step = m.wizard->current();
  m.plans.at(m.wizard->stepIndex()).before(step.progress().accepted + step.progress().rejected);
  if (const auto pose = step.requestedPose()) {
    if (step.waitsForPose())
      m.driver.moveTo(*pose);
    else
      m.rig.motors().command(pose->pan, pose->tilt, step.requestedSpeed());  // captured moving
  }
  m.driver.dark(step.patternToShow());
  m.prepared = true;
}

CaptureVerdict SimCalibrationSession::capture() {
  Impl& m = *impl_;
  if (finished()) throw InvalidInput("calibration: every step is done");
  WizardStep& step = m.wizard->current();
  if (m.attempts >= maxAttempts())
    throw InvalidInput("calibration step '" + step.id() + "': only " +
                       std::to_string(step.progress().accepted) + " of " +
                       std::to_string(step.progress().needed) + " captures passed the checks");
  if (!m.prepared) prepareCapture();
  const StepPlan& plan = m.plans.at(m.wizard->stepIndex());
  CaptureVerdict v = m.wizard->capture(m.driver.grab(plan.front, plan.rear));
  m.prepared = false;
  ++m.out.captures;
  if (!v.accepted) ++m.out.rejected;
  if (m.o.on_capture) m.o.on_capture(step, v);
  ++m.attempts;
  return v;
}

const StepReport& SimCalibrationSession::solve() {
  Impl& m = *impl_;
  if (m.o.keep_captures) m.out.rig_before_step.push_back(m.wizard->rig());
  const auto t0 = std::chrono::steady_clock::now();
  m.pending = m.wizard->solve();  // throws InvalidInput on refusal, the rig untouched
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.out.solve_seconds.emplace_back(m.wizard->current().id(), secs);
  if (m.o.on_step) m.o.on_step(m.pending);
  m.solved = true;
  return m.pending;
}

void SimCalibrationSession::accept() {
  Impl& m = *impl_;
  m.wizard->accept();
  m.solved = false;
  m.attempts = 0;
  m.prepared = false;
  if (finished()) {
    m.driver.dark();
    m.driver.moveTo({0.0, 0.0});
  } else {
    m.plans.at(m.wizard->stepIndex()).setup();
  }
}

void SimCalibrationSession::redo() {
  Impl& m = *impl_;
  m.wizard->redo();
  if (m.solved && m.o.keep_captures && !m.out.rig_before_step.empty())
    m.out.rig_before_step.pop_back();
  m.solved = false;
  m.attempts = 0;
  m.prepared = false;
  if (!finished()) m.plans.at(m.wizard->stepIndex()).setup();
}

bool SimCalibrationSession::tick() {
  if (finished()) return false;
  if (solved()) {
    accept();
  } else if (wizard().current().readyToSolve()) {
    solve();
  } else {
    capture();
  }
  return true;
}

SimCalibrationResult SimCalibrationSession::result() const {
  const Impl& m = *impl_;
  SimCalibrationResult out = m.out;
  out.rig = m.wizard->rig();
  out.factory = m.start_rig;
  out.rig.source = "calibrated on the virtual rig (scene " + m.rig.scene().name + ")";
  out.reports = m.wizard->reports();
  out.errors = compareRigs(out.rig, m.rig.truth());
  // The believed angle at full speed, against the true servos (no camera sees it).
  const ServoConfig servos = activeServoConfig(m.rig.scene());
  out.errors.pan_believed_full_speed_deg = believedAngleErrorDeg(servos, out.rig.motors.pan, 25.0);
  out.errors.tilt_believed_full_speed_deg =
      believedAngleErrorDeg(servos, out.rig.motors.tilt, 15.0);
  if (m.o.keep_captures) out.wizard = m.wizard;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - m.start).count();
  return out;
}

SimCalibrationResult calibrateVirtualRig(VirtualRig& rig, const SimCalibrationOptions& o) {
  SimCalibrationSession session(rig, o);
  while (session.tick()) {
  }
  return session.result();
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

  Driver d(rig);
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
  RigCalibration calibrated = nominalRig(rig);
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
