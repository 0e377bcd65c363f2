#include "calibration/board_geometry.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "calibration/chessboard.hpp"

namespace air {

namespace {

bool samePoint(const cv::Point3f& a, const cv::Point3f& b) {
  return std::abs(a.x - b.x) < 1e-7f && std::abs(a.y - b.y) < 1e-7f && std::abs(a.z - b.z) < 1e-7f;
}

// One corner of the board, released by `offset` in its plane and lifted by the shape, seen by a
// camera of OpenCV's full model.
struct BoardCornerCost {
  BoardCornerCost(const cv::Point2f& uv, const cv::Point3f& p, double xi_, double eta_)
      : u(static_cast<double>(uv.x)),
        v(static_cast<double>(uv.y)),
        x(static_cast<double>(p.x)),
        y(static_cast<double>(p.y)),
        z0(static_cast<double>(p.z)),
        xi(xi_),
        eta(eta_) {}
  template <typename T>
  bool operator()(const T* k, const T* d, const T* pose, const T* shape, const T* offset,
                  T* res) const {
    const T z = T(z0) + shape[0] * xi * xi + shape[1] * eta * eta + shape[2] * xi * eta +
                shape[3] * xi * xi * eta * eta;
    const T xb[3] = {T(x) + offset[0], T(y) + offset[1], z};
    T xc[3];
    ceres::AngleAxisRotatePoint(pose, xb, xc);
    for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
    T uv[2];
    projectWithDistortionParams(k, d, xc, uv);
    res[0] = uv[0] - u;
    res[1] = uv[1] - v;
    return true;
  }
  double u, v, x, y, z0, xi, eta;
};

template <int N>
struct GaussianPrior {
  double weight;
  template <typename T>
  bool operator()(const T* p, T* res) const {
    for (int i = 0; i < N; ++i) res[i] = weight * p[i];
    return true;
  }
};

// The print's offsets held off a set of the grid's smooth deformations (residual: weight x
// modes^T offsets, the modes orthonormal over the corners): always its similarity (a shift, turn
// and scale of the whole print, which the poses take: the gauge), and with hold_smooth_part the
// rest of a linearised homography (a linear map and the two projective terms: 8 modes), which
// is what a change of principal point or focal length does to each view's board, so that
// offsets free in it trade against a free lens (14 views at 0.1 px: the principal point 2-3 px
// off, against 0.9 px with the print taken as exact) but take up the print's own smooth error
// (the shipped intrinsics board: cy 3.1 px off held, 0.4 free).
class SmoothPrintConstraint final : public ceres::CostFunction {
 public:
  SmoothPrintConstraint(const std::vector<cv::Point3f>& points, double weight, bool similarity_only)
      : weight_(weight), modes_count_(similarity_only ? 4 : 8) {
    const std::size_t n = points.size();
    double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
    for (const cv::Point3f& p : points) {
      x0 = std::min(x0, double(p.x));
      x1 = std::max(x1, double(p.x));
      y0 = std::min(y0, double(p.y));
      y1 = std::max(y1, double(p.y));
    }
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2 * static_cast<Eigen::Index>(n), modes_count_);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = x1 > x0 ? (2.0 * double(points[i].x) - x0 - x1) / (x1 - x0) : 0.0;
      const double y = y1 > y0 ? (2.0 * double(points[i].y) - y0 - y1) / (y1 - y0) : 0.0;
      const auto r = static_cast<Eigen::Index>(2 * i);
      if (modes_count_ == 4) {
        m.row(r) << 1, 0, -y, x;
        m.row(r + 1) << 0, 1, x, y;
      } else {
        m.row(r) << 1, x, y, 0, 0, 0, x * x, x * y;
        m.row(r + 1) << 0, 0, 0, 1, x, y, x * y, y * y;
      }
    }
    modes_ = Eigen::HouseholderQR<Eigen::MatrixXd>(m).householderQ() *
             Eigen::MatrixXd::Identity(m.rows(), modes_count_);
    set_num_residuals(modes_count_);
    for (std::size_t i = 0; i < n; ++i) mutable_parameter_block_sizes()->push_back(2);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const auto n = static_cast<std::size_t>(modes_.rows() / 2);
    for (int k = 0; k < modes_count_; ++k) {
      double sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const auto r = static_cast<Eigen::Index>(2 * i);
        sum += modes_(r, k) * parameters[i][0] + modes_(r + 1, k) * parameters[i][1];
      }
      residuals[k] = weight_ * sum;
    }
    if (jacobians)
      for (std::size_t i = 0; i < n; ++i) {
        if (!jacobians[i]) continue;
        const auto r = static_cast<Eigen::Index>(2 * i);
        for (int k = 0; k < modes_count_; ++k) {
          jacobians[i][2 * k] = weight_ * modes_(r, k);
          jacobians[i][2 * k + 1] = weight_ * modes_(r + 1, k);
        }
      }
    return true;
  }

 private:
  double weight_;
  int modes_count_;
  Eigen::MatrixXd modes_;  // 2n x 8, orthonormal columns
};

