#include "calibration/projector_calibration.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/camera_projection.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace {

struct ProjectorCornerCost {
  ProjectorCornerCost(const cv::Point2f& uv, const Eigen::Vector3d& p)
      : u(static_cast<double>(uv.x)), v(static_cast<double>(uv.y)), x(p) {}
  template <typename T>
  bool operator()(const T* k, const T* d, const T* pose, T* res) const {
    const T xf[3] = {T(x.x()), T(x.y()), T(x.z())};
    T xp[3];
    ceres::AngleAxisRotatePoint(pose, xf, xp);
    for (int i = 0; i < 3; ++i) xp[i] += pose[3 + i];
    const T a = xp[0] / xp[2];
    const T b = xp[1] / xp[2];
    T ad;
    T bd;
    distortNormalized(d, static_cast<std::size_t>(kDistortionTerms), a, b, &ad, &bd);
    res[0] = k[0] * ad + k[2] - u;
    res[1] = k[1] * bd + k[3] - v;
    return true;
  }
  double u, v;
  Eigen::Vector3d x;
};

Eigen::Vector3d planeNormal(const std::vector<Eigen::Vector3d>& pts, double* thickness) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / static_cast<double>(pts.size()));
  if (thickness) *thickness = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
  return eig.eigenvectors().col(0);
}

// Direct linear transform for a general (non-coplanar) point set, then K [R|t] by RQ.
bool dltInitialise(const std::vector<cv::Point2f>& uv, const std::vector<Eigen::Vector3d>& xyz,
                   Eigen::Matrix3d* k, Eigen::Isometry3d* projector_from_front) {
  // Normalise for conditioning (Hartley).
  Eigen::Vector3d c3 = Eigen::Vector3d::Zero();
  Eigen::Vector2d c2 = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < xyz.size(); ++i) {
    c3 += xyz[i];
    c2 += Eigen::Vector2d(uv[i].x, uv[i].y);
  }
  c3 /= static_cast<double>(xyz.size());
  c2 /= static_cast<double>(xyz.size());
  double s3 = 0.0;
  double s2 = 0.0;
  for (size_t i = 0; i < xyz.size(); ++i) {
    s3 += (xyz[i] - c3).norm();
    s2 += (Eigen::Vector2d(uv[i].x, uv[i].y) - c2).norm();
  }
  s3 = std::sqrt(3.0) * static_cast<double>(xyz.size()) / s3;
  s2 = std::sqrt(2.0) * static_cast<double>(xyz.size()) / s2;
  Eigen::MatrixXd a(2 * xyz.size(), 12);
  for (size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3d p = (xyz[i] - c3) * s3;
    const Eigen::Vector2d q = (Eigen::Vector2d(uv[i].x, uv[i].y) - c2) * s2;
    const Eigen::RowVector4d ph(p.x(), p.y(), p.z(), 1.0);
    a.row(static_cast<Eigen::Index>(2 * i)) << ph, Eigen::RowVector4d::Zero(), -q.x() * ph;
    a.row(static_cast<Eigen::Index>(2 * i + 1)) << Eigen::RowVector4d::Zero(), ph, -q.y() * ph;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd h = svd.matrixV().col(11);
  Eigen::Matrix<double, 3, 4> pn;
  pn << h.segment<4>(0).transpose(), h.segment<4>(4).transpose(), h.segment<4>(8).transpose();
  Eigen::Matrix3d t2;
  t2 << s2, 0, -s2 * c2.x(), 0, s2, -s2 * c2.y(), 0, 0, 1;
  Eigen::Matrix4d t3 = Eigen::Matrix4d::Identity();
  t3.topLeftCorner<3, 3>() *= s3;
  t3.topRightCorner<3, 1>() = -s3 * c3;
  const Eigen::Matrix<double, 3, 4> p = t2.inverse() * pn * t3;
  cv::Matx34d pc;
  for (int r = 0; r < 3; ++r)
    for (int cc = 0; cc < 4; ++cc) pc(r, cc) = p(r, cc);
  cv::Mat kk;
  cv::Mat rr;
  cv::Mat tt;
  cv::decomposeProjectionMatrix(pc, kk, rr, tt);
  Eigen::Matrix3d ke;
  Eigen::Matrix3d re;
  for (int r = 0; r < 3; ++r)
    for (int cc = 0; cc < 3; ++cc) {
      ke(r, cc) = kk.at<double>(r, cc);
      re(r, cc) = rr.at<double>(r, cc);
    }
  ke /= ke(2, 2);
  // Camera centre from the homogeneous 4-vector.
  const Eigen::Vector3d centre(tt.at<double>(0) / tt.at<double>(3),
                               tt.at<double>(1) / tt.at<double>(3),
                               tt.at<double>(2) / tt.at<double>(3));
  if (re.determinant() < 0) re = -re;
  // Make the focal lengths positive (RQ's sign ambiguity).
  for (int i = 0; i < 2; ++i)
    if (ke(i, i) < 0) {
      ke.col(i) = -ke.col(i);
      re.row(i) = -re.row(i);
    }
  if (re.determinant() < 0) return false;
  projector_from_front->linear() = re;
  projector_from_front->translation() = -re * centre;
  *k = ke;
  return std::isfinite(ke(0, 0)) && ke(0, 0) > 0 && ke(1, 1) > 0;
}

}  // namespace

