#include "runner/sim_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "ports/device_ports.hpp"
#include "runner/sim_run.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/world.hpp"

namespace air::sim {

namespace {

constexpr double kDeg = M_PI / 180.0;

/// Advances the rig until its servos settle (bounded), feeding the motor track.
void settle(VirtualRig& rig, MotorTrack& motors) {
  for (int i = 0; i < 200; ++i) {
    const MotorReading r = rig.motors().read();
    motors.push(r);
    if (!r.moving) return;
    rig.advance(0.02);
  }
}

/// A person whose eye is at `eye` (the user of the `tracked` row), facing `faces` (the rear
/// camera): the head's axis eye_forward behind the eye, their feet on the floor `eye_height`
/// below it (a seated user is modelled as a shorter person).
Person userAt(const Eigen::Vector3d& eye, double eye_height, const Eigen::Vector3d& up,
              const Eigen::Vector3d& faces, const std::string& material) {
  Person p;
  p.name = "evaluation_user";
  p.eye_below_top = 0.11;
  p.height = eye_height + p.eye_below_top;
  Eigen::Vector3d forward = faces - eye;
  forward -= forward.dot(up) * up;
  forward = forward.norm() > 1e-9 ? forward.normalized() : Eigen::Vector3d::Zero();
  p.path = {eye - up * (p.height - p.eye_below_top) - p.eye_forward * forward};
  p.speed = 0.0;
  p.material = material;
  return p;
}

struct SceneRun {
  FrameOutput out;
  cv::Mat view;
  double eye_error = 0.0;
};

}  // namespace

FramePipelineOptions evalPipelineOptions() {
  FramePipelineOptions o;
  o.content_options.checker.margin_squares = 2.0;
  return o;
}

std::vector<EvalEye> defaultEvalEyes() {
  return {{"behind", 0.0, 0.0, 0.0},
          {"right", 0.6, 0.0, 0.0},
          {"left", -0.6, 0.0, 0.0},
          {"seated", 0.0, 0.4, 0.6}};
}

EvalEye evalEyeFromString(const std::string& name) {
  for (const EvalEye& e : defaultEvalEyes())
    if (e.name == name) return e;
  throw InvalidInput("unknown evaluation eye '" + name + "' (known: behind, right, left, seated)");
}

int EvalRecord::reachableCount() const {
  return static_cast<int>(std::count(reachable.begin(), reachable.end(), true));
}

std::vector<bool> reachableCorners(VirtualRig& rig, const Eigen::Isometry3d& world_from_eye,
                                   const PinholeCamera& eye_camera,
                                   const std::vector<cv::Point2f>& base, double ring_px) {
  const PinholeCamera& projector = rig.truth().projector;
  const Eigen::Isometry3d world_from_projector =
      rig.trueWorldFromFront() * rig.truth().front_from_projector;
  const Eigen::Isometry3d projector_from_world = world_from_projector.inverse();
  const Eigen::Vector3f projector_centre = world_from_projector.translation().cast<float>();
  // Every point the detector reads: a square of half-side ring_px about the corner (its saddle
  // arms reach diagonally, its subpixel window is square), sampled every 1.5 px or finer, so a
  // shadow band thinner than the window is not slipped between samples (8 points on a ring
  // missed the bands beside the real-geometry scenes' ledges).
  const int per_side =
      ring_px > 0.0 ? std::min(33, 2 * static_cast<int>(std::ceil(ring_px / 1.5)) + 1) : 1;
  const auto samples = static_cast<std::size_t>(per_side) * static_cast<std::size_t>(per_side);
  std::vector<Ray> rays;
  rays.reserve(base.size() * samples);
  const double start = per_side > 1 ? -ring_px : 0.0;
  const double step = per_side > 1 ? 2.0 * ring_px / (per_side - 1) : 0.0;
  for (const cv::Point2f& c : base)
    for (int iy = 0; iy < per_side; ++iy)
      for (int ix = 0; ix < per_side; ++ix) {
        const Eigen::Vector2d px(double(c.x) + start + step * ix, double(c.y) + start + step * iy);
        Ray ray;
        ray.origin = world_from_eye.translation().cast<float>();
        ray.tnear = 0.2f;  // as the observer: the eye sees past its own head
        ray.direction =
            (world_from_eye.linear() * eye_camera.unproject(px, 1.0)).normalized().cast<float>();
        rays.push_back(ray);
      }
  std::vector<Hit> hits(rays.size());
  World& world = rig.world();
  world.intersectGeometry(rays.data(), hits.data(), rays.size());
  // From each surface point back to the projector: blocked, or outside its image?
  std::vector<Ray> to_projector(rays.size());
  std::vector<std::uint8_t> inside(rays.size(), 0);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (!hits[i].valid) continue;
    const Eigen::Vector3d q = projector_from_world * hits[i].point.cast<double>();
    if (q.z() <= 0.0) continue;
    const Eigen::Vector2d uv = projector.project(q);
    inside[i] =
        uv.x() >= 0.0 && uv.y() >= 0.0 && uv.x() < projector.width && uv.y() < projector.height;
    const Eigen::Vector3f d = projector_centre - hits[i].point;
    to_projector[i].origin = hits[i].point + 1e-4f * hits[i].normal;
    to_projector[i].direction = d;
    to_projector[i].tfar = 1.0f - 1e-4f;
  }
  std::vector<std::uint8_t> blocked(rays.size(), 1);
  world.occluded(to_projector.data(), blocked.data(), to_projector.size());
  std::vector<bool> out(base.size(), true);
  for (std::size_t i = 0; i < rays.size(); ++i)
    if (!hits[i].valid || !inside[i] || blocked[i]) out[i / samples] = false;
  return out;
}

