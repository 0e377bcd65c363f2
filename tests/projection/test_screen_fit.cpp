// The projected footprint and the virtual screen fitted to it, against analytic answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "geometry/errors.hpp"
#include "projection/off_axis_view.hpp"
#include "projection/projector_footprint.hpp"
#include "projection/virtual_screen_fit.hpp"
#include "projection_scenes.hpp"

namespace air {
namespace {

using test::testEye;
using test::testProjector;
using test::testWorldFromProjector;

const Eigen::Vector3d kWallNormal(0, 0, 1);
constexpr double kWallZ = 2.5;
const Eigen::Vector3d kUp(0, -1, 0);  // world up (y points down)

Eigen::Vector3d wallHit(const PinholeCamera& p, const Eigen::Isometry3d& world_from_projector,
                        double u, double v) {
  const Eigen::Vector3d dir = world_from_projector.linear() * p.rayThrough({u, v});
  return *test::hitPlane(world_from_projector.translation(), dir, kWallNormal, kWallZ);
}

// A wall of two large triangles: the footprint holds the four corner rays' hits (the triangles
// clipped to the frustum) and nothing outside the projector image.
TEST(ProjectorFootprint, LargeTrianglesAreClippedToTheFrustum) {
  const SurfaceMesh wall = test::wallMesh(kWallZ, 8.0, 6.0, 1);
  const PinholeCamera p = testProjector(960, 540, false);
  const Eigen::Isometry3d wp = testWorldFromProjector();
  const std::vector<Eigen::Vector3d> fp = projectorFootprint(wall, p, wp);
  ASSERT_GE(fp.size(), 4u);
  const Eigen::Isometry3d pw = wp.inverse();
  for (const Eigen::Vector3d& q : fp) {
    EXPECT_NEAR(q.z(), kWallZ, 1e-5);  // on the wall (float vertices: 1e-5 m)
    const Eigen::Vector2d px = p.project(pw * q);
    // Inside the image's pixel edges, up to the rounding of the clipping (1e-6 px).
    EXPECT_GE(px.x(), -0.5 - 1e-6);
    EXPECT_LE(px.x(), p.width - 0.5 + 1e-6);
    EXPECT_GE(px.y(), -0.5 - 1e-6);
    EXPECT_LE(px.y(), p.height - 0.5 + 1e-6);
  }
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(p.width - 0.5, -0.5),
        Eigen::Vector2d(-0.5, p.height - 0.5), Eigen::Vector2d(p.width - 0.5, p.height - 0.5)}) {
    const Eigen::Vector3d hit = wallHit(p, wp, corner.x(), corner.y());
    double best = std::numeric_limits<double>::max();
    for (const Eigen::Vector3d& q : fp) best = std::min(best, (q - hit).norm());
    EXPECT_LT(best, 1e-5) << "corner " << corner.transpose();  // float wall vertices
  }
}

// A fine mesh wholly inside the frustum: every vertex is a footprint point.
TEST(ProjectorFootprint, KeepsVerticesInsideAndDropsThoseOutside) {
  const PinholeCamera p = testProjector(960, 540, false);
  const Eigen::Isometry3d wp = testWorldFromProjector();
  const SurfaceMesh wall = test::wallMesh(kWallZ, 8.0, 6.0, 40);
  const std::vector<Eigen::Vector3d> fp = projectorFootprint(wall, p, wp);
  const Eigen::Isometry3d pw = wp.inverse();
  int inside = 0;
  for (const Eigen::Vector3f& v : wall.vertices) {
    const Eigen::Vector2d px = p.project(pw * v.cast<double>());
    inside +=
        px.x() >= -0.5 && px.x() <= p.width - 0.5 && px.y() >= -0.5 && px.y() <= p.height - 0.5;
  }
  ASSERT_GT(inside, 10);
  int vertices_kept = 0;
  for (const Eigen::Vector3d& q : fp)
    for (const Eigen::Vector3f& v : wall.vertices)
      if ((q - v.cast<double>()).norm() < 1e-9) {
        ++vertices_kept;
        break;
      }
  // Clipped corners can coincide with a vertex only by chance; every inside vertex is kept.
  EXPECT_GE(vertices_kept, inside);
}