ProjectorCalibrationResult calibrateProjector(const std::vector<ProjectorView>& views,
                                              cv::Size projector_size,
                                              const ProjectorCalibrationOptions& options) {
  std::vector<const ProjectorView*> usable;
  for (const ProjectorView& v : views)
    if (v.projector_points.size() >= 6 && v.projector_points.size() == v.front_points.size())
      usable.push_back(&v);
  if (static_cast<int>(usable.size()) < options.min_views)
    throw InvalidInput("projector: " + std::to_string(usable.size()) +
                       " usable projected-pattern views, at least " +
                       std::to_string(options.min_views) + " needed");
  // Non-coplanarity: the views' planes must not all share one orientation.
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(usable.size());
  for (const ProjectorView* v : usable) normals.push_back(planeNormal(v->front_points, nullptr));
  double spread = 0.0;
  for (size_t i = 0; i < normals.size(); ++i)
    for (size_t j = i + 1; j < normals.size(); ++j)
      spread = std::max(spread,
                        radToDeg(std::acos(std::min(1.0, std::abs(normals[i].dot(normals[j]))))));
  if (spread < options.min_normal_spread_deg) {
    char why[240];
    std::snprintf(why, sizeof(why),
                  "projector: all views lie on planes within %.1f deg of each other (coplanar); "
                  "turn the platform or use another surface so the planes differ by at least "
                  "%.0f deg",
                  spread, options.min_normal_spread_deg);
    throw InvalidInput(why);
  }

  std::vector<cv::Point2f> uv;
  std::vector<Eigen::Vector3d> xyz;
  for (const ProjectorView* v : usable) {
    uv.insert(uv.end(), v->projector_points.begin(), v->projector_points.end());
    xyz.insert(xyz.end(), v->front_points.begin(), v->front_points.end());
  }
  Eigen::Matrix3d k0;
  Eigen::Isometry3d projector_from_front = Eigen::Isometry3d::Identity();
  if (!dltInitialise(uv, xyz, &k0, &projector_from_front))
    throw InvalidInput("projector: the correspondences do not determine a projector (DLT failed)");

  double k[4] = {k0(0, 0), k0(1, 1), k0(0, 2), k0(1, 2)};
  double d[kDistortionTerms] = {};
  double pose[6];
  const Eigen::Vector3d rv = rotationVectorOf(projector_from_front.linear());
  for (int i = 0; i < 3; ++i) {
    pose[i] = rv(i);
    pose[3 + i] = projector_from_front.translation()(i);
  }
  // First with the 5-term model (k3 as asked); then, with the thin-prism terms asked for, again
  // with them free under their prior, weighted by the first solve's RMS as the corners' noise.
  const std::size_t terms = options.estimate_thin_prism ? 12 : 5;
  bool usable_solution = false;
  std::string solver_report;
  auto solve = [&](bool prism, double noise_px) {
    ceres::Problem problem;
    for (size_t i = 0; i < uv.size(); ++i)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ProjectorCornerCost, 2, 4, kDistortionTerms, 6>(
              new ProjectorCornerCost(uv[i], xyz[i])),
          new ceres::HuberLoss(1.5), k, d, pose);
    std::vector<int> held = unusedDistortionTerms(prism ? 12 : 5, false);
    if (!options.estimate_k3) held.insert(held.begin(), 4);
    problem.SetManifold(d, new ceres::SubsetManifold(kDistortionTerms, held));
    if (prism && options.thin_prism_sigma > 0.0)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ThinPrismPrior, 4, kDistortionTerms>(
                                   new ThinPrismPrior{noise_px / options.thin_prism_sigma}),
                               nullptr, d);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 300;
    so.function_tolerance = 1e-13;
    so.parameter_tolerance = 1e-13;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    usable_solution = summary.IsSolutionUsable();
    solver_report = summary.BriefReport();
    // The corners' RMS (the Huber loss's cost is not it).
    double ss = 0.0;
    for (size_t i = 0; i < uv.size(); ++i) {
      double r[2];
      ProjectorCornerCost(uv[i], xyz[i])(k, d, pose, r);
      ss += r[0] * r[0] + r[1] * r[1];
    }
    return std::sqrt(ss / static_cast<double>(std::max<size_t>(uv.size(), 1)));
  };
  const double first_rms = solve(false, 0.0);
  if (options.estimate_thin_prism) solve(true, std::max(first_rms, 0.01));

  ProjectorCalibrationResult out;
  out.projector.width = projector_size.width;
  out.projector.height = projector_size.height;
  out.projector.fx = k[0];
  out.projector.fy = k[1];
  out.projector.cx = k[2];
  out.projector.cy = k[3];
  out.projector.dist = truncatedDistortion(d, terms);
  out.front_from_projector =
      poseFromRotationVector({pose[0], pose[1], pose[2]}, {pose[3], pose[4], pose[5]}).inverse();
  const Eigen::Isometry3d p_from_f = out.front_from_projector.inverse();
  double ss = 0.0;
  size_t n = 0;
  for (const ProjectorView* v : usable) {
    double vs = 0.0;
    for (size_t i = 0; i < v->front_points.size(); ++i) {
      const Eigen::Vector2d pr = out.projector.project(p_from_f * v->front_points[i]);
      const Eigen::Vector2d e =
          pr - Eigen::Vector2d(v->projector_points[i].x, v->projector_points[i].y);
      vs += e.squaredNorm();
      out.residual_at.push_back(v->projector_points[i]);
      out.residual.emplace_back(static_cast<float>(e.x()), static_cast<float>(e.y()));
    }
    ss += vs;
    n += v->front_points.size();
    out.per_view_rms_px.push_back(std::sqrt(vs / static_cast<double>(v->front_points.size())));
  }
  out.rms_px = std::sqrt(ss / static_cast<double>(n));
  const std::string why = out.projector.invalidReason();
  if (!why.empty() || !usable_solution)
    throw InvalidInput("projector: the calibration did not converge (" +
                       (why.empty() ? solver_report : why) + ")");
  return out;
}