struct Layout {
  std::vector<cv::Point3f> points;           // distinct nominal points
  std::vector<std::vector<std::size_t>> of;  // per view, per corner: index into points
};

Layout layoutOf(const std::vector<BoardFitView>& views) {
  Layout l;
  for (const BoardFitView& v : views) {
    std::vector<std::size_t> idx;
    for (const cv::Point3f& p : *v.object_points) {
      std::size_t i = 0;
      while (i < l.points.size() && !samePoint(l.points[i], p)) ++i;
      if (i == l.points.size()) l.points.push_back(p);
      idx.push_back(i);
    }
    l.of.push_back(std::move(idx));
  }
  return l;
}

}  // namespace

// ------------------------------------------------------------------ BoardGeometry

cv::Point3f BoardGeometry::point(const cv::Point3f& p) const {
  for (std::size_t i = 0; i < nominal.size(); ++i)
    if (samePoint(nominal[i], p)) {
      const double x = static_cast<double>(p.x), y = static_cast<double>(p.y);
      const cv::Point2f o = offsets.empty() ? cv::Point2f(0.0f, 0.0f) : offsets[i];
      return {p.x + o.x, p.y + o.y, p.z + static_cast<float>(shape.z(x, y))};
    }
  return p;
}

std::vector<cv::Point3f> BoardGeometry::apply(const std::vector<cv::Point3f>& points) const {
  std::vector<cv::Point3f> out;
  out.reserve(points.size());
  for (const cv::Point3f& p : points) out.push_back(point(p));
  return out;
}

double BoardGeometry::printRms() const {
  double s = 0.0;
  for (const cv::Point2f& o : offsets) s += static_cast<double>(o.dot(o));
  return offsets.empty() ? 0.0 : std::sqrt(s / static_cast<double>(offsets.size()));
}

double BoardGeometry::printMax() const {
  double m = 0.0;
  for (const cv::Point2f& o : offsets) m = std::max(m, std::hypot(double(o.x), double(o.y)));
  return m;
}

namespace {
std::vector<double> planeDistances(const BoardGeometry& g) {
  std::vector<Eigen::Vector3d> pts;
  for (const cv::Point3f& p : g.nominal) {
    const double x = static_cast<double>(p.x), y = static_cast<double>(p.y);
    pts.emplace_back(x, y, static_cast<double>(p.z) + g.shape.z(x, y));
  }
  std::vector<double> out;
  if (pts.size() < 3) return out;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : pts) centroid += p / static_cast<double>(pts.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::Vector3d normal =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
  for (const auto& p : pts) out.push_back(std::abs((p - centroid).dot(normal)));
  return out;
}
}  // namespace

double BoardGeometry::flatnessMax() const {
  double m = 0.0;
  for (const double d : planeDistances(*this)) m = std::max(m, d);
  return m;
}

double BoardGeometry::flatnessRms() const {
  const std::vector<double> d = planeDistances(*this);
  double s = 0.0;
  for (const double x : d) s += x * x;
  return d.empty() ? 0.0 : std::sqrt(s / static_cast<double>(d.size()));
}

std::string BoardGeometry::summary() const {
  if (empty()) return "the board taken as printed nominally (too few views to estimate it)";
  char buf[200];
  if (released())
    std::snprintf(buf, sizeof(buf),
                  "the board %.2f mm out of flat, its print %.3f mm RMS off the nominal grid "
                  "(%.3f max) over %zu corners",
                  1e3 * flatnessMax(), 1e3 * printRms(), 1e3 * printMax(), nominal.size());
  else
    std::snprintf(buf, sizeof(buf), "the board %.2f mm out of flat", 1e3 * flatnessMax());
  return buf;
}