const char* toString(EvalMethod m) {
  switch (m) {
    case EvalMethod::None:
      return "none";
    case EvalMethod::Raw:
      return "raw";
    case EvalMethod::Filled:
      return "filled";
    case EvalMethod::Fused:
      return "fused";
    case EvalMethod::Tracked:
      return "tracked";
  }
  return "?";
}

EvalMethod evalMethodFromString(const std::string& name) {
  for (EvalMethod m : {EvalMethod::None, EvalMethod::Raw, EvalMethod::Filled, EvalMethod::Fused,
                       EvalMethod::Tracked})
    if (name == toString(m)) return m;
  throw InvalidInput("unknown evaluation method '" + name +
                     "' (known: none, raw, filled, fused, tracked)");
}

std::vector<EvalRecord> runEvaluation(const EvalOptions& options) {
  if (options.scenes.empty() || options.methods.empty())
    throw InvalidInput("evaluation: no scenes or no methods to run");
  if (options.warmup_frames < 0 || options.tracking_frames < 1)
    throw InvalidInput("evaluation: warmup_frames must be >= 0 and tracking_frames >= 1");
  if (const std::string why = options.corners.invalidReason(); !why.empty())
    throw InvalidInput("evaluation corner search." + why);

  if (options.eyes.empty()) throw InvalidInput("evaluation: no eyes to evaluate from");
  // The base geometry, from the flat wall with the true rig: the eyes, the observer camera, the
  // virtual screen (fitted from the first eye), and where each eye should see the corners.
  const SceneDescription base_scene =
      loadScene(options.scenes.front() == "eval_flat_wall" ? options.scenes.front()
                                                           : std::string("eval_flat_wall"));
  const Eigen::Vector3d scene_eye = base_scene.observer.eye;
  const Eigen::Vector3d up = base_scene.truth.world_up;
  Eigen::Vector3d ahead = base_scene.observer.target - scene_eye;
  ahead -= ahead.dot(up) * up;
  ahead.normalize();
  const Eigen::Vector3d right = ahead.cross(up).normalized();  // the view's right
  struct EyePlace {
    EvalEye eye;
    Eigen::Vector3d position;
    Eigen::Isometry3d world_from_eye;
    std::vector<cv::Point2f> base;
  };
  std::vector<EyePlace> eyes;
  for (const EvalEye& e : options.eyes) {
    EyePlace place;
    place.eye = e;
    place.position = scene_eye + e.side * right - e.down * up + e.ahead * ahead;
    place.world_from_eye = lookAt(place.position, base_scene.observer.target);
    eyes.push_back(place);
  }
  // The standing user's feet (tracked rows): the paper's eye 1.64 m above the floor.
  const double standing_eye_height = 1.64;
  const double fov_deg =
      2.0 * std::atan(0.5 * base_scene.observer.camera.width / base_scene.observer.camera.fx) /
      kDeg;
  const PinholeCamera observer =
      PinholeCamera::fromFov(options.observer_width, options.observer_height, fov_deg);

  FramePipelineOptions fit_options = options.pipeline;
  fit_options.fixed_eye = eyes.front().position;
  fit_options.content = ContentKind::Checker;
  fit_options.fixed_screen.reset();
  VirtualScreen screen;
  {
    VirtualRig rig(base_scene, options.seed);
    rig.setColorEnabled(false, false);
    rig.setInfraredEnabled(false, false);
    FramePipeline pipeline(rig.truth(), fit_options, makeCorrectionRenderer(false));
    MotorTrack motors;
    motors.push(rig.motors().read());
    const std::optional<RgbdFrame> front = rig.front().grab();
    motors.push(rig.motors().read());
    const FrameOutput out = pipeline.process(*front, motors, nullptr, front->depth_time);
    if (!out.status.empty())
      throw InvalidInput("evaluation: the flat wall gives no projection: " + out.status);
    screen = out.screen;
    for (EyePlace& place : eyes) {
      const Eigen::Isometry3d eye_from_world = place.world_from_eye.inverse();
      for (const Eigen::Vector3d& c : out.checker_corners) {
        const Eigen::Vector3d q = eye_from_world * c;
        if (q.z() <= 0.0)
          throw InvalidInput("evaluation: the screen is behind the eye '" + place.eye.name + "'");
        const Eigen::Vector2d px = observer.project(q);
        place.base.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
      }
    }
  }
  CornerSearchOptions corner_options = options.corners;
  corner_options.inner_cols = options.pipeline.content_options.checker.inner_cols;
  corner_options.inner_rows = options.pipeline.content_options.checker.inner_rows;

  std::vector<std::pair<std::string, const RigCalibration*>> rigs;
  if (options.calibrated) rigs.emplace_back("calibrated", &*options.calibrated);
  if (options.baseline) rigs.emplace_back("baseline", &*options.baseline);
  const bool with_true = options.true_rig || !options.calibrated;

  std::vector<EvalRecord> records;
  const std::size_t total = (rigs.size() + (with_true ? 1 : 0)) * options.scenes.size() *
                            eyes.size() * options.methods.size();
  for (const std::string& scene_name : options.scenes) {
    const SceneDescription scene_file = loadScene(scene_name);
    std::vector<std::pair<std::string, const RigCalibration*>> these = rigs;
    if (with_true) these.emplace_back("true", &scene_file.truth);
    // A calibrated rig has its own world: its front depth camera's frame at commanded pan =
    // tilt = 0 (the calibration's gauge). The eye and the screen, given in the scene's world,
    // are handed to its pipeline as it perceives that world (believedFromTrueWorld: where its
    // depth camera, with its own lens model, puts what the true one sees; a depth principal
    // point off turns it, up to 0.017 deg over seeds 1-5, which handing them over in the true
    // gauge counted against the correction); the true rig's world is the scene's own. Once per
    // scene and rig, for every eye and method.
    std::vector<Eigen::Isometry3d> handovers;
    handovers.reserve(these.size());
    for (const auto& [rig_name, believed] : these)
      handovers.push_back(rig_name != "true" ? believedFromScene(*believed, scene_file.truth)
                                             : Eigen::Isometry3d::Identity());
    for (const EyePlace& place : eyes) {
      const Eigen::Vector3d& eye = place.position;
      const Eigen::Isometry3d& world_from_eye = place.world_from_eye;
      const std::vector<cv::Point2f>& base = place.base;
      for (std::size_t which = 0; which < these.size(); ++which) {
        const std::string& rig_name = these[which].first;
        const RigCalibration* believed = these[which].second;
        const Eigen::Isometry3d& believed_from_scene = handovers[which];
        for (const EvalMethod method : options.methods) {
          SceneDescription scene = scene_file;
          const bool tracked = method == EvalMethod::Tracked;
          if (tracked) {
            scene.materials.push_back(Material{});
            scene.materials.back().name = "evaluation_user_skin";
            scene.materials.back().albedo = Eigen::Vector3f(0.55f, 0.42f, 0.36f);
            scene.people.push_back(
                userAt(eye, standing_eye_height - place.eye.down, scene.truth.world_up,
                       scene.truth.world_from_rear.translation(), "evaluation_user_skin"));
            scene.people.back().shaped = scene.imperfections.person_bodies;
          }
          VirtualScreen believed_screen = screen;
          believed_screen.lower_left = believed_from_scene * screen.lower_left;
          believed_screen.lower_right = believed_from_scene * screen.lower_right;
          believed_screen.upper_left = believed_from_scene * screen.upper_left;
          FramePipelineOptions po = options.pipeline;
          po.content = ContentKind::Checker;
          po.fixed_screen = believed_screen;
          po.correct = method != EvalMethod::None;
          po.surface.fill = method != EvalMethod::Raw;
          po.surface.fusion = method == EvalMethod::Fused;
          if (tracked)
            po.fixed_eye.reset();
          else
            po.fixed_eye = believed_from_scene * eye;
          po.apply_fade = false;  // the figure is geometric; a fading image is not what is measured

          VirtualRig rig(scene, options.seed);
          rig.setColorEnabled(false, false);
          rig.setInfraredEnabled(false, false);
          rig.setObserver(world_from_eye, observer);
          FramePipeline pipeline(*believed, po, makeCorrectionRenderer(false));
          MotorTrack motors;

          if (method == EvalMethod::Fused) {
            // Views from other pan angles, then back to the evaluation pose.
            for (const double pan : options.fusion_pans_deg) {
              rig.motors().command(pan * kDeg, 0.0);
              settle(rig, motors);
              for (int k = 0; k < 2; ++k) {
                const std::optional<RgbdFrame> f = rig.front().grab();
                motors.push(rig.motors().read());
                pipeline.process(*f, motors, nullptr, f->depth_time);
              }
            }
            rig.motors().command(0.0, 0.0);
            settle(rig, motors);
          }
          if (tracked) {
            // The background is learned from the same room without the user.
            VirtualRig empty(scene_file, options.seed + 1);
            empty.setColorEnabled(false, false);
            empty.setInfraredEnabled(false, false);
            for (int k = 0; k < pipeline.options().head.background.learning_frames + 2; ++k)
              pipeline.learnBackground(*empty.rear().grab());
          }
          const int frames = options.warmup_frames + 1 + (tracked ? options.tracking_frames : 0);
          SceneRun run;
          for (int k = 0; k < frames; ++k) {
            motors.push(rig.motors().read());
            const std::optional<RgbdFrame> front = rig.front().grab();
            motors.push(rig.motors().read());
            std::optional<RgbdFrame> rear;
            if (tracked) rear = rig.rear().grab();
            run.out = pipeline.process(*front, motors, rear ? &*rear : nullptr, front->depth_time);
          }
          rig.projector().show(run.out.projector_image, rig.now());
          run.view = rig.renderObserver();
          if (tracked) run.eye_error = (run.out.eye - believed_from_scene * eye).norm();

          EvalRecord rec;
          rec.rig = rig_name;
          rec.method = method;
          rec.scene = scene_file.name;
          rec.eye = place.eye.name;
          rec.observer_view = run.view;
          rec.base = base;
          rec.measured = measureCorners(run.view, base, corner_options);
          // Where the corner detector looks (within 0.2 squares: its saddle arms and subpixel
          // window) and a margin for its refinement.
          const double square = base.size() > 1 ? cv::norm(base[1] - base[0]) : 0.0;
          rec.reachable = reachableCorners(rig, world_from_eye, observer, base, 0.25 * square);
          rec.dislocation = cornerDislocation(base, rec.measured, rec.reachable);
          rec.eye_error_m = run.eye_error;
          rec.status = run.out.status;
          records.push_back(std::move(rec));
          if (options.on_progress)
            options.on_progress(records.size(), total,
                                scene_file.name + " / " + place.eye.name + " eye / " +
                                    toString(method) + " / " + rig_name);
        }
      }
    }
  }
  return records;
}

}  // namespace air::sim
