#include "calibration/motor_axis_calibration.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>

#include "calibration/camera_projection.hpp"
#include "calibration/chessboard.hpp"
#include "geometry/axis_rotation.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace {

// p -> R(angle about dir) (p - q) + q, templated for Ceres.
template <typename T>
void rotateAboutLine(const T* dir, const T* q, const T& angle, const T* p, T* out) {
  const T aa[3] = {dir[0] * angle, dir[1] * angle, dir[2] * angle};
  const T rel[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
  T r[3];
  ceres::AngleAxisRotatePoint(aa, rel, r);
  out[0] = r[0] + q[0];
  out[1] = r[1] + q[1];
  out[2] = r[2] + q[2];
}

// The wobble's tilt direction square to `dir` (unit): dir x X, or dir x Z for an axis near X
// (`near_x`, chosen once from the starting direction): MotorAxis::defaultAcross, templated.
template <typename T>
void defaultAcross(const T* dir, bool near_x, T* a0) {
  if (!near_x) {
    a0[0] = T(0.0);
    a0[1] = dir[2];
    a0[2] = -dir[1];
  } else {
    a0[0] = dir[1];
    a0[1] = -dir[0];
    a0[2] = T(0.0);
  }
  const T n = ceres::sqrt(a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2]);
  for (int i = 0; i < 3; ++i) a0[i] /= n;
}

// The wobble's rotation per unit sin(angle) from its two components along defaultAcross and
// dir x defaultAcross.
template <typename T>
void wobbleVector(const T* dir, bool near_x, const T* wob, T* v) {
  T a0[3];
  defaultAcross(dir, near_x, a0);
  T a1[3];
  ceres::CrossProduct(dir, a0, a1);
  for (int i = 0; i < 3; ++i) v[i] = wob[0] * a0[i] + wob[1] * a1[i];
}

bool nearX(const Eigen::Vector3d& dir) {
  return dir.cross(Eigen::Vector3d::UnitX()).norm() < 0.1;
}