// A linear range below this is noise of the 8-bit encoding near black (~20 grey levels encoded).
constexpr float kMinLinearRange = 0.004f;

cv::Mat normalisedProjection(const cv::Mat& image, const cv::Mat& white, const cv::Mat& black,
                             double camera_gamma, double min_contrast, double* lit_fraction) {
  if (image.empty() || image.size() != white.size() || image.size() != black.size() ||
      image.type() != white.type() || image.type() != black.type() ||
      (image.type() != CV_8UC3 && image.type() != CV_8UC1))
    throw InvalidInput(
        "projected pattern: the pattern's, the white and the black image must be 8-bit images of "
        "one size");
  // 8-bit encoded -> linear, by a table.
  cv::Mat lut(1, 256, CV_32F);
  for (int i = 0; i < 256; ++i)
    lut.at<float>(i) = static_cast<float>(std::pow(i / 255.0, std::max(camera_gamma, 0.1)));
  auto linear = [&](const cv::Mat& m) {
    cv::Mat g = m;
    if (m.channels() == 3) cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
    cv::Mat out;
    cv::LUT(g, lut, out);
    return out;
  };
  const cv::Mat i = linear(image);
  const cv::Mat b = linear(black);
  const cv::Mat range = linear(white) - b;
  // The brightest lit pixels' range, robust to a few saturated or specular ones.
  std::vector<float> sorted(range.begin<float>(), range.end<float>());
  const auto k = static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
  // Relative to the brightest, and never below what 8-bit noise near black makes (a projector
  // that lights nothing leaves only noise in the range).
  const float floor =
      std::max(static_cast<float>(min_contrast) * sorted[static_cast<size_t>(k)], kMinLinearRange);
  cv::Mat out(image.size(), CV_8UC1);
  size_t lit = 0;
  for (int y = 0; y < out.rows; ++y) {
    const float* pi = i.ptr<float>(y);
    const float* pb = b.ptr<float>(y);
    const float* pr = range.ptr<float>(y);
    std::uint8_t* po = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (!(pr[x] > floor)) {
        po[x] = 128;
        continue;
      }
      ++lit;
      const float v = std::clamp((pi[x] - pb[x]) / pr[x], 0.0f, 1.0f);
      po[x] = static_cast<std::uint8_t>(std::lround(255.0f * v));
    }
  }
  if (lit_fraction) *lit_fraction = static_cast<double>(lit) / static_cast<double>(out.total());
  return out;
}

