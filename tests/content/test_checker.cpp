// The evaluation checkerboard: its inner corners at the right world points on the screen, the
// pattern's colours around each corner, full and non-overlapping coverage, the winding.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "content/checker_content.hpp"
#include "content_test_util.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

// A 1.6 x 0.9 m screen 2 m away, turned and tilted so no axis is special.
struct TestScreen {
  Eigen::Vector3d centre{0.3, -0.2, 2.0};
  Eigen::Vector3d right, up;
  double width = 1.6, height = 0.9;
  VirtualScreen screen;
  TestScreen() {
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    right = r * Eigen::Vector3d::UnitX();
    up = r * -Eigen::Vector3d::UnitY();  // world y is down
    screen.lower_left = centre - 0.5 * width * right - 0.5 * height * up;
    screen.lower_right = centre + 0.5 * width * right - 0.5 * height * up;
    screen.upper_left = centre - 0.5 * width * right + 0.5 * height * up;
  }
  /// The world point x metres right of and y metres above the centre.
  Eigen::Vector3d at(double x, double y) const { return centre + x * right + y * up; }
};

/// The colour of the board at world point p (on the screen's plane), by ray casting.
Eigen::Vector3f colorAt(const ContentMesh& mesh, const VirtualScreen& s, const Eigen::Vector3d& p) {
  const auto hit = test::castRay(mesh, p + 0.5 * s.normal(), -s.normal());
  EXPECT_TRUE(hit.has_value()) << "nothing at " << p.transpose();
  if (!hit) return Eigen::Vector3f::Constant(-1.0F);
  return test::interpolate(mesh.colors, mesh.triangles[static_cast<std::size_t>(hit->triangle)],
                           hit->barycentric);
}

TEST(CheckerContent, InnerCornersAtTheExpectedWorldPoints) {
  const TestScreen ts;
  const CheckerContent board = makeCheckerContent(ts.screen);  // 9 x 6, margin 1 square
  // 10 x 7 squares plus a square of margin each side: 12 x 9 squares fit 1.6 x 0.9 at
  // min(1.6 / 12, 0.9 / 9) = 0.1 m; the 1.0 x 0.7 m board is centred.
  EXPECT_NEAR(board.square_m, 0.1, 1e-12);
  ASSERT_EQ(board.inner_corners.size(), 54U);
  ASSERT_EQ(board.inner_corners_screen.size(), 54U);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) {
      const Eigen::Vector3d expected = ts.at(-0.5 + 0.1 * (c + 1), 0.35 - 0.1 * (r + 1));
      const auto i = static_cast<std::size_t>(r * 9 + c);
      // Double arithmetic on metre-sized values: 1e-9 m is far below anything measurable.
      EXPECT_LT((board.inner_corners[i] - expected).norm(), 1e-9) << "corner r" << r << " c" << c;
      const Eigen::Vector2d st = board.inner_corners_screen[i];
      EXPECT_LT((ts.screen.at(st.x(), st.y()) - expected).norm(), 1e-9);
    }
}

TEST(CheckerContent, ColoursAlternateAroundEveryInnerCorner) {
  const TestScreen ts;
  CheckerOptions o;
  o.dark = Eigen::Vector3f(0.1F, 0.0F, 0.0F);
  o.light = Eigen::Vector3f(0.9F, 1.0F, 0.8F);
  o.margin = Eigen::Vector3f(0.5F, 0.5F, 1.0F);
  const CheckerContent board = makeCheckerContent(ts.screen, o);
  const ContentMesh& mesh = board.scene.meshes.at(0);
  ASSERT_EQ(mesh.colors.size(), mesh.positions.size());
  EXPECT_TRUE(mesh.uv.empty());
  EXPECT_EQ(mesh.texture, -1);
  const double q = 0.25 * board.square_m;  // a quarter square diagonally off each corner
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) {
      const Eigen::Vector3d p = board.inner_corners[static_cast<std::size_t>(r * 9 + c)];
      const Eigen::Vector3f ul = colorAt(mesh, ts.screen, p + q * (ts.up - ts.right));
      const Eigen::Vector3f ur = colorAt(mesh, ts.screen, p + q * (ts.up + ts.right));
      const Eigen::Vector3f ll = colorAt(mesh, ts.screen, p - q * (ts.up + ts.right));
      const Eigen::Vector3f lr = colorAt(mesh, ts.screen, p - q * (ts.up - ts.right));
      // Square (r, c) is up-left of inner corner (r, c); it is dark when r + c is even.
      const Eigen::Vector3f& expect_ul = (r + c) % 2 == 0 ? o.dark : o.light;
      const Eigen::Vector3f& expect_ur = (r + c) % 2 == 0 ? o.light : o.dark;
      // Flat colours: interpolation inside one quad is exact up to float rounding.
      EXPECT_LT((ul - expect_ul).norm(), 1e-5F) << r << " " << c;
      EXPECT_LT((lr - expect_ul).norm(), 1e-5F) << r << " " << c;
      EXPECT_LT((ur - expect_ur).norm(), 1e-5F) << r << " " << c;
      EXPECT_LT((ll - expect_ur).norm(), 1e-5F) << r << " " << c;
    }
  // The border: a point half a margin square outside the board, and the screen's corners.
  EXPECT_LT((colorAt(mesh, ts.screen, ts.at(0.0, 0.35 + 0.05)) - o.margin).norm(), 1e-5F);
  EXPECT_LT((colorAt(mesh, ts.screen, ts.at(-0.79, -0.44)) - o.margin).norm(), 1e-5F);
  EXPECT_LT((colorAt(mesh, ts.screen, ts.at(0.79, 0.44)) - o.margin).norm(), 1e-5F);
}