// p -> W^-1 p for an axis turned by `inverse_angle` (the negated true angle): the wobble's tilt,
// sin(angle) v about the line through q, undone.
template <typename T>
void unwobble(const T* dir, bool near_x, const T* wob, const T* q, const T& inverse_angle,
              const T* p, T* out) {
  T v[3];
  wobbleVector(dir, near_x, wob, v);
  const T s = ceres::sin(inverse_angle);
  const T aa[3] = {v[0] * s, v[1] * s, v[2] * s};
  const T rel[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
  T r[3];
  ceres::AngleAxisRotatePoint(aa, rel, r);
  for (int i = 0; i < 3; ++i) out[i] = r[i] + q[i];
}

struct CornerCost {
  CornerCost(const cv::Point2f& observed, const cv::Point3f& object, const AxisSample& sample,
             const PinholeCamera* cam, const Eigen::Isometry3d* color_front, ChainOrder chain,
             bool pan_near_x, bool tilt_near_x)
      : u(static_cast<double>(observed.x)),
        v(static_cast<double>(observed.y)),
        obj{static_cast<double>(object.x), static_cast<double>(object.y),
            static_cast<double>(object.z)},
        cmd(sample.commanded),
        pan_dir_sign(sample.pan_direction > 0   ? 1.0
                     : sample.pan_direction < 0 ? -1.0
                                                : 0.0),
        tilt_dir_sign(sample.tilt_direction > 0   ? 1.0
                      : sample.tilt_direction < 0 ? -1.0
                                                  : 0.0),
        camera(cam),
        color_from_front(color_front),
        order(chain),
        pan_x(pan_near_x),
        tilt_x(tilt_near_x) {}

  template <typename T>
  bool operator()(const T* pan_dir, const T* pan_pt, const T* pan_gain, const T* tilt_dir,
                  const T* tilt_pt, const T* tilt_gain, const T* board, const T* intr,
                  const T* dist, const T* hysteresis, const T* pan_deviation,
                  const T* tilt_deviation, const T* pan_wob, const T* tilt_wob, T* res) const {
    const T xb[3] = {T(obj[0]), T(obj[1]), T(obj[2])};
    T xw[3];
    ceres::AngleAxisRotatePoint(board, xb, xw);
    for (int i = 0; i < 3; ++i) xw[i] += board[3 + i];
    // front_from_world = F^-1; F = M_outer(a) M_inner(b), so F^-1 = M_inner(-b) M_outer(-a).
    // Where the servos rest: half the hysteresis short of the command, on the side they came from.
    // `*_deviation`: where this capture's stop of each axis is, off the servo model
    // (MotorCalibrationOptions); captures of one stop share it (AxisSample::pan_stop).
    const T pan_angle =
        -pan_gain[0] * (cmd.pan - 0.5 * pan_dir_sign * hysteresis[0] + pan_deviation[0]);
    const T tilt_angle =
        -tilt_gain[0] * (cmd.tilt - 0.5 * tilt_dir_sign * hysteresis[1] + tilt_deviation[0]);
    // Each link's motion is its turn after its wobble (MotorAxis::motion), so undone: the turn,
    // then the wobble.
    T tmp[3];
    T tmp2[3];
    T tmp3[3];
    T xf[3];
    if (order == ChainOrder::PanOuter) {
      rotateAboutLine(pan_dir, pan_pt, pan_angle, xw, tmp);
      unwobble(pan_dir, pan_x, pan_wob, pan_pt, pan_angle, tmp, tmp2);
      rotateAboutLine(tilt_dir, tilt_pt, tilt_angle, tmp2, tmp3);
      unwobble(tilt_dir, tilt_x, tilt_wob, tilt_pt, tilt_angle, tmp3, xf);
    } else {
      rotateAboutLine(tilt_dir, tilt_pt, tilt_angle, xw, tmp);
      unwobble(tilt_dir, tilt_x, tilt_wob, tilt_pt, tilt_angle, tmp, tmp2);
      rotateAboutLine(pan_dir, pan_pt, pan_angle, tmp2, tmp3);
      unwobble(pan_dir, pan_x, pan_wob, pan_pt, pan_angle, tmp3, xf);
    }
    const Eigen::Matrix3d& r = color_from_front->linear();
    const Eigen::Vector3d& t = color_from_front->translation();
    T xc[3];
    for (int i = 0; i < 3; ++i) xc[i] = r(i, 0) * xf[0] + r(i, 1) * xf[1] + r(i, 2) * xf[2] + t(i);
    T uv[2];
    projectWithDistortionParams(intr, dist, xc, uv);
    res[0] = uv[0] - u;
    res[1] = uv[1] - v;
    return true;
  }

  double u, v;
  double obj[3];
  PanTilt cmd;
  double pan_dir_sign, tilt_dir_sign;
  const PinholeCamera* camera;
  const Eigen::Isometry3d* color_from_front;
  ChainOrder order;
  bool pan_x, tilt_x;  // which default across each axis's wobble is measured from
};

// Holds a wobble component to its prior: `*weight` is the corners' noise (px) over the prior's
// standard deviation (radians), as DeviationPrior.
struct WobblePrior {
  const double* weight;
  template <typename T>
  bool operator()(const T* wob, T* res) const {
    res[0] = wob[0] * *weight;
    res[1] = wob[1] * *weight;
    return true;
  }
};

// Holds a stop's deviation from the servo model to the servos' repeatability, in the corners'
// units: `*weight` is the corners' noise (px) over the repeatability (radians).
struct DeviationPrior {
  const double* weight;
  template <typename T>
  bool operator()(const T* deviation, T* res) const {
    res[0] = deviation[0] * *weight;
    return true;
  }
};

// Fixes where along its line an axis point sits: the point closest to the world origin.
struct AxisPointGauge {
  template <typename T>
  bool operator()(const T* dir, const T* pt, T* res) const {
    res[0] = 1e3 * (dir[0] * pt[0] + dir[1] * pt[1] + dir[2] * pt[2]);
    return true;
  }
};

struct Params {
  double intr[4], dist[kDistortionTerms];
  std::size_t dist_terms = 5;  // the camera model's (5, 8 or 12): the rest held as they are
  double pan_dir[3], pan_pt[3], pan_gain[1];
  double tilt_dir[3], tilt_pt[3], tilt_gain[1];
  double board[6];
  double hysteresis[2];  // pan, tilt (commanded radians)
  // Each axis's wobble per unit sin(angle) along its defaultAcross and dir x defaultAcross, the
  // default across chosen once from the starting direction (near_x).
  double pan_wob[2], tilt_wob[2];
  bool pan_near_x = false, tilt_near_x = true;

  void from(const PanTiltKinematics& k, const Eigen::Isometry3d& world_from_board,
            const PinholeCamera& cam) {
    intr[0] = cam.fx;
    intr[1] = cam.fy;
    intr[2] = cam.cx;
    intr[3] = cam.cy;
    const auto full = fullDistortion(cam.dist);
    std::copy(full.begin(), full.end(), dist);
    dist_terms = std::max<std::size_t>(5, cam.dist.size());
    for (int i = 0; i < 3; ++i) {
      pan_dir[i] = k.pan.direction(i);
      pan_pt[i] = k.pan.point(i);
      tilt_dir[i] = k.tilt.direction(i);
      tilt_pt[i] = k.tilt.point(i);
    }
    pan_gain[0] = k.pan.gain;
    tilt_gain[0] = k.tilt.gain;
    hysteresis[0] = k.pan.hysteresis;
    hysteresis[1] = k.tilt.hysteresis;
    pan_near_x = nearX(k.pan.direction);
    tilt_near_x = nearX(k.tilt.direction);
    // nearX picks MotorAxis::defaultAcross's branch, so these are the phase's own components.
    auto components = [](const MotorAxis& a, double* w) {
      w[0] = a.wobble * std::cos(a.wobble_phase);
      w[1] = a.wobble * std::sin(a.wobble_phase);
    };
    components(k.pan, pan_wob);
    components(k.tilt, tilt_wob);
    const Eigen::Vector3d rv = rotationVectorOf(world_from_board.linear());
    for (int i = 0; i < 3; ++i) {
      board[i] = rv(i);
      board[3 + i] = world_from_board.translation()(i);
    }
  }
  PanTiltKinematics kinematics(ChainOrder order) const {
    PanTiltKinematics k;
    k.order = order;
    k.pan.direction = Eigen::Vector3d(pan_dir[0], pan_dir[1], pan_dir[2]).normalized();
    k.pan.point = Eigen::Vector3d(pan_pt[0], pan_pt[1], pan_pt[2]);
    k.pan.gain = pan_gain[0];
    k.pan.offset = 0.0;
    k.pan.hysteresis = std::max(0.0, hysteresis[0]);
    k.tilt.direction = Eigen::Vector3d(tilt_dir[0], tilt_dir[1], tilt_dir[2]).normalized();
    k.tilt.point = Eigen::Vector3d(tilt_pt[0], tilt_pt[1], tilt_pt[2]);
    k.tilt.gain = tilt_gain[0];
    k.tilt.offset = 0.0;
    k.tilt.hysteresis = std::max(0.0, hysteresis[1]);
    auto setWobble = [](MotorAxis* a, const double* dir, bool near_x, const double* w) {
      double v[3];
      wobbleVector(dir, near_x, w, v);
      a->setWobbleVector(Eigen::Vector3d(v[0], v[1], v[2]));
    };
    setWobble(&k.pan, pan_dir, pan_near_x, pan_wob);
    setWobble(&k.tilt, tilt_dir, tilt_near_x, tilt_wob);
    return k;
  }
  Eigen::Isometry3d worldFromBoard() const {
    return poseFromRotationVector({board[0], board[1], board[2]}, {board[3], board[4], board[5]});
  }
};

PanTilt resting(const PanTiltKinematics& k, const AxisSample& s) {
  return {k.pan.restingCommand(s.commanded.pan, s.pan_direction),
          k.tilt.restingCommand(s.commanded.tilt, s.tilt_direction)};
}

/// Whether the captures approach an axis from both sides (else its hysteresis cannot be told
/// from a rotation of the world frame, and stays as it was).
bool bothSides(const std::vector<const AxisSample*>& samples, bool is_pan) {
  bool up = false;
  bool down = false;
  for (const AxisSample* s : samples) {
    const int d = is_pan ? s->pan_direction : s->tilt_direction;
    up = up || d > 0;
    down = down || d < 0;
  }
  return up && down;
}

std::vector<const AxisSample*> allSamples(const MotorCalibrationInput& in) {
  std::vector<const AxisSample*> all;
  for (const auto* list : {&in.pan_sweep, &in.tilt_sweep, &in.extra})
    for (const AxisSample& s : *list) all.push_back(&s);
  return all;
}

// Fits the model to every corner. `paper_model` keeps both axes through the camera centre with
// gain 1, refining only their directions and the board pose.
MotorModelFit fit(const MotorCalibrationInput& in, const PanTiltKinematics& start,
                  const Eigen::Isometry3d& board_start, const PinholeCamera& camera_start,
                  bool paper_model, bool refine_intrinsics, const MotorCalibrationOptions& opt) {
  Params p{};
  p.from(start, board_start, camera_start);
  ceres::Problem problem;
  const auto samples = allSamples(in);
  // One deviation per servo stop and axis: captures that share a stop (AxisSample::pan_stop,
  // tilt_stop) share it; a capture without an id has its own. A held axis does not move, so its
  // one deviation over a whole sweep keeps the other axis's direction from trading against a
  // deviation that grows with the swept angle.
  std::vector<double> deviations;
  deviations.reserve(2 * samples.size());
  std::map<int, std::size_t> pan_stops;
  std::map<int, std::size_t> tilt_stops;
  auto stopBlock = [&](std::map<int, std::size_t>* stops, int id) {
    if (id >= 0) {
      const auto it = stops->find(id);
      if (it != stops->end()) return it->second;
    }
    deviations.push_back(0.0);
    if (id >= 0) (*stops)[id] = deviations.size() - 1;
    return deviations.size() - 1;
  };
  std::vector<std::array<std::size_t, 2>> blocks(samples.size());
  for (size_t i = 0; i < samples.size(); ++i)
    blocks[i] = {stopBlock(&pan_stops, samples[i]->pan_stop),
                 stopBlock(&tilt_stops, samples[i]->tilt_stop)};
  std::vector<ceres::ResidualBlockId> corner_blocks;
  for (size_t i = 0; i < samples.size(); ++i) {
    const AxisSample* s = samples[i];
    for (size_t j = 0; j < s->image_points.size(); ++j) {
      auto* cost = new ceres::AutoDiffCostFunction<CornerCost, 2, 3, 3, 1, 3, 3, 1, 6, 4,
                                                   kDistortionTerms, 2, 1, 1, 2, 2>(
          new CornerCost(s->image_points[j], s->object_points[j], *s, &in.camera,
                         &in.color_from_front, in.order, p.pan_near_x, p.tilt_near_x));
      corner_blocks.push_back(problem.AddResidualBlock(
          cost, new ceres::HuberLoss(2.0), p.pan_dir, p.pan_pt, p.pan_gain, p.tilt_dir, p.tilt_pt,
          p.tilt_gain, p.board, p.intr, p.dist, p.hysteresis, &deviations[blocks[i][0]],
          &deviations[blocks[i][1]], p.pan_wob, p.tilt_wob));
    }
  }
  // The prior's weight against the corners needs their noise: the one given, else 1 px to start
  // with and then what the first solve leaves (below).
  const bool with_deviations = !paper_model && opt.servo_repeatability_deg > 0.0;
  const bool measure_noise = with_deviations && !(opt.corner_sigma_px > 0.0);
  double prior_weight = with_deviations ? (measure_noise ? 1.0 : opt.corner_sigma_px) /
                                              degToRad(opt.servo_repeatability_deg)
                                        : 0.0;
  for (double& d : deviations) {
    if (!with_deviations) {
      problem.SetParameterBlockConstant(&d);
    } else {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<DeviationPrior, 1, 1>(new DeviationPrior{&prior_weight}),
          nullptr, &d);
    }
  }
  // The wobble: fitted with the full model under its prior (weighed against the corners as the
  // deviations are: 1 px to start with, then the noise the first solve leaves), else held.
  const bool with_wobble = !paper_model && opt.fit_wobble && opt.wobble_prior_deg > 0.0;
  const bool measure_noise_wobble = with_wobble && !(opt.corner_sigma_px > 0.0);
  double wobble_weight = with_wobble ? (measure_noise_wobble ? 1.0 : opt.corner_sigma_px) /
                                           degToRad(opt.wobble_prior_deg)
                                     : 0.0;
  for (double* w : {p.pan_wob, p.tilt_wob}) {
    if (with_wobble)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<WobblePrior, 2, 2>(new WobblePrior{&wobble_weight}),
          nullptr, w);
    else
      problem.SetParameterBlockConstant(w);
  }
  if (!refine_intrinsics) {
    problem.SetParameterBlockConstant(p.intr);
    problem.SetParameterBlockConstant(p.dist);
  } else {
    // Focal lengths and distortion only: the principal point trades off against the axes'
    // directions and the board pose over sweeps, so it stays where the intrinsics step put it.
    problem.SetManifold(p.intr, new ceres::SubsetManifold(4, {2, 3}));
    // k1 k2 p1 p2 k3 (and a rational model's k4 k5 k6); a 12-term camera's thin-prism terms stay
    // as its intrinsics step fitted them under their prior (free here, with none, they would
    // trade against the principal point held above).
    const bool rational = p.dist_terms == 8;
    const std::vector<int> unused = unusedDistortionTerms(rational ? 8 : 5, rational);
    if (!unused.empty())
      problem.SetManifold(p.dist, new ceres::SubsetManifold(kDistortionTerms, unused));
  }
  problem.SetManifold(p.pan_dir, new ceres::SphereManifold<3>());
  problem.SetManifold(p.tilt_dir, new ceres::SphereManifold<3>());
  if (paper_model) {
    for (double* block : {p.pan_pt, p.pan_gain, p.tilt_pt, p.tilt_gain, p.hysteresis})
      problem.SetParameterBlockConstant(block);
  } else {
    // Each axis's hysteresis where the captures came at it from both sides.
    const bool pan_both = bothSides(samples, true);
    const bool tilt_both = bothSides(samples, false);
    if (!pan_both && !tilt_both) {
      problem.SetParameterBlockConstant(p.hysteresis);
    } else if (!pan_both || !tilt_both) {
      problem.SetManifold(p.hysteresis, new ceres::SubsetManifold(2, {pan_both ? 1 : 0}));
    }
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<AxisPointGauge, 1, 3, 3>(new AxisPointGauge), nullptr,
        p.pan_dir, p.pan_pt);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<AxisPointGauge, 1, 3, 3>(new AxisPointGauge), nullptr,
        p.tilt_dir, p.tilt_pt);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = opt.max_iterations;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 2;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  // The corners' residual variance per coordinate as the fit now leaves them (no loss applied).
  auto cornerVariance = [&] {
    ceres::Problem::EvaluateOptions eo;
    eo.residual_blocks = corner_blocks;
    eo.apply_loss_function = false;
    std::vector<double> r;
    problem.Evaluate(eo, nullptr, &r, nullptr, nullptr);
    double ss = 0.0;
    for (double x : r) ss += x * x;
    return ss / static_cast<double>(std::max<size_t>(1, r.size()));
  };
  if ((measure_noise || measure_noise_wobble) && !corner_blocks.empty()) {
    // Weighted against corners taken as 1 px, the prior holds the stops too tightly when the
    // corners are better than that (0.1-0.3 px): it then bends the axes and gains towards the
    // commands. Once more with the corners' noise as this fit leaves it (model mismatch
    // included), floored at 0.02 px.
    const double corner_sigma = std::max(0.02, std::sqrt(cornerVariance()));
    if (measure_noise) prior_weight *= corner_sigma;
    if (measure_noise_wobble) wobble_weight *= corner_sigma;
    ceres::Solve(options, &problem, &summary);
  }

  MotorModelFit out;
  if (!paper_model && !corner_blocks.empty()) {
    // The gains' standard errors: the priors are weighed in corner pixels, so the covariance of
    // the whole problem scales with the corners' variance as this fit leaves it.
    const double variance = cornerVariance();
    out.rms_with_stops_px = std::sqrt(2.0 * variance);  // per corner, as rms_px
    if (with_deviations && !deviations.empty()) {
      double sd = 0.0;
      for (double d : deviations) sd += d * d;
      out.stop_rms_deg = radToDeg(std::sqrt(sd / static_cast<double>(deviations.size())));
    }
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;  // small problem; tolerates a weak direction
    co.null_space_rank = -1;
    ceres::Covariance covariance(co);
    const std::vector<std::pair<const double*, const double*>> gain_blocks = {
        {p.pan_gain, p.pan_gain}, {p.tilt_gain, p.tilt_gain}};
    if (covariance.Compute(gain_blocks, &problem)) {
      double c = 0.0;
      if (covariance.GetCovarianceBlock(p.pan_gain, p.pan_gain, &c))
        out.pan_gain_sd = std::sqrt(std::max(0.0, c * variance));
      if (covariance.GetCovarianceBlock(p.tilt_gain, p.tilt_gain, &c))
        out.tilt_gain_sd = std::sqrt(std::max(0.0, c * variance));
    }
  }
  out.kinematics = p.kinematics(in.order);
  out.camera = camera_start;
  out.camera.fx = p.intr[0];
  out.camera.fy = p.intr[1];
  out.camera.cx = p.intr[2];
  out.camera.cy = p.intr[3];
  out.camera.dist = truncatedDistortion(p.dist, p.dist_terms);
  out.world_from_board = p.worldFromBoard();
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const AxisSample* s = samples[i];
    // The residual of the model without this capture's own deviation: what the live loop,
    // which knows only the servo model, will see.
    const Eigen::Isometry3d color_from_world =
        in.color_from_front * out.kinematics.worldFromFront(resting(out.kinematics, *s)).inverse();
    double ss = 0.0;
    for (size_t j = 0; j < s->image_points.size(); ++j) {
      const Eigen::Vector3d o =
          Eigen::Vector3f(s->object_points[j].x, s->object_points[j].y, s->object_points[j].z)
              .cast<double>();
      const Eigen::Vector2d uv = out.camera.project(color_from_world * out.world_from_board * o);
      ss += (uv - Eigen::Vector2f(s->image_points[j].x, s->image_points[j].y).cast<double>())
                .squaredNorm();
    }
    sum += ss;
    n += s->image_points.size();
    out.samples.push_back(
        {s->label, s->commanded, std::sqrt(ss / std::max<size_t>(1, s->image_points.size()))});
  }
  out.rms_px = std::sqrt(sum / std::max<size_t>(1, n));
  return out;
}

