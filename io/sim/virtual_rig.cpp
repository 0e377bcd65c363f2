#include "sim/virtual_rig.hpp"

#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "sim/color_imaging.hpp"
#include "sim/color_renderer.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/factory_models.hpp"
#include "sim/noise_hash.hpp"
#include "sim/projector_light.hpp"
#include "sim/virtual_servo.hpp"
#include "sim/world.hpp"

namespace air::sim {

namespace {

// NoiseStream ids: each sensor draws its own random numbers.
constexpr std::uint64_t kFrontDepthStream = 1;
constexpr std::uint64_t kFrontColorStream = 2;
constexpr std::uint64_t kRearDepthStream = 3;
constexpr std::uint64_t kRearColorStream = 4;

// Hobby pan/tilt brackets: a pan servo turns about +-170 deg before its stops, a tilt bracket
// about +-60 deg before the platform hits its base.
constexpr double kPanLimit = degToRad(170.0);
constexpr double kTiltLimit = degToRad(60.0);

/// The camera's depth model with the scene's systematic errors (those it turned off taken out);
/// an ideal model has none.
DepthSensorModel depthModel(const SensorConfig& config, const Imperfections& imperfections) {
  DepthSensorModel m = DepthSensorModel::forModel(config.model);
  if (m.model != DepthModel::Ideal) m.errors = imperfections.activeDepthErrors();
  return m;
}

std::string sizeText(const PinholeCamera& c) {
  return std::to_string(c.width) + "x" + std::to_string(c.height);
}

}  // namespace

struct VirtualRig::Impl {
  class Camera;
  class Drive;
  class Projector;

  Impl(SceneDescription s, std::uint64_t seed);

  /// Moves world, servos and projector image to time t. Caller holds `mutex`.
  void moveTo(Timestamp t);
  void applyShows(Timestamp t);
  /// The light of the image shown now, linearised and blurred: made only when a colour image
  /// is rendered (the depth-only live loop never pays for it).
  const ProjectorLight* litLight();
  /// Where the platform truly is (commanded units): lag, dead band and backlash included.
  PanTilt servoAt(Timestamp t) const { return {pan.truePosition(t), tilt.truePosition(t)}; }
  std::string sceneTag() const { return "(scene " + scene.name + ")"; }

  SceneDescription scene;
  std::uint64_t seed;
  World world;
  ManualClock clock;
  mutable std::mutex mutex;

  PanTiltLimits limits;
  VirtualServo pan;
  VirtualServo tilt;

  ProjectorLight light;
  bool light_stale = false;                            // `shown` changed since light.setImage()
  cv::Mat shown;                                       // what the projector shows now (BGR)
  std::vector<std::pair<Timestamp, cv::Mat>> pending;  // shows from a later time, sorted

  Eigen::Isometry3d world_from_observer = Eigen::Isometry3d::Identity();
  std::unique_ptr<ColorRenderer> observer;

  std::unique_ptr<Camera> front;
  std::unique_ptr<Camera> rear;
  std::unique_ptr<Drive> drive;
  std::unique_ptr<Projector> projector;
};

class VirtualRig::Impl::Camera final : public RgbdSource {
 public:
  /// Renders with the truth `intrinsics`; reports `reported` (its factory model).
  Camera(Impl& rig, bool is_front, const SensorConfig& config, const RgbdIntrinsics& intrinsics,
         const RgbdIntrinsics& reported, std::uint64_t depth_stream, std::uint64_t color_stream)
      : rig_(rig),
        is_front_(is_front),
        config_(config),
        intrinsics_(intrinsics),
        reported_(reported),
        model_(depthModel(config, rig.scene.imperfections)),
        depth_(model_, intrinsics.depth, config.noise_scale,
               NoiseStream(rig.seed, depth_stream, DepthRenderer::kUnitFrame)),
        depth_stream_(depth_stream),
        color_stream_(color_stream) {
    if (intrinsics.color.width > 0) color_ = std::make_unique<ColorRenderer>(intrinsics.color);
    period_ = config.rate_hz > 0.0 ? fromSeconds(1.0 / config.rate_hz) : fromSeconds(1.0 / 30.0);
  }

  std::string name() const override {
    return std::string("virtual ") + (is_front_ ? "front " : "rear ") + model_.displayName() + " " +
           rig_.sceneTag();
  }
  /// The factory model, never the truth (design.md §6).
  RgbdIntrinsics intrinsics() const override { return reported_; }
  DepthCorrection trueRangeBias() const { return depth_.trueRangeBias(); }

