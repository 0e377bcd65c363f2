// User-perspective projection: Kooima's off-axis frustum against the paper's A_user (eq. 5),
// the screen corners, points on the screen, the pass-1 pixel convention and the validity checks.
#include <gtest/gtest.h>

#include <random>

#include "geometry/pose.hpp"
#include "projection/off_axis_view.hpp"

namespace air {
namespace {

// A screen 1.6 x 0.9 m, tilted and turned, 2 m in front of the world origin.
VirtualScreen tiltedScreen() {
  const Eigen::Matrix3d r = rotationFromEulerDegrees({12.0, -25.0, 7.0});
  const Eigen::Vector3d c(0.2, -0.1, 2.0);
  const Eigen::Vector3d right = r * Eigen::Vector3d(1, 0, 0);
  const Eigen::Vector3d up = r * Eigen::Vector3d(0, -1, 0);  // world y points down
  VirtualScreen s;
  s.lower_left = c - 0.8 * right - 0.45 * up;
  s.lower_right = c + 0.8 * right - 0.45 * up;
  s.upper_left = c - 0.8 * right + 0.45 * up;
  return s;
}

// Eyes in front of the screen (on its normal's side), 0.5 to 3 m away, well off-axis.
std::vector<Eigen::Vector3d> randomEyes(const VirtualScreen& s, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> eyes;
  for (int i = 0; i < n; ++i)
    eyes.emplace_back(s.centre() + 1.5 * u(rng) * s.right() + 1.0 * u(rng) * s.up() +
                      (1.75 + 1.25 * u(rng)) * s.normal());
  return eyes;
}

Eigen::Vector3d ndc(const Eigen::Matrix4d& m, const Eigen::Vector3d& p) {
  const Eigen::Vector4d c = m * p.homogeneous();
  return c.head<3>() / c.w();
}

// The paper's A_user is Kooima's frustum for a screen in the plane z = 0 of its own frame: for
// random eyes and points, A_user's projection onto the screen plane, mapped affinely from screen
// metres to NDC, equals Kooima's NDC x and y.
TEST(OffAxisView, PaperAUserEqualsKooimaFrustum) {
  const VirtualScreen s = tiltedScreen();
  const Eigen::Isometry3d screen_from_world = worldFromScreen(s).inverse();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Eigen::Vector3d& eye : randomEyes(s, 50, 5)) {
    const Eigen::Matrix4d kooima = offAxisProjection(eye, s, 0.1, 50.0);
    const Eigen::Matrix<double, 3, 4> a_user = userPerspectiveMatrix(screen_from_world * eye);
    for (int k = 0; k < 20; ++k) {
      // Points on both sides of the screen (up to 0.4 m before it, 1.8 m behind), all in
      // front of the eye (at least 0.5 m before the screen).
      const Eigen::Vector3d p = s.centre() + 2.0 * u(rng) * s.right() + 1.5 * u(rng) * s.up() +
                                (-0.7 + 1.1 * u(rng)) * s.normal();
      const Eigen::Vector3d h = a_user * (screen_from_world * p).homogeneous();
      const Eigen::Vector2d on_screen = h.head<2>() / h.z();  // metres from pa, along vr and vu
      const Eigen::Vector3d n = ndc(kooima, p);
      // Double rounding through two different chains of products: 1e-9 of NDC's unit range.
      EXPECT_NEAR(n.x(), 2.0 * on_screen.x() / s.width() - 1.0, 1e-9);
      EXPECT_NEAR(n.y(), 2.0 * on_screen.y() / s.height() - 1.0, 1e-9);
    }
  }
}

// A_user written out: the central projection from the eye onto z = 0, checked on a known case.
TEST(OffAxisView, AUserProjectsOntoThePlaneZZero) {
  const Eigen::Vector3d eye(0.3, -0.2, 1.5);
  const Eigen::Vector3d p(1.0, 0.5, -0.5);
  const Eigen::Vector3d h = userPerspectiveMatrix(eye) * p.homogeneous();
  // The line eye + s (p - eye) meets z = 0 at s = 1.5 / 2.0 = 0.75.
  const Eigen::Vector3d expected = eye + 0.75 * (p - eye);
  EXPECT_NEAR(h.x() / h.z(), expected.x(), 1e-12);
  EXPECT_NEAR(h.y() / h.z(), expected.y(), 1e-12);
}

// The screen's corners map to the NDC corners and its centre to (0, 0), for any eye in front;
// the near and far planes map to NDC z = -1 and 1.
TEST(OffAxisView, CornersMapToNdcCorners) {
  const VirtualScreen s = tiltedScreen();
  const Eigen::Vector3d upper_right = s.lower_right + (s.upper_left - s.lower_left);
  for (const Eigen::Vector3d& eye : randomEyes(s, 30, 7)) {
    const Eigen::Matrix4d m = offAxisProjection(eye, s, 0.1, 20.0);
    // 1e-12: a few products of unit-scale doubles.
    EXPECT_TRUE(ndc(m, s.lower_left).head<2>().isApprox(Eigen::Vector2d(-1, -1), 1e-12));
    EXPECT_TRUE(ndc(m, s.lower_right).head<2>().isApprox(Eigen::Vector2d(1, -1), 1e-12));
    EXPECT_TRUE(ndc(m, s.upper_left).head<2>().isApprox(Eigen::Vector2d(-1, 1), 1e-12));
    EXPECT_TRUE(ndc(m, upper_right).head<2>().isApprox(Eigen::Vector2d(1, 1), 1e-12));
    EXPECT_LT(ndc(m, s.centre()).head<2>().norm(), 1e-12);
    // Near and far planes lie parallel to the screen at 0.1 m and 20 m from the eye.
    const Eigen::Vector3d ahead = -s.normal();
    EXPECT_NEAR(ndc(m, eye + 0.1 * ahead + 0.3 * s.right()).z(), -1.0, 1e-9);
    EXPECT_NEAR(ndc(m, eye + 20.0 * ahead - 0.7 * s.up()).z(), 1.0, 1e-9);
  }
}

// A point on the screen projects where it is on the screen, whatever the eye; and pass-1 pixels
// follow the image convention: VirtualScreen::at(s, t) lands on pixel (s W - 0.5, t H - 0.5).
TEST(OffAxisView, ScreenPointsProjectWhereTheyAreForAnyEye) {
  const VirtualScreen s = tiltedScreen();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const Eigen::Vector3d& eye : randomEyes(s, 30, 9)) {
    const OffAxisView view = OffAxisView::make(eye, s, 1280, 720);
    ASSERT_EQ(view.invalidReason(), "");
    for (int k = 0; k < 20; ++k) {
      const double a = u(rng), b = u(rng);
      const Eigen::Vector2d px = view.project(s.at(a, b));
      // 1e-8 px: double rounding over a 1280-pixel range.
      EXPECT_NEAR(px.x(), a * 1280 - 0.5, 1e-8);
      EXPECT_NEAR(px.y(), b * 720 - 0.5, 1e-8);
      EXPECT_TRUE(view.inFront(s.at(a, b)));
    }
    EXPECT_FALSE(view.inFront(eye + s.normal()));  // behind the eye
  }
}