Eigen::Isometry3d frontFromBoard(const MotorCalibrationInput& in, const AxisSample& s) {
  const auto color_from_board = cameraFromBoard(s.object_points, s.image_points, in.camera);
  if (!color_from_board)
    throw InvalidInput("motor axes: the board pose of capture '" + s.label + "' cannot be found");
  return in.color_from_front.inverse() * *color_from_board;
}

struct PaperAxis {
  Eigen::Vector3d direction;
  std::vector<double> residual_deg;
};

// The paper's least squares: the unit a minimising sum |(R_i - I) a|^2 over the sweep's rotations
// relative to its reference capture (the one nearest commanded 0).
PaperAxis paperAxis(const MotorCalibrationInput& in, const std::vector<AxisSample>& sweep,
                    bool is_pan, const char* name) {
  auto commanded = [&](const AxisSample& s) { return is_pan ? s.commanded.pan : s.commanded.tilt; };
  size_t ref = 0;
  for (size_t i = 1; i < sweep.size(); ++i)
    if (std::abs(commanded(sweep[i])) < std::abs(commanded(sweep[ref]))) ref = i;
  const Eigen::Isometry3d f_ref = frontFromBoard(in, sweep[ref]);
  std::vector<Eigen::Matrix3d> rel;
  std::vector<double> dcmd;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < sweep.size(); ++i) {
    if (i == ref) continue;
    // F_ref^-1 F_i = f_ref f_i^-1 (the board pose cancels).
    const Eigen::Matrix3d r = (f_ref * frontFromBoard(in, sweep[i]).inverse()).linear();
    const Eigen::Matrix3d a = r - Eigen::Matrix3d::Identity();
    m += a.transpose() * a;
    rel.push_back(r);
    dcmd.push_back(commanded(sweep[i]) - commanded(sweep[ref]));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  Eigen::Vector3d axis = eig.eigenvectors().col(0);
  // Orient it so that commanding a larger angle turns positively about it.
  double sign = 0.0;
  for (size_t i = 0; i < rel.size(); ++i) {
    const Eigen::AngleAxisd aa(rel[i]);
    sign += dcmd[i] * aa.angle() * aa.axis().dot(axis);
  }
  if (sign < 0.0) axis = -axis;
  PaperAxis out;
  out.direction = axis;
  for (const Eigen::Matrix3d& r : rel) {
    const Eigen::AngleAxisd aa(r);
    Eigen::Vector3d own = aa.axis();
    if (own.dot(axis) < 0.0) own = -own;
    out.residual_deg.push_back(radToDeg(std::acos(std::clamp(own.dot(axis), -1.0, 1.0))));
  }
  (void)name;
  return out;
}