  std::optional<RgbdFrame> grab() override {
    std::lock_guard<std::mutex> lock(rig_.mutex);
    // The next frame slot of this camera at or after now (frames are never stamped in the past).
    const Timestamp now = rig_.clock.now();
    std::int64_t slot = sequence_ == 0 ? 0 : last_slot_ + 1;
    if (slot * period_ < now) slot = (now + period_ - 1) / period_;
    const Timestamp t = slot * period_;
    if (rig_.clock.now() < t) rig_.clock.set(t);
    rig_.moveTo(t);

    const Eigen::Isometry3d world_from_depth =
        is_front_ ? rig_.scene.truth.motors.worldFromFront(rig_.servoAt(t))
                  : rig_.scene.truth.world_from_rear;
    RgbdFrame frame;
    frame.sequence = sequence_;
    frame.depth_time = t;
    frame.color_time = t;
    frame.depth = depth_.render(rig_.world, world_from_depth,
                                NoiseStream(rig_.seed, depth_stream_, sequence_), toSeconds(t),
                                ir_enabled_ ? &frame.ir : nullptr);
    if (color_ && color_enabled_) {
      const NoiseStream noise(rig_.seed, color_stream_, sequence_);
      ColorRenderOptions options;
      options.ambient = rig_.scene.ambient;
      const Eigen::Isometry3d world_from_color =
          world_from_depth * intrinsics_.color_from_depth.inverse();
      if (rig_.scene.imperfections.color_imaging) {
        color_->renderRadiance(rig_.world, world_from_color, rig_.litLight(), options, radiance_,
                               distance_);
        frame.color =
            formColorImage(radiance_, distance_, intrinsics_.color, config_.color,
                           options.camera_gamma, config_.noise_scale, exposureStreak(t), noise);
      } else {
        options.noise_sigma = rig_.scene.color_noise * std::max(0.0, config_.noise_scale);
        frame.color =
            color_->render(rig_.world, world_from_color, rig_.litLight(), options, &noise);
      }
    }
    last_slot_ = slot;
    ++sequence_;
    return frame;
  }

 private:
  /// The image motion (pixels) over the exposure centred on `t` (the frame's stamp: mid-exposure,
  /// so a frame shows the platform where it was at its stamp): where the principal ray at the
  /// exposure's start lands in the frame at its end. The platform turns only the front camera.
  Eigen::Vector2d exposureStreak(Timestamp t) const {
    if (!is_front_ || config_.color.exposure_s <= 0.0) return Eigen::Vector2d::Zero();
    const Timestamp half = fromSeconds(0.5 * config_.color.exposure_s);
    const auto colorAt = [&](Timestamp when) {
      return rig_.scene.truth.motors.worldFromFront(rig_.servoAt(when)) *
             intrinsics_.color_from_depth.inverse();
    };
    const Eigen::Vector3d ray =
        colorAt(t + half).rotation().transpose() * colorAt(t - half).rotation().col(2);
    if (ray.z() <= 1e-3) return {1e6, 0.0};  // turned by more than 90 deg: all smear
    const PinholeCamera& c = intrinsics_.color;
    return {c.fx * ray.x() / ray.z(), c.fy * ray.y() / ray.z()};
  }

  Impl& rig_;
  bool is_front_;
  SensorConfig config_;
  RgbdIntrinsics intrinsics_;  // the truth: renders
  RgbdIntrinsics reported_;    // the factory model: reported
  DepthSensorModel model_;
  DepthRenderer depth_;
  std::unique_ptr<ColorRenderer> color_;
  std::uint64_t depth_stream_;
  std::uint64_t color_stream_;
  Timestamp period_ = 0;
  std::uint64_t sequence_ = 0;
  std::int64_t last_slot_ = -1;
  cv::Mat radiance_;  // scratch of the colour imaging, reused frame to frame
  cv::Mat distance_;

