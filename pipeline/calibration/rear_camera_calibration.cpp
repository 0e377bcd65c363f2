#include "calibration/rear_camera_calibration.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <array>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "calibration/camera_projection.hpp"
#include "calibration/chessboard.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace {

// One corner seen by a camera whose pose relative to world is `camera_from_world_fixed` (front:
// known from the motors) or the unknown `rear_from_world` (rear).
struct BoardCornerCost {
  BoardCornerCost(const cv::Point2f& uv, const cv::Point3f& obj, const PinholeCamera* cam,
                  const Eigen::Isometry3d& camera_from_world_fixed)
      : u(uv.x), v(uv.y), o{obj.x, obj.y, obj.z}, camera(cam), fixed(camera_from_world_fixed) {}

  template <typename T>
  void project(const T* board, const T* camera_from_world, T* res) const {
    const T xb[3] = {T(o[0]), T(o[1]), T(o[2])};
    T xw[3];
    ceres::AngleAxisRotatePoint(board, xb, xw);
    for (int i = 0; i < 3; ++i) xw[i] += board[3 + i];
    T xc[3];
    if (camera_from_world) {
      ceres::AngleAxisRotatePoint(camera_from_world, xw, xc);
      for (int i = 0; i < 3; ++i) xc[i] += camera_from_world[3 + i];
    } else {
      for (int i = 0; i < 3; ++i)
        xc[i] = fixed.linear()(i, 0) * xw[0] + fixed.linear()(i, 1) * xw[1] +
                fixed.linear()(i, 2) * xw[2] + fixed.translation()(i);
    }
    const double k[4] = {camera->fx, camera->fy, camera->cx, camera->cy};
    T uv[2];
    projectWithDistortion(k, camera->dist, xc, uv);
    res[0] = uv[0] - u;
    res[1] = uv[1] - v;
  }

  double u, v;
  double o[3];
  const PinholeCamera* camera;
  Eigen::Isometry3d fixed;
};

struct FrontCost : BoardCornerCost {
  using BoardCornerCost::BoardCornerCost;
  template <typename T>
  bool operator()(const T* board, T* res) const {
    project<T>(board, nullptr, res);
    return true;
  }
};

struct RearCost : BoardCornerCost {
  // `fixed` holds rear_color_from_rear_depth; the unknown is rear_depth_from_world.
  using BoardCornerCost::BoardCornerCost;
  template <typename T>
  bool operator()(const T* board, const T* rear_from_world, T* res) const {
    const T xb[3] = {T(o[0]), T(o[1]), T(o[2])};
    T xw[3];
    ceres::AngleAxisRotatePoint(board, xb, xw);
    for (int i = 0; i < 3; ++i) xw[i] += board[3 + i];
    T xr[3];
    ceres::AngleAxisRotatePoint(rear_from_world, xw, xr);
    for (int i = 0; i < 3; ++i) xr[i] += rear_from_world[3 + i];
    T xc[3];
    for (int i = 0; i < 3; ++i)
      xc[i] = fixed.linear()(i, 0) * xr[0] + fixed.linear()(i, 1) * xr[1] +
              fixed.linear()(i, 2) * xr[2] + fixed.translation()(i);
    const double k[4] = {camera->fx, camera->fy, camera->cx, camera->cy};
    T uv[2];
    projectWithDistortion(k, camera->dist, xc, uv);
    res[0] = uv[0] - u;
    res[1] = uv[1] - v;
    return true;
  }
};

Eigen::Isometry3d pnp(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img,
                      const PinholeCamera& cam, const std::string& what) {
  const auto pose = cameraFromBoard(obj, img, cam);
  if (!pose) throw InvalidInput("rear camera: no board pose for " + what);
  return *pose;
}

void toParams(const Eigen::Isometry3d& t, double* p) {
  const Eigen::Vector3d r = rotationVectorOf(t.linear());
  for (int i = 0; i < 3; ++i) {
    p[i] = r(i);
    p[3 + i] = t.translation()(i);
  }
}