void checkSweep(const std::vector<AxisSample>& sweep, bool is_pan,
                const MotorCalibrationOptions& o) {
  const char* name = is_pan ? "pan" : "tilt";
  if (static_cast<int>(sweep.size()) < o.min_samples)
    throw InvalidInput(std::string("motor axes: the ") + name + " sweep has " +
                       std::to_string(sweep.size()) + " captures, at least " +
                       std::to_string(o.min_samples) + " needed");
  double lo = 1e9;
  double hi = -1e9;
  for (const AxisSample& s : sweep) {
    const double moving = is_pan ? s.commanded.pan : s.commanded.tilt;
    const double held = is_pan ? s.commanded.tilt : s.commanded.pan;
    if (std::abs(held) > 1e-9)
      throw InvalidInput(std::string("motor axes: the ") + name +
                         " sweep must hold the other axis "
                         "at commanded 0 (capture '" +
                         s.label + "' does not)");
    if (s.image_points.size() < 4 || s.image_points.size() != s.object_points.size())
      throw InvalidInput("motor axes: capture '" + s.label + "' has no usable board corners");
    lo = std::min(lo, moving);
    hi = std::max(hi, moving);
  }
  if (radToDeg(hi - lo) < o.min_sweep_deg) {
    char why[200];
    std::snprintf(why, sizeof(why),
                  "motor axes: the %s sweep spans %.1f deg, at least %.1f deg needed for a "
                  "well-determined axis",
                  name, radToDeg(hi - lo), o.min_sweep_deg);
    throw InvalidInput(why);
  }
}

}  // namespace

