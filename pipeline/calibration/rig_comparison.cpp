#include "calibration/rig_comparison.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

#include "calibration/motor_axis_calibration.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace {

// A projector's rays (its lens and its rotation into a frame together) against the truth's: RMS
// angle over a 20 x 20 grid of its image, in pixels at the true focal length.
double projectorRaysPx(const PinholeCamera& est, const Eigen::Matrix3d& frame_from_est,
                       const PinholeCamera& truth, const Eigen::Matrix3d& frame_from_truth) {
  double sum = 0.0;
  int n = 0;
  for (double v = 0.025; v < 1.0; v += 0.05)
    for (double u = 0.025; u < 1.0; u += 0.05) {
      const Eigen::Vector2d pix(u * (truth.width - 1), v * (truth.height - 1));
      const Eigen::Vector3d a = (frame_from_est * est.rayThrough(pix)).normalized();
      const Eigen::Vector3d b = (frame_from_truth * truth.rayThrough(pix)).normalized();
      const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
      sum += angle * angle;
      ++n;
    }
  return truth.fx * std::sqrt(sum / static_cast<double>(n));
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

Eigen::Vector3d closestToOrigin(const MotorAxis& a) {
  return a.point - a.direction * a.direction.dot(a.point);
}

}  // namespace

RigCalibration inCommandedZeroGauge(const RigCalibration& truth) {
  RigCalibration g = truth;
  Eigen::Isometry3d world_from_new = Eigen::Isometry3d::Identity();
  g.motors = toCommandedZeroGauge(truth.motors, &world_from_new);
  g.world_from_rear = world_from_new.inverse() * truth.world_from_rear;
  g.world_up = world_from_new.linear().transpose() * truth.world_up;
  return g;
}

double depthCorrectionDifferenceMm(const DepthCorrection& a, const DepthCorrection& b, double z0,
                                   double z1) {
  // Least squares of d(z) = a(z) - b(z) against 1 and z on a 1 cm grid, then the rest's RMS.
  double s1 = 0, sz = 0, szz = 0, sd = 0, szd = 0;
  std::vector<std::pair<double, double>> d;
  for (double z = z0; z <= z1 + 1e-9; z += 0.01) {
    const double v = 1000.0 * (a.biasAt(z) - b.biasAt(z));
    d.emplace_back(z, v);
    s1 += 1;
    sz += z;
    szz += z * z;
    sd += v;
    szd += z * v;
  }
  const double det = s1 * szz - sz * sz;
  if (d.empty() || std::abs(det) < 1e-12) return 0.0;
  const double slope = (s1 * szd - sz * sd) / det;
  const double intercept = (sd - slope * sz) / s1;
  double ss = 0.0;
  for (const auto& [z, v] : d) ss += (v - intercept - slope * z) * (v - intercept - slope * z);
  return std::sqrt(ss / static_cast<double>(d.size()));
}