BoardFitCamera BoardFitCamera::held(const PinholeCamera& camera) {
  BoardFitCamera c;
  c.k = {camera.fx, camera.fy, camera.cx, camera.cy};
  c.d = fullDistortion(camera.dist);
  return c;
}

// ------------------------------------------------------------------ the joint fit

BoardFitResult fitBoard(std::vector<BoardFitCamera>& cameras, std::vector<BoardFitView>& views,
                        const BoardFitOptions& o) {
  BoardFitResult result;
  if (views.empty()) return result;
  const Layout layout = layoutOf(views);
  BoardShape shape;
  shape.x0 = shape.y0 = 1e30;
  shape.x1 = shape.y1 = -1e30;
  for (const cv::Point3f& p : layout.points) {
    shape.x0 = std::min(shape.x0, static_cast<double>(p.x));
    shape.x1 = std::max(shape.x1, static_cast<double>(p.x));
    shape.y0 = std::min(shape.y0, static_cast<double>(p.y));
    shape.y1 = std::max(shape.y1, static_cast<double>(p.y));
  }
  if (!(shape.x1 > shape.x0) || !(shape.y1 > shape.y0)) return result;
  std::vector<std::array<double, 2>> offsets(layout.points.size(), {0.0, 0.0});

  // Residuals of every corner at the current parameters.
  auto residuals = [&](const std::vector<BoardFitCamera>& cameras_at,
                       const std::vector<BoardFitView>& views_at, std::vector<double>* per_view) {
    double total = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < views_at.size(); ++i) {
      const BoardFitView& v = views_at[i];
      const BoardFitCamera& c = cameras_at[v.camera];
      double sum = 0.0;
      for (std::size_t j = 0; j < v.image_points->size(); ++j) {
        const cv::Point3f& p = (*v.object_points)[j];
        const BoardCornerCost cost((*v.image_points)[j], p, shape.xi(static_cast<double>(p.x)),
                                   shape.eta(static_cast<double>(p.y)));
        double r[2];
        cost(c.k.data(), c.d.data(), v.pose.data(), shape.terms.data(),
             offsets[layout.of[i][j]].data(), r);
        sum += r[0] * r[0] + r[1] * r[1];
      }
      if (per_view)
        per_view->push_back(
            std::sqrt(sum / static_cast<double>(std::max<std::size_t>(v.image_points->size(), 1))));
      total += sum;
      n += v.image_points->size();
    }
    return std::sqrt(total / static_cast<double>(std::max<std::size_t>(n, 1)));
  };
  std::size_t observations = 0;
  for (const BoardFitView& v : views) observations += 2 * v.image_points->size();
  std::size_t parameters = 6 * views.size() + (o.estimate_shape ? 4 : 0) +
                           (o.release_points ? 2 * layout.points.size() : 0);
  for (const BoardFitCamera& c : cameras)
    if (c.free) parameters += 4 + kDistortionTerms - c.unused_terms.size();

  // Work on copies: nothing changes unless the fit is usable.
  std::vector<BoardFitCamera> cams = cameras;
  std::vector<BoardFitView> vs = views;
  double noise = std::max(residuals(cams, vs, nullptr), 0.01);
  for (int pass = 0; pass < 2; ++pass) {
    ceres::Problem problem;
    for (std::size_t i = 0; i < vs.size(); ++i) {
      BoardFitView& v = vs[i];
      BoardFitCamera& c = cams[v.camera];
      for (std::size_t j = 0; j < v.image_points->size(); ++j) {
        const cv::Point3f& p = (*v.object_points)[j];
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<BoardCornerCost, 2, 4, kDistortionTerms, 6, 4, 2>(
                new BoardCornerCost((*v.image_points)[j], p, shape.xi(static_cast<double>(p.x)),
                                    shape.eta(static_cast<double>(p.y)))),
            nullptr, c.k.data(), c.d.data(), v.pose.data(), shape.terms.data(),
            offsets[layout.of[i][j]].data());
      }
    }
    for (BoardFitCamera& c : cams) {
      if (!problem.HasParameterBlock(c.k.data())) continue;
      if (!c.free) {
        problem.SetParameterBlockConstant(c.k.data());
        problem.SetParameterBlockConstant(c.d.data());
        continue;
      }
      if (!c.unused_terms.empty())
        problem.SetManifold(c.d.data(),
                            new ceres::SubsetManifold(kDistortionTerms, c.unused_terms));
      if (c.thin_prism_sigma > 0.0)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<ThinPrismPrior, 4, kDistortionTerms>(
                new ThinPrismPrior{noise / c.thin_prism_sigma}),
            nullptr, c.d.data());
    }
    if (!o.estimate_shape) {
      problem.SetParameterBlockConstant(shape.terms.data());
    } else if (o.shape_sigma_m > 0.0) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GaussianPrior<4>, 4, 4>(
                                   new GaussianPrior<4>{noise / o.shape_sigma_m}),
                               nullptr, shape.terms.data());
    }
    for (auto& off : offsets) {
      if (!problem.HasParameterBlock(off.data())) continue;
      if (!o.release_points || !(o.print_sigma_m > 0.0))
        problem.SetParameterBlockConstant(off.data());
      else
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GaussianPrior<2>, 2, 2>(
                                     new GaussianPrior<2>{noise / o.print_sigma_m}),
                                 nullptr, off.data());
    }
    if (o.release_points && o.print_sigma_m > 0.0 && layout.points.size() > 4) {
      std::vector<double*> blocks;
      blocks.reserve(offsets.size());
      for (auto& off : offsets) blocks.push_back(off.data());
      // A hard constraint in all but name: a thousand times the prior's weight.
      problem.AddResidualBlock(
          new SmoothPrintConstraint(layout.points, 1e3 * noise / o.print_sigma_m,
                                    !o.hold_smooth_part),
          nullptr, blocks);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_SCHUR;
    so.max_num_iterations = 100;
    so.function_tolerance = 1e-12;
    so.parameter_tolerance = 1e-12;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (!summary.IsSolutionUsable()) return result;
    // The corners' noise from the residuals, corrected for the parameters fitted to them.
    const double rms = residuals(cams, vs, nullptr);
    const double dof = static_cast<double>(observations) -
                       std::min(static_cast<double>(parameters), 0.5 * double(observations));
    noise = std::max(rms * std::sqrt(static_cast<double>(observations) / dof), 0.01);
  }
  cameras = cams;
  views = vs;
  std::vector<double> per_view;
  result.rms_px = residuals(cameras, views, &per_view);
  for (std::size_t i = 0; i < views.size(); ++i) views[i].rms_px = per_view[i];
  result.noise_px = noise;
  result.usable = true;
  BoardGeometry& g = result.geometry;
  g.shape = shape;
  g.nominal = layout.points;
  g.views = static_cast<int>(views.size());
  if (o.release_points)
    for (const auto& off : offsets)
      g.offsets.emplace_back(static_cast<float>(off[0]), static_cast<float>(off[1]));
  return result;
}