 public:
  bool color_enabled_ = true;  ///< guarded by rig_.mutex
  bool ir_enabled_ = true;     ///< guarded by rig_.mutex
};

class VirtualRig::Impl::Drive final : public PanTiltDrive {
 public:
  explicit Drive(Impl& rig) : rig_(rig) {}
  std::string name() const override { return "virtual pan/tilt servos " + rig_.sceneTag(); }
  PanTiltLimits limits() const override { return rig_.limits; }
  using PanTiltDrive::command;
  void command(double pan_rad, double tilt_rad, double speed) override {
    if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad) || !std::isfinite(speed) || speed < 0.0)
      throw InvalidInput(name() + ": pan, tilt and speed must be finite, the speed not negative");
    std::lock_guard<std::mutex> lock(rig_.mutex);
    const Timestamp now = rig_.clock.now();
    rig_.pan.command(pan_rad, now, speed);
    rig_.tilt.command(tilt_rad, now, speed);
  }
  /// The angles sent now, in commanded units: what a driver that ramps its commands at the
  /// servos' speed knows (hobby servos report nothing back), never where the platform is.
  MotorReading read() override {
    std::lock_guard<std::mutex> lock(rig_.mutex);
    MotorReading r;
    r.time = rig_.clock.now();
    r.pan = rig_.pan.position(r.time);
    r.tilt = rig_.tilt.position(r.time);
    r.moving = rig_.pan.moving(r.time) || rig_.tilt.moving(r.time);
    r.pan_direction = rig_.pan.direction(r.time);
    r.tilt_direction = rig_.tilt.direction(r.time);
    r.pan_moves = rig_.pan.moves(r.time);
    r.tilt_moves = rig_.tilt.moves(r.time);
    return r;
  }

 private:
  Impl& rig_;
};

class VirtualRig::Impl::Projector final : public ProjectorSink {
 public:
  explicit Projector(Impl& rig) : rig_(rig) {}
  std::string name() const override {
    return "virtual projector " + sizeText(rig_.scene.truth.projector) + " " + rig_.sceneTag();
  }
  cv::Size resolution() const override { return rig_.scene.truth.projector.size(); }
  void show(const cv::Mat& image, Timestamp when) override {
    const cv::Size size = resolution();
    if (image.size() != size || image.depth() != CV_8U ||
        (image.channels() != 3 && image.channels() != 1))
      throw InvalidInput("virtual projector: show() needs an 8-bit BGR image of " +
                         std::to_string(size.width) + "x" + std::to_string(size.height) + ", got " +
                         std::to_string(image.cols) + "x" + std::to_string(image.rows) + " with " +
                         std::to_string(image.channels()) + " channels");
    cv::Mat bgr;
    if (image.channels() == 1)
      cv::merge(std::vector<cv::Mat>{image, image, image}, bgr);
    else
      bgr = image.clone();
    std::lock_guard<std::mutex> lock(rig_.mutex);
    // A show replaces whatever was queued for the same time or later.
    while (!rig_.pending.empty() && rig_.pending.back().first >= when) rig_.pending.pop_back();
    rig_.pending.emplace_back(when, bgr);
    rig_.applyShows(rig_.clock.now());
  }

 private:
  Impl& rig_;
};

VirtualRig::Impl::Impl(SceneDescription s, std::uint64_t seed_value)
    : scene(std::move(s)),
      seed(seed_value),
      world(scene),
      clock(0),
      pan(activeServoConfig(scene), -kPanLimit, kPanLimit, scene.initial_pan, 0,
          mix64(seed_value ^ 11)),
      tilt(activeServoConfig(scene), -kTiltLimit, kTiltLimit, scene.initial_tilt, 0,
           mix64(seed_value ^ 12)),
      light(scene.truth.projector, projectorLightConfig(scene)) {
  const std::string tag = "virtual rig " + sceneTag() + ": ";
  for (const auto& [field, camera] : std::vector<std::pair<const char*, const PinholeCamera*>>{
           {"truth.front.depth", &scene.truth.front.depth},
           {"truth.rear.depth", &scene.truth.rear.depth},
           {"truth.projector", &scene.truth.projector}}) {
    const std::string reason = camera->invalidReason();
    if (!reason.empty()) {
      std::string message = tag;
      message.append(field).append(": ").append(reason);
      throw InvalidInput(message);
    }
  }
  limits.pan_min = -kPanLimit;
  limits.pan_max = kPanLimit;
  limits.tilt_min = -kTiltLimit;
  limits.tilt_max = kTiltLimit;
  limits.max_speed = scene.servos.max_speed;

  shown = cv::Mat(scene.truth.projector.height, scene.truth.projector.width, CV_8UC3,
                  cv::Scalar::all(0));
  world_from_observer = lookAt(scene.observer.eye, scene.observer.target);
  observer = std::make_unique<ColorRenderer>(scene.observer.camera);

  front = std::make_unique<Camera>(*this, true, scene.front_sensor, scene.truth.front,
                                   reportedIntrinsics(scene, seed, FactoryCamera::Front),
                                   kFrontDepthStream, kFrontColorStream);
  rear = std::make_unique<Camera>(*this, false, scene.rear_sensor, scene.truth.rear,
                                  reportedIntrinsics(scene, seed, FactoryCamera::Rear),
                                  kRearDepthStream, kRearColorStream);
  // The perfect calibration's depth correction is each unit's own wiggling.
  scene.truth.front.depth_correction = front->trueRangeBias();
  scene.truth.rear.depth_correction = rear->trueRangeBias();
  drive = std::make_unique<Drive>(*this);
  projector = std::make_unique<Projector>(*this);
  moveTo(0);
}