Eigen::Isometry3d believedFromTrueWorld(const RigCalibration& est, const RigCalibration& truth) {
  const PinholeCamera& td = truth.front.depth;
  const Eigen::Isometry3d est_world_from_depth = est.worldFromFront(0.0, 0.0);
  const Eigen::Isometry3d true_world_from_depth = truth.worldFromFront(0.0, 0.0);
  std::vector<Eigen::Vector3d> from, to;
  for (const double z : {1.0, 2.0, 3.0})
    for (double v = 0.05; v < 1.0; v += 0.1)
      for (double u = 0.05; u < 1.0; u += 0.1) {
        const Eigen::Vector2d pix(u * (td.width - 1), v * (td.height - 1));
        const auto reading = static_cast<float>(z);
        from.push_back(true_world_from_depth *
                       td.unproject(pix, static_cast<double>(
                                             truth.front.depth_correction.corrected(reading))));
        to.push_back(est_world_from_depth *
                     est.front.depth.unproject(
                         pix, static_cast<double>(est.front.depth_correction.corrected(reading))));
      }
  Eigen::Matrix3Xd a(3, static_cast<Eigen::Index>(from.size()));
  Eigen::Matrix3Xd b(3, static_cast<Eigen::Index>(to.size()));
  for (std::size_t i = 0; i < from.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = from[i];
    b.col(static_cast<Eigen::Index>(i)) = to[i];
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.matrix() = Eigen::umeyama(a, b, false);
  return out;
}

RigErrors compareRigs(const RigCalibration& est, const RigCalibration& truth_original,
                      const WorkingRange& range) {
  const RigCalibration truth = inCommandedZeroGauge(truth_original);
  RigErrors e;
  e.pan_direction_deg = angleDeg(est.motors.pan.direction, truth.motors.pan.direction);
  e.tilt_direction_deg = angleDeg(est.motors.tilt.direction, truth.motors.tilt.direction);
  e.pan_point_mm =
      1000.0 * (closestToOrigin(est.motors.pan) - closestToOrigin(truth.motors.pan)).norm();
  e.tilt_point_mm =
      1000.0 * (closestToOrigin(est.motors.tilt) - closestToOrigin(truth.motors.tilt)).norm();
  e.pan_gain_pct = 100.0 * std::abs(est.motors.pan.gain / truth.motors.pan.gain - 1.0);
  e.tilt_gain_pct = 100.0 * std::abs(est.motors.tilt.gain / truth.motors.tilt.gain - 1.0);
  e.pan_wobble_deg =
      radToDeg((est.motors.pan.wobbleVector() - truth.motors.pan.wobbleVector()).norm());
  e.tilt_wobble_deg =
      radToDeg((est.motors.tilt.wobbleVector() - truth.motors.tilt.wobbleVector()).norm());
  e.pan_hysteresis_deg =
      radToDeg(std::abs(est.motors.pan.hysteresis - truth.motors.pan.hysteresis));
  e.tilt_hysteresis_deg =
      radToDeg(std::abs(est.motors.tilt.hysteresis - truth.motors.tilt.hysteresis));
  e.pan_backlash_deg = radToDeg(std::abs(est.motors.pan.backlash() - truth.motors.pan.backlash()));
  e.tilt_backlash_deg =
      radToDeg(std::abs(est.motors.tilt.backlash() - truth.motors.tilt.backlash()));
  e.pan_lag_ms = 1000.0 * std::abs(est.motors.pan.lag_s - truth.motors.pan.lag_s);
  e.tilt_lag_ms = 1000.0 * std::abs(est.motors.tilt.lag_s - truth.motors.tilt.lag_s);
  e.pan_offset_deg = radToDeg(std::abs(est.motors.pan.offset - truth.motors.pan.offset));
  e.tilt_offset_deg = radToDeg(std::abs(est.motors.tilt.offset - truth.motors.tilt.offset));
  e.rear_rotation_deg =
      radToDeg(rotationAngleBetween(est.world_from_rear.linear(), truth.world_from_rear.linear()));
  e.rear_translation_mm =
      1000.0 * (est.world_from_rear.translation() - truth.world_from_rear.translation()).norm();
  e.projector_fx_pct = 100.0 * std::abs(est.projector.fx / truth.projector.fx - 1.0);
  e.projector_fy_pct = 100.0 * std::abs(est.projector.fy / truth.projector.fy - 1.0);
  e.projector_cx_px = std::abs(est.projector.cx - truth.projector.cx);
  e.projector_cy_px = std::abs(est.projector.cy - truth.projector.cy);
  e.projector_rotation_deg = radToDeg(
      rotationAngleBetween(est.front_from_projector.linear(), truth.front_from_projector.linear()));
  e.projector_translation_mm =
      1000.0 *
      (est.front_from_projector.translation() - truth.front_from_projector.translation()).norm();
  e.projector_rays_px = projectorRaysPx(est.projector, est.front_from_projector.linear(),
                                        truth.projector, truth.front_from_projector.linear());
  e.front_fx_pct = 100.0 * std::abs(est.front.color.fx / truth.front.color.fx - 1.0);
  e.front_fy_pct = 100.0 * std::abs(est.front.color.fy / truth.front.color.fy - 1.0);
  e.front_cx_px = std::abs(est.front.color.cx - truth.front.color.cx);
  e.front_cy_px = std::abs(est.front.color.cy - truth.front.color.cy);
  auto pct = [](double a, double b) { return 100.0 * std::abs(a / b - 1.0); };
  e.front_depth_fx_pct = pct(est.front.depth.fx, truth.front.depth.fx);
  e.front_depth_fy_pct = pct(est.front.depth.fy, truth.front.depth.fy);
  e.front_depth_cx_px = std::abs(est.front.depth.cx - truth.front.depth.cx);
  e.front_depth_cy_px = std::abs(est.front.depth.cy - truth.front.depth.cy);
  e.front_cfd_rotation_deg = radToDeg(rotationAngleBetween(est.front.color_from_depth.linear(),
                                                           truth.front.color_from_depth.linear()));
  e.front_cfd_translation_mm = 1000.0 * (est.front.color_from_depth.translation() -
                                         truth.front.color_from_depth.translation())
                                            .norm();
  e.front_color_rays_px =
      projectorRaysPx(est.front.color, est.front.color_from_depth.linear().transpose(),
                      truth.front.color, truth.front.color_from_depth.linear().transpose());
  {
    double ss_color = 0.0;
    double ss_projector = 0.0;
    int n_color = 0;
    int n_projector = 0;
    const PinholeCamera& td = truth.front.depth;
    const Eigen::Isometry3d est_projector_from_depth = est.front_from_projector.inverse();
    const Eigen::Isometry3d true_projector_from_depth = truth.front_from_projector.inverse();
    for (const double z : {1.0, 2.0, 3.0})
      for (double v = 0.025; v < 1.0; v += 0.05)
        for (double u = 0.025; u < 1.0; u += 0.05) {
          const Eigen::Vector2d pix(u * (td.width - 1), v * (td.height - 1));
          const auto reading = static_cast<float>(z);
          const Eigen::Vector3d pe = est.front.depth.unproject(
              pix, static_cast<double>(est.front.depth_correction.corrected(reading)));
          const Eigen::Vector3d pt = td.unproject(
              pix, static_cast<double>(truth.front.depth_correction.corrected(reading)));
          ss_color += (est.front.color.project(est.front.color_from_depth * pe) -
                       truth.front.color.project(truth.front.color_from_depth * pt))
                          .squaredNorm();
          ++n_color;
          const Eigen::Vector3d qt = true_projector_from_depth * pt;
          if (qt.z() <= 0.0) continue;
          const Eigen::Vector2d lit = truth.projector.project(qt);
          if (lit.x() < 0.0 || lit.y() < 0.0 || lit.x() > truth.projector.width - 1 ||
              lit.y() > truth.projector.height - 1)
            continue;
          ss_projector +=
              (est.projector.project(est_projector_from_depth * pe) - lit).squaredNorm();
          ++n_projector;
        }
    e.front_registration_px = std::sqrt(ss_color / std::max(1, n_color));
    e.projector_registration_px = std::sqrt(ss_projector / std::max(1, n_projector));
  }
  e.front_depth_correction_mm = depthCorrectionDifferenceMm(est.front.depth_correction,
                                                            truth.front.depth_correction, 0.9, 2.3);
  e.rear_color_fx_pct = pct(est.rear.color.fx, truth.rear.color.fx);
  e.rear_color_fy_pct = pct(est.rear.color.fy, truth.rear.color.fy);
  e.rear_depth_fx_pct = pct(est.rear.depth.fx, truth.rear.depth.fx);
  e.rear_depth_fy_pct = pct(est.rear.depth.fy, truth.rear.depth.fy);
  e.rear_cfd_rotation_deg = radToDeg(rotationAngleBetween(est.rear.color_from_depth.linear(),
                                                          truth.rear.color_from_depth.linear()));
  e.rear_cfd_translation_mm =
      1000.0 *
      (est.rear.color_from_depth.translation() - truth.rear.color_from_depth.translation()).norm();

  // End to end: for each platform pose, a grid of projector pixels of the TRUE rig hits a wall
  // `wall_distance` ahead of (and facing) the projector; the calibrated rig maps those points back,
  // given them as it perceives the world (believed <- true). The same with only the motors or only
  // the projector (intrinsics and pose) calibrated: the calibrated part in the believed frames, the
  // true part in the true ones, the front frames mapped as the worlds are at the zero pose.
  const Eigen::Isometry3d believed_from_true = believedFromTrueWorld(est, truth);
  const Eigen::Isometry3d true_from_believed = believed_from_true.inverse();
  const Eigen::Isometry3d believed_front_from_true_front =
      est.worldFromFront(0.0, 0.0).inverse() * believed_from_true * truth.worldFromFront(0.0, 0.0);
  double ss = 0.0;
  for (double pan = range.pan_min_deg; pan <= range.pan_max_deg + 1e-9; pan += range.step_deg) {
    for (double tilt = range.tilt_min_deg; tilt <= range.tilt_max_deg + 1e-9;
         tilt += range.step_deg) {
      const double p = degToRad(pan);
      const double t = degToRad(tilt);
      const Eigen::Isometry3d world_from_proj_true = truth.worldFromProjector(p, t);
      const Eigen::Isometry3d proj_from_world_est =
          est.worldFromProjector(p, t).inverse() * believed_from_true;
      // One part calibrated, the other true.
      const Eigen::Isometry3d proj_from_world_motors =
          (true_from_believed * est.worldFromFront(p, t) * believed_front_from_true_front *
           truth.front_from_projector)
              .inverse();
      const Eigen::Isometry3d proj_from_world_projector =
          (truth.worldFromFront(p, t) * believed_front_from_true_front.inverse() *
           est.front_from_projector)
              .inverse();
      for (double v = 0.05; v < 1.0; v += 0.15) {
        for (double u = 0.05; u < 1.0; u += 0.15) {
          const Eigen::Vector2d pix(u * (truth.projector.width - 1),
                                    v * (truth.projector.height - 1));
          const Eigen::Vector3d p_proj = truth.projector.rayThrough(pix) * range.wall_distance;
          const Eigen::Vector3d p_world = world_from_proj_true * p_proj;
          const Eigen::Vector2d back = est.projector.project(proj_from_world_est * p_world);
          const double d = (back - pix).norm();
          e.end_to_end_max_px = std::max(e.end_to_end_max_px, d);
          ss += d * d;
          ++e.end_to_end_samples;
          e.end_to_end_motors_max_px =
              std::max(e.end_to_end_motors_max_px,
                       (truth.projector.project(proj_from_world_motors * p_world) - pix).norm());
          e.end_to_end_projector_max_px =
              std::max(e.end_to_end_projector_max_px,
                       (est.projector.project(proj_from_world_projector * p_world) - pix).norm());
        }
      }
    }
  }
  if (e.end_to_end_samples > 0) e.end_to_end_rms_px = std::sqrt(ss / e.end_to_end_samples);
  return e;
}

std::vector<std::pair<std::string, double>> RigErrors::table() const {
  std::vector<std::pair<std::string, double>> t = {
      {"pan_direction_deg", pan_direction_deg},
      {"tilt_direction_deg", tilt_direction_deg},
      {"pan_point_mm", pan_point_mm},
      {"tilt_point_mm", tilt_point_mm},
      {"pan_gain_pct", pan_gain_pct},
      {"tilt_gain_pct", tilt_gain_pct},
      {"pan_wobble_deg", pan_wobble_deg},
      {"tilt_wobble_deg", tilt_wobble_deg},
      {"pan_hysteresis_deg", pan_hysteresis_deg},
      {"tilt_hysteresis_deg", tilt_hysteresis_deg},
      {"pan_backlash_deg", pan_backlash_deg},
      {"tilt_backlash_deg", tilt_backlash_deg},
      {"pan_lag_ms", pan_lag_ms},
      {"tilt_lag_ms", tilt_lag_ms},
      {"pan_offset_deg", pan_offset_deg},
      {"tilt_offset_deg", tilt_offset_deg},
      {"rear_rotation_deg", rear_rotation_deg},
      {"rear_translation_mm", rear_translation_mm},
      {"projector_fx_pct", projector_fx_pct},
      {"projector_fy_pct", projector_fy_pct},
      {"projector_cx_px", projector_cx_px},
      {"projector_cy_px", projector_cy_px},
      {"projector_rotation_deg", projector_rotation_deg},
      {"projector_translation_mm", projector_translation_mm},
      {"projector_rays_px", projector_rays_px},
      {"front_color_fx_pct", front_fx_pct},
      {"front_color_fy_pct", front_fy_pct},
      {"front_color_cx_px", front_cx_px},
      {"front_color_cy_px", front_cy_px},
      {"front_depth_fx_pct", front_depth_fx_pct},
      {"front_depth_fy_pct", front_depth_fy_pct},
      {"front_depth_cx_px", front_depth_cx_px},
      {"front_depth_cy_px", front_depth_cy_px},
      {"front_color_from_depth_rotation_deg", front_cfd_rotation_deg},
      {"front_color_from_depth_translation_mm", front_cfd_translation_mm},
      {"front_color_rays_px", front_color_rays_px},
      {"front_registration_px", front_registration_px},
      {"projector_registration_px", projector_registration_px},
      {"front_depth_correction_mm", front_depth_correction_mm},
      {"rear_color_fx_pct", rear_color_fx_pct},
      {"rear_color_fy_pct", rear_color_fy_pct},
      {"rear_depth_fx_pct", rear_depth_fx_pct},
      {"rear_depth_fy_pct", rear_depth_fy_pct},
      {"rear_color_from_depth_rotation_deg", rear_cfd_rotation_deg},
      {"rear_color_from_depth_translation_mm", rear_cfd_translation_mm},
      {"end_to_end_max_px", end_to_end_max_px},
      {"end_to_end_rms_px", end_to_end_rms_px},
      {"end_to_end_motors_max_px", end_to_end_motors_max_px},
      {"end_to_end_projector_max_px", end_to_end_projector_max_px}};
  if (pan_believed_full_speed_deg >= 0.0)
    t.emplace_back("pan_believed_full_speed_deg", pan_believed_full_speed_deg);
  if (tilt_believed_full_speed_deg >= 0.0)
    t.emplace_back("tilt_believed_full_speed_deg", tilt_believed_full_speed_deg);
  return t;
}

std::vector<ModelRow> compareModels(const RigCalibration& factory, const RigCalibration& est,
                                    const RigCalibration& truth) {
  std::vector<ModelRow> rows;
  auto k = [](const PinholeCamera& c, size_t i) { return i < c.dist.size() ? c.dist[i] : 0.0; };
  for (const bool front : {true, false}) {
    const std::string cam = front ? "front " : "rear ";
    const RgbdIntrinsics& f = front ? factory.front : factory.rear;
    const RgbdIntrinsics& e = front ? est.front : est.rear;
    const RgbdIntrinsics& t = front ? truth.front : truth.rear;
    for (const bool depth : {false, true}) {
      const std::string name = cam + (depth ? "depth " : "colour ");
      const PinholeCamera& fc = depth ? f.depth : f.color;
      const PinholeCamera& ec = depth ? e.depth : e.color;
      const PinholeCamera& tc = depth ? t.depth : t.color;
      rows.push_back({name + "fx (px)", fc.fx, ec.fx, tc.fx});
      rows.push_back({name + "fy (px)", fc.fy, ec.fy, tc.fy});
      rows.push_back({name + "cx (px)", fc.cx, ec.cx, tc.cx});
      rows.push_back({name + "cy (px)", fc.cy, ec.cy, tc.cy});
      rows.push_back({name + "k1", k(fc, 0), k(ec, 0), k(tc, 0)});
      rows.push_back({name + "k2", k(fc, 1), k(ec, 1), k(tc, 1)});
    }
    const char* axes[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i)
      rows.push_back({cam + "color_from_depth t" + axes[i] + " (mm)",
                      1000.0 * f.color_from_depth.translation()(i),
                      1000.0 * e.color_from_depth.translation()(i),
                      1000.0 * t.color_from_depth.translation()(i)});
    // The range bias over the calibration's distances: its size, and how far each model's is
    // from the truth's (less a line, see RigErrors).
    auto p2p = [](const DepthCorrection& c) { return c.peakToPeakMm(0.9, 2.3); };
    rows.push_back({cam + "depth range bias, peak to peak over 0.9-2.3 m (mm)",
                    p2p(f.depth_correction), p2p(e.depth_correction), p2p(t.depth_correction)});
    rows.push_back({cam + "depth range bias, RMS from the truth less a line (mm)",
                    depthCorrectionDifferenceMm(f.depth_correction, t.depth_correction, 0.9, 2.3),
                    depthCorrectionDifferenceMm(e.depth_correction, t.depth_correction, 0.9, 2.3),
                    0.0});
    rows.push_back(
        {cam + "color_from_depth rotation from the truth (deg)",
         radToDeg(rotationAngleBetween(f.color_from_depth.linear(), t.color_from_depth.linear())),
         radToDeg(rotationAngleBetween(e.color_from_depth.linear(), t.color_from_depth.linear())),
         0.0});
  }
  return rows;
}

double cameraRaysPx(const PinholeCamera& estimate, const PinholeCamera& truth) {
  std::vector<Eigen::Vector3d> a;
  std::vector<Eigen::Vector3d> b;
  for (int y = 20; y < truth.height; y += 40)
    for (int x = 20; x < truth.width; x += 40) {
      a.push_back(estimate.rayThrough({x, y}).normalized());
      b.push_back(truth.rayThrough({x, y}).normalized());
    }
  if (a.empty()) return 0.0;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) h += a[i] * b[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d v = svd.matrixV();
  if ((v * svd.matrixU().transpose()).determinant() < 0) v.col(2) *= -1.0;
  const Eigen::Matrix3d r = v * svd.matrixU().transpose();
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d ra = r * a[i];
    const double angle = std::atan2(ra.cross(b[i]).norm(), ra.dot(b[i]));
    sum += angle * angle;
  }
  return truth.fx * std::sqrt(sum / static_cast<double>(a.size()));
}