MotorCalibrationResult calibrateMotorAxes(const MotorCalibrationInput& in,
                                          const MotorCalibrationOptions& options) {
  checkSweep(in.pan_sweep, true, options);
  checkSweep(in.tilt_sweep, false, options);
  for (const AxisSample& s : in.extra)
    if (s.image_points.size() < 4 || s.image_points.size() != s.object_points.size())
      throw InvalidInput("motor axes: capture '" + s.label + "' has no usable board corners");

  MotorCalibrationResult result;
  const PaperAxis pan = paperAxis(in, in.pan_sweep, true, "pan");
  const PaperAxis tilt = paperAxis(in, in.tilt_sweep, false, "tilt");
  result.pan_axis_residual_deg = pan.residual_deg;
  result.tilt_axis_residual_deg = tilt.residual_deg;

  PanTiltKinematics paper;
  paper.order = in.order;
  paper.pan = MotorAxis::pure(pan.direction);
  paper.tilt = MotorAxis::pure(tilt.direction);
  // Board pose from the capture nearest (0, 0), carried to world by the paper model.
  const AxisSample* nearest = &in.pan_sweep.front();
  for (const AxisSample* s : allSamples(in))
    if (std::hypot(s->commanded.pan, s->commanded.tilt) <
        std::hypot(nearest->commanded.pan, nearest->commanded.tilt))
      nearest = s;
  const Eigen::Isometry3d board0 =
      paper.worldFromFront(nearest->commanded) * frontFromBoard(in, *nearest);

  result.paper = fit(in, paper, board0, in.camera, true, false, options);
  result.full = fit(in, result.paper.kinematics, result.paper.world_from_board, in.camera, false,
                    false, options);
  if (options.refine_intrinsics)
    result.full = fit(in, result.full.kinematics, result.full.world_from_board, in.camera, false,
                      true, options);

  const double gain = result.paper.rms_px / std::max(result.full.rms_px, 1e-9);
  result.full_model_supported = gain > 1.2 && result.paper.rms_px - result.full.rms_px > 0.05;
  char verdict[300];
  if (result.full_model_supported) {
    std::snprintf(verdict, sizeof(verdict),
                  "the data supports the full model: its reprojection RMS is %.3f px against "
                  "%.3f px for the paper's (axes through the camera centre, gain 1)",
                  result.full.rms_px, result.paper.rms_px);
  } else {
    std::snprintf(verdict, sizeof(verdict),
                  "the paper's model explains the data as well as the full one (%.3f px against "
                  "%.3f px): axis offsets and gain errors are below what these captures resolve",
                  result.paper.rms_px, result.full.rms_px);
  }
  result.verdict = verdict;
  return result;
}