Eigen::Isometry3d fromParams(const double* p) {
  return poseFromRotationVector({p[0], p[1], p[2]}, {p[3], p[4], p[5]});
}

}  // namespace

RearCalibrationResult calibrateRearCamera(const std::vector<SharedBoardView>& views,
                                          const PanTiltKinematics& motors,
                                          const RgbdIntrinsics& front, const RgbdIntrinsics& rear) {
  std::vector<const SharedBoardView*> usable;
  for (const SharedBoardView& v : views)
    if (v.object_points.size() >= 4 && v.front_points.size() == v.object_points.size() &&
        v.rear_points.size() == v.object_points.size())
      usable.push_back(&v);
  if (usable.empty())
    throw InvalidInput(
        "rear camera: no capture shows the board to both cameras; turn the platform "
        "until the front camera sees the board the rear camera sees");

  std::vector<std::array<double, 6>> boards(usable.size());
  std::array<double, 6> rear_from_world{};
  std::vector<Eigen::Isometry3d> front_color_from_world(usable.size());
  for (size_t k = 0; k < usable.size(); ++k) {
    const SharedBoardView& v = *usable[k];
    front_color_from_world[k] =
        front.color_from_depth * motors.worldFromFront(v.commanded).inverse();
    const Eigen::Isometry3d world_from_board =
        front_color_from_world[k].inverse() *
        pnp(v.object_points, v.front_points, front.color, "front view '" + v.label + "'");
    toParams(world_from_board, boards[k].data());
    if (k == 0) {
      const Eigen::Isometry3d rear_from_board =
          rear.color_from_depth.inverse() *
          pnp(v.object_points, v.rear_points, rear.color, "rear view '" + v.label + "'");
      toParams(rear_from_board * world_from_board.inverse(), rear_from_world.data());
    }
  }

  ceres::Problem problem;
  for (size_t k = 0; k < usable.size(); ++k) {
    const SharedBoardView& v = *usable[k];
    for (size_t j = 0; j < v.object_points.size(); ++j) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<FrontCost, 2, 6>(new FrontCost(
              v.front_points[j], v.object_points[j], &front.color, front_color_from_world[k])),
          new ceres::HuberLoss(2.0), boards[k].data());
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RearCost, 2, 6, 6>(new RearCost(
              v.rear_points[j], v.object_points[j], &rear.color, rear.color_from_depth)),
          new ceres::HuberLoss(2.0), boards[k].data(), rear_from_world.data());
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  RearCalibrationResult out;
  out.world_from_rear = fromParams(rear_from_world.data()).inverse();
  double front_ss = 0.0;
  double rear_ss = 0.0;
  size_t n = 0;
  for (size_t k = 0; k < usable.size(); ++k) {
    const SharedBoardView& v = *usable[k];
    const Eigen::Isometry3d world_from_board = fromParams(boards[k].data());
    out.world_from_board.push_back(world_from_board);
    const Eigen::Isometry3d rear_color_from_world =
        rear.color_from_depth * out.world_from_rear.inverse();
    double ss = 0.0;
    for (size_t j = 0; j < v.object_points.size(); ++j) {
      const cv::Point3f& o = v.object_points[j];
      const Eigen::Vector3d pw = world_from_board * Eigen::Vector3d(o.x, o.y, o.z);
      const double ef = (front.color.project(front_color_from_world[k] * pw) -
                         Eigen::Vector2d(v.front_points[j].x, v.front_points[j].y))
                            .squaredNorm();
      const double er = (rear.color.project(rear_color_from_world * pw) -
                         Eigen::Vector2d(v.rear_points[j].x, v.rear_points[j].y))
                            .squaredNorm();
      front_ss += ef;
      rear_ss += er;
      ss += ef + er;
    }
    n += v.object_points.size();
    out.per_view_rms_px.push_back(
        std::sqrt(ss / (2.0 * static_cast<double>(v.object_points.size()))));
  }
  out.front_rms_px = std::sqrt(front_ss / static_cast<double>(n));
  out.rear_rms_px = std::sqrt(rear_ss / static_cast<double>(n));
  return out;
}

}  // namespace air