CameraProjectorErrors compareCameraProjector(const CameraProjectorPair& est,
                                             const CameraProjectorPair& truth) {
  CameraProjectorErrors e;
  auto pct = [](double a, double b) { return 100.0 * std::abs(a / b - 1.0); };
  e.projector_fx_pct = pct(est.projector.fx, truth.projector.fx);
  e.projector_fy_pct = pct(est.projector.fy, truth.projector.fy);
  e.projector_cx_px = std::abs(est.projector.cx - truth.projector.cx);
  e.projector_cy_px = std::abs(est.projector.cy - truth.projector.cy);
  e.projector_rotation_deg = radToDeg(rotationAngleBetween(est.camera_from_projector.linear(),
                                                           truth.camera_from_projector.linear()));
  e.projector_translation_mm =
      1000.0 *
      (est.camera_from_projector.translation() - truth.camera_from_projector.translation()).norm();
  e.projector_rays_px = projectorRaysPx(est.projector, est.camera_from_projector.linear(),
                                        truth.projector, truth.camera_from_projector.linear());
  e.camera_fx_pct = pct(est.camera.fx, truth.camera.fx);
  e.camera_fy_pct = pct(est.camera.fy, truth.camera.fy);
  e.camera_cx_px = std::abs(est.camera.cx - truth.camera.cx);
  e.camera_cy_px = std::abs(est.camera.cy - truth.camera.cy);
  return e;
}

std::vector<std::pair<std::string, double>> CameraProjectorErrors::table() const {
  return {{"projector_fx_pct", projector_fx_pct},
          {"projector_fy_pct", projector_fy_pct},
          {"projector_cx_px", projector_cx_px},
          {"projector_cy_px", projector_cy_px},
          {"projector_rotation_deg", projector_rotation_deg},
          {"projector_translation_mm", projector_translation_mm},
          {"projector_rays_px", projector_rays_px},
          {"camera_fx_pct", camera_fx_pct},
          {"camera_fy_pct", camera_fy_pct},
          {"camera_cx_px", camera_cx_px},
          {"camera_cy_px", camera_cy_px}};
}

}  // namespace air