PanTiltKinematics toCommandedZeroGauge(const PanTiltKinematics& k,
                                       Eigen::Isometry3d* world_from_new_world) {
  const Eigen::Isometry3d f0 = k.worldFromFront(0.0, 0.0);
  PanTiltKinematics out = k;
  // See the header: the inner axis keeps its numbers; the outer is carried back by the inner
  // axis's offset rotation; offsets become 0 and the gains stay.
  if (k.order == ChainOrder::PanOuter) {
    const Eigen::Isometry3d back =
        rotationAboutLine(k.tilt.direction, k.tilt.point, -k.tilt.offset);
    out.pan.direction = back.linear() * k.pan.direction;
    out.pan.point = back * k.pan.point;
    out.pan.setWobbleVector(back.linear() * k.pan.wobbleVector());  // the same tilt, carried
  } else {
    const Eigen::Isometry3d back = rotationAboutLine(k.pan.direction, k.pan.point, -k.pan.offset);
    out.tilt.direction = back.linear() * k.tilt.direction;
    out.tilt.point = back * k.tilt.point;
    out.tilt.setWobbleVector(back.linear() * k.tilt.wobbleVector());
  }
  out.pan.offset = 0.0;
  out.tilt.offset = 0.0;
  // Points closest to the new origin, the calibration's convention.
  for (MotorAxis* a : {&out.pan, &out.tilt}) a->point -= a->direction * a->direction.dot(a->point);
  if (world_from_new_world) *world_from_new_world = f0;
  return out;
}