TEST(CheckerContent, CoversTheScreenExactlyOnceAndFacesTheEye) {
  const TestScreen ts;
  const CheckerContent board = makeCheckerContent(ts.screen);
  const ContentMesh& mesh = board.scene.meshes.at(0);
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = test::faceNormal(mesh, t);
    area += 0.5 * n.norm();
    // Front faces towards the screen's normal (towards the eye that looks at it).
    EXPECT_GT(n.normalized().dot(ts.screen.normal()), 0.999999);
  }
  // Float vertices on a 1.6 m screen: areas agree to ~1e-6 relative.
  EXPECT_NEAR(area, ts.width * ts.height, 1e-5);
  for (const auto& p : mesh.positions) {
    const Eigen::Vector3d d = p.cast<double>() - ts.centre;
    EXPECT_NEAR(d.dot(ts.screen.normal()), 0.0, 1e-6);  // on the plane (float rounding)
    EXPECT_LE(std::abs(d.dot(ts.right)), 0.5 * ts.width + 1e-6);
    EXPECT_LE(std::abs(d.dot(ts.up)), 0.5 * ts.height + 1e-6);
  }
  // Every probe (off the squares' edges) is covered by exactly one triangle: no gaps, no overlap.
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 25; ++j) {
      const Eigen::Vector3d p = ts.at(-0.8 + (i + 0.37) * 0.04, -0.45 + (j + 0.41) * 0.036);
      EXPECT_EQ(test::countHits(mesh, p + ts.screen.normal(), -ts.screen.normal()), 1)
          << "probe " << i << " " << j;
    }
}

TEST(CheckerContent, FixedSquareSizeAndMargins) {
  const TestScreen ts;
  CheckerOptions o;
  o.inner_cols = 7;
  o.inner_rows = 4;
  o.square_m = 0.08;
  const CheckerContent board = makeCheckerContent(ts.screen, o);
  ASSERT_EQ(board.inner_corners.size(), 28U);
  // Neighbouring corners are one square apart along the screen's right and down directions.
  EXPECT_NEAR((board.inner_corners[1] - board.inner_corners[0]).dot(ts.right), 0.08, 1e-9);
  EXPECT_NEAR((board.inner_corners[7] - board.inner_corners[0]).dot(-ts.up), 0.08, 1e-9);
  // 8 x 5 squares of 8 cm, centred: the first inner corner is 3 squares left, 1.5 up.
  EXPECT_LT((board.inner_corners[0] - ts.at(-0.24, 0.12)).norm(), 1e-9);

  o.square_m = 0.09;  // 7 rows incl. margins = 0.63 m fits 0.9; 10 columns = 0.9 m fits 1.6
  EXPECT_NO_THROW(makeCheckerContent(ts.screen, o));
  o.square_m = 0.14;  // 7 x 0.14 = 0.98 m > 0.9 m: does not fit
  EXPECT_THROW(makeCheckerContent(ts.screen, o), InvalidInput);

  // A wide screen: the margin is at least one square on the tight side.
  CheckerOptions d;
  const CheckerContent b2 = makeCheckerContent(ts.screen, d);
  const Eigen::Vector3d top_left_corner = b2.inner_corners[0];
  // The board's top edge is one square above the first inner corner; one more to the screen.
  EXPECT_NEAR((ts.at(0.0, 0.45) - top_left_corner).dot(ts.up), 2.0 * b2.square_m, 1e-9);
}

TEST(CheckerContent, RejectsInvalidOptionsAndScreens) {
  const TestScreen ts;
  CheckerOptions o;
  o.inner_cols = 1;
  try {
    makeCheckerContent(ts.screen, o);
    ADD_FAILURE() << "inner_cols 1 accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("inner_cols"), std::string::npos) << e.what();
  }
  o = CheckerOptions{};
  o.light = Eigen::Vector3f(1.5F, 1.0F, 1.0F);
  EXPECT_THROW(makeCheckerContent(ts.screen, o), InvalidInput);
  VirtualScreen flat = ts.screen;
  flat.upper_left = flat.lower_left;
  EXPECT_THROW(makeCheckerContent(flat), InvalidInput);
  VirtualScreen skewed = ts.screen;
  skewed.upper_left += 0.2 * ts.right;
  EXPECT_THROW(makeCheckerContent(skewed), InvalidInput);
}

}  // namespace
}  // namespace air