// The fitted screen: faces the eye along the mean direction, its up follows the hint, and every
// footprint point lands inside it with exactly the margin on the tight sides.
TEST(FitVirtualScreen, CoversTheFootprintWithTheMargin) {
  const PinholeCamera p = testProjector(960, 540, true);
  const Eigen::Isometry3d wp = testWorldFromProjector();
  const SurfaceMesh wall = test::wallMesh(kWallZ, 8.0, 6.0, 1);
  const std::vector<Eigen::Vector3d> fp = projectorFootprint(wall, p, wp);
  const Eigen::Vector3d eye = testEye();
  ScreenFitOptions opt;
  opt.margin = 0.05;
  const VirtualScreen s = fitVirtualScreen(eye, fp, kUp, opt);
  const OffAxisView view = OffAxisView::make(eye, s, 800, 600);
  ASSERT_EQ(view.invalidReason(), "");

  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& q : fp) mean += (q - eye).normalized();
  mean.normalize();
  EXPECT_NEAR(s.normal().dot(-mean), 1.0, 1e-12);
  const Eigen::Vector3d up_perp = (kUp - kUp.dot(mean) * mean).normalized();
  EXPECT_NEAR(s.up().dot(up_perp), 1.0, 1e-12);
  EXPECT_NEAR(s.right().dot(s.up()), 0.0, 1e-12);

  const Eigen::Matrix4d m = view.viewProjection();
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const Eigen::Vector3d& q : fp) {
    const Eigen::Vector4d c = m * q.homogeneous();
    xmin = std::min(xmin, c.x() / c.w());
    xmax = std::max(xmax, c.x() / c.w());
    ymin = std::min(ymin, c.y() / c.w());
    ymax = std::max(ymax, c.y() / c.w());
  }
  // Points span [m, 1 + m] of a (1 + 2m)-wide rectangle: NDC +-(1 - 2m / (1 + 2m)).
  const double edge = 1.0 - 2.0 * 0.05 / 1.1;
  EXPECT_NEAR(xmin, -edge, 1e-9);
  EXPECT_NEAR(xmax, edge, 1e-9);
  EXPECT_NEAR(ymin, -edge, 1e-9);
  EXPECT_NEAR(ymax, edge, 1e-9);

  // What matters: every pixel the (distorted) projector lights, seen from the eye, lies on the
  // screen. Border pixels included.
  for (int v = -1; v <= p.height; v += 9)
    for (int u = -1; u <= p.width; u += 9) {
      const double uu = std::clamp(u + 0.0, -0.5, p.width - 0.5);
      const double vv = std::clamp(v + 0.0, -0.5, p.height - 0.5);
      const Eigen::Vector2d px = view.project(wallHit(p, wp, uu, vv));
      EXPECT_GT(px.x(), -0.5);
      EXPECT_LT(px.x(), view.width - 0.5);
      EXPECT_GT(px.y(), -0.5);
      EXPECT_LT(px.y(), view.height - 0.5);
    }
}

TEST(FitVirtualScreen, AspectGrowsTheShortSide) {
  const std::vector<Eigen::Vector3d> fp = {{-1, -0.2, 3}, {1, -0.2, 3}, {-1, 0.2, 3}, {1, 0.2, 3}};
  ScreenFitOptions opt;
  opt.margin = 0.0;
  opt.aspect = 16.0 / 9.0;
  const VirtualScreen wide = fitVirtualScreen(Eigen::Vector3d::Zero(), fp, kUp, opt);
  EXPECT_NEAR(wide.width() / wide.height(), 16.0 / 9.0, 1e-12);
  EXPECT_NEAR(wide.width(), 2.0, 1e-12);  // the wide side stays tight (points at z = 3)
  opt.aspect = 0.0;
  const VirtualScreen tight = fitVirtualScreen(Eigen::Vector3d::Zero(), fp, kUp, opt);
  EXPECT_NEAR(tight.width(), 2.0, 1e-12);
  EXPECT_NEAR(tight.height(), 0.4, 1e-12);
  EXPECT_NEAR(tight.centre().z(), 3.0, 1e-12);  // at the footprint's mean depth
}

TEST(FitVirtualScreen, RefusesWhatItCannotCover) {
  const Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  EXPECT_THROW(fitVirtualScreen(eye, {}, kUp), InvalidInput);
  EXPECT_THROW(fitVirtualScreen(eye, {{0, 0, 2}}, Eigen::Vector3d::Zero()), InvalidInput);
  try {
    fitVirtualScreen(eye, {{0, 0, 2}, {0.1, 0, 2}, {0, 0, -0.5}}, kUp);
    FAIL() << "a point behind the eye must be refused";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("not in front of the eye"), std::string::npos);
  }
  ScreenFitOptions bad;
  bad.margin = -1.0;
  EXPECT_THROW(fitVirtualScreen(eye, {{0, 0, 2}}, kUp, bad), InvalidInput);
}

}  // namespace
}  // namespace air