namespace {

// One corner's reprojection through the platform's model at angles (pan, tilt) (numeric
// derivatives: the kinematics, wobble included, are written for doubles).
struct AngleCornerCost {
  const PanTiltKinematics* motors;
  const Eigen::Isometry3d* color_from_front;
  const PinholeCamera* camera;
  Eigen::Vector3d in_world;  // the board point
  Eigen::Vector2d observed;
  bool operator()(const double* angles, double* residual) const {
    const Eigen::Vector3d p =
        *color_from_front * (motors->worldFromFront(angles[0], angles[1]).inverse() * in_world);
    if (p.z() <= 1e-6) return false;
    const Eigen::Vector2d q = camera->project(p);
    residual[0] = q.x() - observed.x();
    residual[1] = q.y() - observed.y();
    return true;
  }
};

}  // namespace

std::optional<PanTilt> anglesFromCorners(const PanTiltKinematics& motors,
                                         const Eigen::Isometry3d& color_from_front,
                                         const PinholeCamera& camera,
                                         const Eigen::Isometry3d& world_from_board,
                                         const std::vector<cv::Point3f>& points,
                                         const std::vector<cv::Point2f>& corners,
                                         const PanTilt& start, double* rms_px) {
  if (points.size() != corners.size() || points.empty()) return std::nullopt;
  double angles[2] = {start.pan, start.tilt};
  std::vector<AngleCornerCost> corners_in_world;
  corners_in_world.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    corners_in_world.push_back(
        {&motors, &color_from_front, &camera,
         world_from_board * Eigen::Vector3d(static_cast<double>(points[i].x),
                                            static_cast<double>(points[i].y),
                                            static_cast<double>(points[i].z)),
         Eigen::Vector2d(static_cast<double>(corners[i].x), static_cast<double>(corners[i].y))});
  ceres::Problem problem;
  for (const AngleCornerCost& c : corners_in_world)
    problem.AddResidualBlock(
        new ceres::NumericDiffCostFunction<AngleCornerCost, ceres::CENTRAL, 2, 2>(
            new AngleCornerCost(c)),
        new ceres::HuberLoss(2.0), angles);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 20;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable() || !std::isfinite(angles[0]) || !std::isfinite(angles[1]))
    return std::nullopt;
  if (rms_px) {
    double ss = 0.0;
    for (const AngleCornerCost& c : corners_in_world) {
      double r[2] = {0.0, 0.0};
      if (!c(angles, r)) return std::nullopt;
      ss += r[0] * r[0] + r[1] * r[1];
    }
    *rms_px = std::sqrt(ss / static_cast<double>(corners_in_world.size()));
  }
  return PanTilt{angles[0], angles[1]};
}

}  // namespace air