// On-axis, Kooima's matrix is the classic symmetric frustum (gluPerspective) of a camera looking
// along -z in OpenGL eye space; here the eye looks along world +z at a screen 2 m away.
TEST(OffAxisView, OnAxisIsTheSymmetricFrustum) {
  VirtualScreen s;  // defaults: 1 x 1 m at z = 2, up = -y (world y is down)
  const Eigen::Vector3d eye(0, 0, 0);
  // vn = vr x vu = (1,0,0) x (0,-1,0) = (0,0,-1): towards the eye at the origin.
  const Eigen::Matrix4d m = offAxisProjection(eye, s, 0.5, 10.0);
  const Eigen::Vector3d p(0.2, -0.1, 4.0);
  const Eigen::Vector3d n = ndc(m, p);
  // Focal length 2 / (width 1 m at 2 m): x_ndc = 4 x / z.
  EXPECT_NEAR(n.x(), 4.0 * 0.2 / 4.0, 1e-12);
  EXPECT_NEAR(n.y(), 4.0 * 0.1 / 4.0, 1e-12);  // screen up is world -y
  const double f = 10.0, nn = 0.5;
  EXPECT_NEAR(n.z(), ((f + nn) * 4.0 - 2 * f * nn) / ((f - nn) * 4.0), 1e-12);
}

TEST(OffAxisView, InvalidViewsSayWhy) {
  const VirtualScreen s = tiltedScreen();
  const Eigen::Vector3d eye = s.centre() + 1.5 * s.normal();
  EXPECT_EQ(OffAxisView::make(eye, s, 640, 480).invalidReason(), "");
  EXPECT_NE(OffAxisView::make(s.centre() - 1.5 * s.normal(), s, 640, 480)
                .invalidReason()
                .find("in front of the virtual screen"),
            std::string::npos);
  EXPECT_NE(OffAxisView::make(eye, s, 0, 480).invalidReason().find("pass-1 size"),
            std::string::npos);
  EXPECT_NE(OffAxisView::make(eye, s, 640, 480, 0.0, 10.0).invalidReason().find("near"),
            std::string::npos);
  VirtualScreen sheared = s;
  sheared.upper_left += 0.1 * s.right();
  EXPECT_NE(OffAxisView::make(eye, sheared, 640, 480).invalidReason().find("not a rectangle"),
            std::string::npos);
}

}  // namespace
}  // namespace air