bool cornerPointFromDepth(const cv::Point2f& color_corner, const cv::Mat& depth,
                          const RgbdIntrinsics& camera, Eigen::Vector3d* point_front,
                          double radius_px, double max_rms_m) {
  // Search the depth image around where the corner's ray crosses a nominal depth; the radius in
  // depth pixels follows from the focal lengths.
  const Eigen::Vector3d ray_color = camera.color.rayThrough({color_corner.x, color_corner.y});
  const Eigen::Isometry3d depth_from_color = camera.color_from_depth.inverse();
  std::vector<Eigen::Vector3d> pts;
  // Two passes: a coarse location of the corner in the depth image from the median depth nearby.
  const double scale = camera.depth.fx / camera.color.fx;
  const int r_depth = std::max(3, static_cast<int>(std::ceil(radius_px * scale * 1.5)));
  const Eigen::Vector3d guess = depth_from_color * (ray_color * 2.0);
  const Eigen::Vector2d centre = camera.depth.project(guess);
  const int half = r_depth * 4;  // wide window: the guess depth may be off; color test below
  for (int y = static_cast<int>(centre.y()) - half; y <= static_cast<int>(centre.y()) + half; ++y) {
    if (y < 0 || y >= depth.rows) continue;
    for (int x = static_cast<int>(centre.x()) - half; x <= static_cast<int>(centre.x()) + half;
         ++x) {
      if (x < 0 || x >= depth.cols) continue;
      // The depth camera's range bias out (rig.yaml depth_correction).
      const float z = camera.depth_correction.corrected(depth.at<float>(y, x));
      if (!(z > 0.0f)) continue;
      const Eigen::Vector3d p = camera.depth.unproject({x, y}, static_cast<double>(z));
      const Eigen::Vector2d c = camera.color.project(camera.color_from_depth * p);
      if ((c - Eigen::Vector2d(color_corner.x, color_corner.y)).norm() <= radius_px)
        pts.push_back(p);
    }
  }
  if (pts.size() < 12) return false;
  // Fit, drop points beyond 2.5 sigma, refit.
  for (int pass = 0; pass < 2; ++pass) {
    double thick = 0.0;
    const Eigen::Vector3d n = planeNormal(pts, &thick);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : pts) c += p;
    c /= static_cast<double>(pts.size());
    if (pass == 1) {
      if (thick > max_rms_m) return false;
      // Intersect the color ray (in the depth frame) with the plane.
      const Eigen::Vector3d o = depth_from_color.translation();
      const Eigen::Vector3d dir = depth_from_color.linear() * ray_color;
      const double denom = n.dot(dir);
      if (std::abs(denom) < 1e-9) return false;
      *point_front = o + dir * (n.dot(c - o) / denom);
      return true;
    }
    std::vector<Eigen::Vector3d> kept;
    for (const auto& p : pts)
      if (std::abs(n.dot(p - c)) <= 2.5 * std::max(thick, 1e-4)) kept.push_back(p);
    if (kept.size() < 12) return false;
    pts.swap(kept);
  }
  return false;
}

}  // namespace air