BoardGeometry estimateBoardGeometry(const std::vector<CameraBoardView>& in,
                                    const BoardFitOptions& options, int min_views) {
  std::vector<BoardFitCamera> cameras;
  std::vector<const PinholeCamera*> seen;
  std::vector<BoardFitView> views;
  for (const CameraBoardView& v : in) {
    if (!v.camera || !v.image_points || !v.object_points || v.image_points->size() < 6 ||
        v.image_points->size() != v.object_points->size())
      continue;
    const auto pose = cameraFromBoard(*v.object_points, *v.image_points, *v.camera);
    if (!pose) continue;
    std::size_t c = 0;
    while (c < seen.size() && seen[c] != v.camera) ++c;
    if (c == seen.size()) {
      seen.push_back(v.camera);
      cameras.push_back(BoardFitCamera::held(*v.camera));
    }
    BoardFitView fv;
    fv.camera = c;
    fv.image_points = v.image_points;
    fv.object_points = v.object_points;
    const Eigen::AngleAxisd aa(pose->linear());
    const Eigen::Vector3d r = aa.angle() * aa.axis();
    fv.pose = {r.x(),
               r.y(),
               r.z(),
               pose->translation().x(),
               pose->translation().y(),
               pose->translation().z()};
    views.push_back(fv);
  }
  if (static_cast<int>(views.size()) < min_views) return {};
  BoardFitResult r = fitBoard(cameras, views, options);
  return r.usable ? r.geometry : BoardGeometry{};
}

}  // namespace air