void VirtualRig::Impl::applyShows(Timestamp t) {
  bool changed = false;
  std::size_t used = 0;
  while (used < pending.size() && pending[used].first <= t) {
    shown = pending[used].second;
    ++used;
    changed = true;
  }
  pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(used));
  if (changed) light_stale = true;
}

const ProjectorLight* VirtualRig::Impl::litLight() {
  if (light_stale) light.setImage(shown);  // linearise and blur once per image shown
  light_stale = false;
  return &light;
}

void VirtualRig::Impl::moveTo(Timestamp t) {
  if (world.time() != toSeconds(t)) world.setTime(toSeconds(t));
  applyShows(t);
  light.setPose(scene.truth.motors.worldFromFront(servoAt(t)) * scene.truth.front_from_projector);
}

VirtualRig::VirtualRig(SceneDescription scene, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(std::move(scene), seed)) {}

VirtualRig::~VirtualRig() = default;

const SceneDescription& VirtualRig::scene() const {
  return impl_->scene;
}
const RigCalibration& VirtualRig::truth() const {
  return impl_->scene.truth;
}
const Clock& VirtualRig::clock() const {
  return impl_->clock;
}
Timestamp VirtualRig::now() const {
  return impl_->clock.now();
}

void VirtualRig::advance(double seconds) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (seconds > 0.0) impl_->clock.advance(fromSeconds(seconds));
  impl_->moveTo(impl_->clock.now());
}

void VirtualRig::setColorEnabled(bool front_color, bool rear_color) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->front->color_enabled_ = front_color;
  impl_->rear->color_enabled_ = rear_color;
}

void VirtualRig::setInfraredEnabled(bool front, bool rear) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->front->ir_enabled_ = front;
  impl_->rear->ir_enabled_ = rear;
}

RgbdSource& VirtualRig::front() {
  return *impl_->front;
}
RgbdSource& VirtualRig::rear() {
  return *impl_->rear;
}
PanTiltDrive& VirtualRig::motors() {
  return *impl_->drive;
}
ProjectorSink& VirtualRig::projector() {
  return *impl_->projector;
}

PanTilt VirtualRig::servoPosition() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->servoAt(impl_->clock.now());
}

Eigen::Isometry3d VirtualRig::trueWorldFromFront() const {
  return truth().motors.worldFromFront(servoPosition());
}

const cv::Mat& VirtualRig::projectedImage() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->applyShows(impl_->clock.now());
  return impl_->shown;
}

cv::Mat VirtualRig::renderObserver() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->moveTo(impl_->clock.now());
  ColorRenderOptions options;
  options.ambient = impl_->scene.ambient;
  options.noise_sigma = 0.0;  // the observer is an ideal camera
  options.near_clip = 0.2f;   // an eye sees past its own head (the person it belongs to)
  return impl_->observer->render(impl_->world, impl_->world_from_observer, impl_->litLight(),
                                 options, nullptr);
}

void VirtualRig::setObserver(const Eigen::Isometry3d& world_from_eye, const PinholeCamera& camera) {
  const std::string reason = camera.invalidReason();
  if (!reason.empty()) throw InvalidInput("virtual rig: observer camera: " + reason);
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->world_from_observer = world_from_eye;
  impl_->observer = std::make_unique<ColorRenderer>(camera);
}

Eigen::Isometry3d VirtualRig::worldFromObserver() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->world_from_observer;
}

void VirtualRig::setBoardPose(int board, int pose) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->world.setBoardPose(board, pose);
}

World& VirtualRig::world() {
  return impl_->world;
}

}  // namespace air::sim
