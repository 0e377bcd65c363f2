// The CPU reference of the distortion correction against analytic truth: pass 1 on the screen,
// perspective-correct interpolation, checker corners traced back from the projector image through
// the wall into the eye, every pixel's sampling position (a ramp texture), the background rules,
// thread-count independence and the input checks.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "projection/cpu_correction_renderer.hpp"
#include "projection/projector_footprint.hpp"
#include "projection/virtual_screen_fit.hpp"
#include "projection_scenes.hpp"

namespace air {
namespace {

const Eigen::Vector3d kUp(0, -1, 0);
const Eigen::Vector3d kWallNormal(0, 0, 1);
constexpr double kWallZ = 2.5;

// The projector, the flat wall and a screen fitted to the footprint from the test eye.
struct WallSetup {
  PinholeCamera projector;
  Eigen::Isometry3d world_from_projector = test::testWorldFromProjector();
  SurfaceMesh wall = test::wallMesh(kWallZ, 8.0, 6.0, 1);
  OffAxisView view;

  WallSetup(bool distorted, int w1, int h1, int pw = 960, int ph = 540)
      : projector(test::testProjector(pw, ph, distorted)) {
    ScreenFitOptions fit;
    fit.aspect = static_cast<double>(w1) / h1;
    const VirtualScreen s = fitVirtualScreen(
        test::testEye(), projectorFootprint(wall, projector, world_from_projector), kUp, fit);
    view = OffAxisView::make(test::testEye(), s, w1, h1);
  }

  CorrectionInputs inputs(const ContentScene& content, bool predistort = true) const {
    CorrectionInputs in;
    in.content = &content;
    in.view = view;
    in.surface = &wall;
    in.projector = projector;
    in.world_from_projector = world_from_projector;
    in.options.predistort = predistort;
    return in;
  }

  // Pass-1 pixel that the projector's panel pixel (u, v) lights, through the real lens (or the
  // ideal pinhole), the wall and the eye.
  Eigen::Vector2d pass1PixelOf(const Eigen::Vector2d& panel, bool through_lens) const {
    PinholeCamera cam = projector;
    if (!through_lens) cam.dist.clear();
    const Eigen::Vector3d dir = world_from_projector.linear() * cam.rayThrough(panel);
    const Eigen::Vector3d hit =
        *test::hitPlane(world_from_projector.translation(), dir, kWallNormal, kWallZ);
    return view.project(hit);
  }
};

cv::Mat rampTexture(int size) {
  cv::Mat t(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      t.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<std::uint8_t>(x), static_cast<std::uint8_t>(y), 128);
  return t;
}

// A quad covering the screen with a texture of pass 1's size reproduces the texture exactly, for
// any eye: screen points project where they are, pixel centres sample texel centres.
TEST(CpuCorrection, Pass1ReproducesAScreenTextureExactly) {
  const VirtualScreen s = WallSetup(false, 320, 240).view.screen;
  cv::Mat noise(240, 320, CV_8UC3);
  cv::randu(noise, 0, 256);
  const ContentScene content = test::screenQuad(s, noise);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CpuCorrectionRenderer r;
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d eye =
        s.centre() + 1.2 * u(rng) * s.right() + 0.8 * u(rng) * s.up() + (2.5 + u(rng)) * s.normal();
    const cv::Mat p1 = r.renderPass1(content, OffAxisView::make(eye, s, 320, 240), 0.3);
    EXPECT_EQ(cv::norm(p1, noise, cv::NORM_INF), 0.0) << "eye " << eye.transpose();
  }
}

// A quad far from the screen plane and steeply tilted: the texture coordinate at each pixel is
// that of the eye ray's hit on the quad (perspective-correct), read back from a ramp texture.
TEST(CpuCorrection, Pass1IsPerspectiveCorrect) {
  const WallSetup setup(false, 320, 240);
  const OffAxisView& view = setup.view;
  // A 1.6 x 1.2 m quad 3 m from the eye, turned 55 degrees about the vertical.
  const Eigen::Matrix3d rot = rotationFromEulerDegrees({0.0, 55.0, 0.0});
  const Eigen::Vector3d c = view.eye + 3.0 * (view.screen.centre() - view.eye).normalized();
  const Eigen::Vector3d ax = rot * Eigen::Vector3d(1.6, 0, 0), ay = Eigen::Vector3d(0, 1.2, 0);
  const Eigen::Vector3d o = c - 0.5 * ax - 0.5 * ay;  // uv (0, 0)
  ContentScene content;
  content.textures.push_back(rampTexture(256));
  ContentMesh q;
  q.positions = {o.cast<float>(), (o + ax).cast<float>(), (o + ay).cast<float>(),
                 (o + ax + ay).cast<float>()};
  q.uv = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  q.triangles = {{0, 1, 2}, {1, 3, 2}};
  q.texture = 0;
  content.meshes.push_back(q);
  CpuCorrectionRenderer r;
  const cv::Mat p1 = r.renderPass1(content, view, 0.3);
  const Eigen::Vector3d n = ax.cross(ay).normalized();
  int checked = 0;
  double worst = 0.0;
  for (int y = 0; y < view.height; ++y)
    for (int x = 0; x < view.width; ++x) {
      const Eigen::Vector3d on_screen =
          view.screen.at((x + 0.5) / view.width, (y + 0.5) / view.height);
      const auto hit = test::hitPlane(view.eye, on_screen - view.eye, n, n.dot(o));
      if (!hit) continue;
      const double tu = (*hit - o).dot(ax) / ax.squaredNorm() * 256 - 0.5;
      const double tv = (*hit - o).dot(ay) / ay.squaredNorm() * 256 - 0.5;
      // Away from the quad's edges (coverage) and the texture's clamped border.
      if (tu < 1 || tu > 254 || tv < 1 || tv > 254) continue;
      const cv::Vec3b& px = p1.at<cv::Vec3b>(y, x);
      worst = std::max({worst, std::abs(px[0] - tu), std::abs(px[1] - tv)});
      ++checked;
    }
  EXPECT_GT(checked, 5000);
  // Bilinear of a ramp is exact; the 8-bit rounding is 0.5, weights in 1/256 steps add 0.002.
  // (Affine instead of perspective-correct interpolation errs by several levels here.)
  EXPECT_LE(worst, 0.51);
}

// The brief's analytic check: render a chessboard quad on the virtual screen onto a flat wall
// through a distorted projector (pass 2 + pre-distortion), find its corners in the projector
// image, cast them through the lens to the wall and from there into the eye: each lands where
// that corner is on the screen, as seen from the eye.
TEST(CpuCorrection, CheckerCornersLandWhereTheEyeShouldSeeThem) {
  const WallSetup setup(true, 1024, 768, 960, 540);
  const int square = 48, margin = 48, cols = 9, rows = 6;
  const cv::Mat board = test::chessboardTexture(cols, rows, square, margin);
  const double s0 = 0.22, t0 = 0.25, s1 = 0.78, t1 = 0.75;
  const ContentScene content = test::screenQuad(setup.view.screen, board, s0, t0, s1, t1);
  CpuCorrectionRenderer r;
  const cv::Mat out = r.render(setup.inputs(content));
  ASSERT_EQ(out.size(), cv::Size(960, 540));

  cv::Mat grey;
  cv::cvtColor(out, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> found;
  ASSERT_TRUE(
      cv::findChessboardCorners(grey, cv::Size(cols, rows), found,
                                cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE));
  cv::cornerSubPix(grey, found, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-4));
  ASSERT_EQ(found.size(), static_cast<std::size_t>(cols * rows));

  // Where each corner should be in pass 1 (pixels), and on the panel (through the real lens).
  std::vector<Eigen::Vector2d> expected;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      const Eigen::Vector2d tc = test::chessboardCorner(i, j, square, margin);
      const double s = s0 + (tc.x() + 0.5) / board.cols * (s1 - s0);
      const double t = t0 + (tc.y() + 0.5) / board.rows * (t1 - t0);
      expected.emplace_back(s * setup.view.width - 0.5, t * setup.view.height - 0.5);
    }
  double worst = 0.0, sum = 0.0;
  std::vector<int> matched(expected.size(), 0);
  for (const cv::Point2f& f : found) {
    const Eigen::Vector2d seen = setup.pass1PixelOf({f.x, f.y}, true);
    std::size_t best = 0;
    for (std::size_t k = 1; k < expected.size(); ++k)
      if ((expected[k] - seen).norm() < (expected[best] - seen).norm()) best = k;
    const double e = (expected[best] - seen).norm();
    ++matched[best];
    worst = std::max(worst, e);
    sum += e;
  }
  for (int m : matched) EXPECT_EQ(m, 1);
  // The lens moves these corners by up to ~10 px, pre-distortion must undo that: sub-pixel
  // corner detection on a twice-resampled image is good to ~0.1 px; one pass-1 pixel is about
  // one panel pixel here. 0.3 pass-1 px is a fraction of a pixel, far below what a missing or
  // inverted pre-distortion (several px) or a half-pixel convention slip (0.5 px) would give.
  EXPECT_LT(worst, 0.3);
  EXPECT_LT(sum / found.size(), 0.12);
  std::printf("checker corners: %zu, error in pass-1 px: mean %.3f, max %.3f\n", found.size(),
              sum / found.size(), worst);
}

// Every panel pixel samples pass 1 where it should: with a ramp texture of pass 1's size (blue =
// column, green = row), the colour of each projector pixel is the pass-1 position of the wall
// point its ray hits, within the two 8-bit roundings.
void checkRamp(bool predistort) {
  const WallSetup setup(true, 256, 256, 640, 360);
  const ContentScene content = test::screenQuad(setup.view.screen, rampTexture(256));
  CpuCorrectionRenderer r;
  const cv::Mat out = r.render(setup.inputs(content, predistort));
  int checked = 0;
  double worst = 0.0;
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const Eigen::Vector2d q = setup.pass1PixelOf({u, v}, predistort);
      if (q.x() < 1 || q.x() > 254 || q.y() < 1 || q.y() > 254) continue;
      const cv::Vec3b& c = out.at<cv::Vec3b>(v, u);
      worst = std::max({worst, std::abs(c[0] - q.x()), std::abs(c[1] - q.y())});
      ++checked;
    }
  EXPECT_GT(checked, out.rows * out.cols * 7 / 10);
  // Pass 2 rounds (0.5), pre-distortion interpolates those rounded values and rounds again
  // (0.5); the ramp's curvature over one pixel adds < 0.01.
  EXPECT_LE(worst, predistort ? 1.02 : 0.51);
}

TEST(CpuCorrection, EveryPixelSamplesWhereItsRayMeetsTheWall) {
  checkRamp(true);
}

TEST(CpuCorrection, WithoutPredistortionTheIdealPinholeIsShown) {
  checkRamp(false);
}

// Background where no surface is and where the surface is outside the virtual screen; pass 1's
// own background where the screen shows no content.
TEST(CpuCorrection, BackgroundRules) {
  WallSetup setup(false, 200, 150, 320, 180);
  // Only the left part of the wall exists.
  setup.wall = test::wallMesh(kWallZ, 8.0, 6.0, 1);
  for (Eigen::Vector3f& v : setup.wall.vertices) v.x() = std::min(v.x(), 0.0f);
  // Content covers the screen's left 30 % (the wall's edge x = 0 is near its middle, seen from
  // the eye); pass 1's background is mid grey.
  ContentScene content = test::screenQuad(
      setup.view.screen, cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 255)), 0.0, 0.0, 0.3, 1.0);
  content.background = cv::Scalar(90, 90, 90);
  CorrectionInputs in = setup.inputs(content);
  in.options.background = cv::Scalar(10, 20, 30);
  CpuCorrectionRenderer r;
  const cv::Mat out = r.render(in);
  int wall = 0, no_wall = 0, red = 0, grey = 0;
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const Eigen::Vector3d dir =
          setup.world_from_projector.linear() * setup.projector.rayThrough({u, v});
      const Eigen::Vector3d hit =
          *test::hitPlane(setup.world_from_projector.translation(), dir, kWallNormal, kWallZ);
      const cv::Vec3b& c = out.at<cv::Vec3b>(v, u);
      if (hit.x() > 0.01) {  // clearly off the wall (1 cm: pixel footprint ~5 mm)
        EXPECT_EQ(c, cv::Vec3b(10, 20, 30)) << u << "," << v;
        ++no_wall;
        continue;
      }
      if (hit.x() > -0.01) continue;
      ++wall;
      const Eigen::Vector2d q = setup.view.project(hit);
      // One pass-1 pixel from the quad's edge at 60 (bilinear blending there).
      if (q.x() < 0.3 * 200 - 1) {
        EXPECT_EQ(c, cv::Vec3b(0, 0, 255)) << u << "," << v;
        ++red;
      }
      if (q.x() > 0.3 * 200 + 1) {
        EXPECT_EQ(c, cv::Vec3b(90, 90, 90)) << u << "," << v;
        ++grey;
      }
    }
  EXPECT_GT(no_wall, 1000);
  EXPECT_GT(red, 1000);
  EXPECT_GT(grey, 1000);
  EXPECT_GT(wall, red + grey);

  // A screen that covers only part of the footprint: the rest shows the projector background.
  VirtualScreen small = setup.view.screen;
  const Eigen::Vector3d across = small.lower_right - small.lower_left;
  small.lower_right = small.lower_left + 0.3 * across;
  in.view = OffAxisView::make(setup.view.eye, small, 60, 150);
  const cv::Mat out2 = r.render(in);
  int outside = 0;
  for (int v = 0; v < out2.rows; ++v)
    for (int u = 0; u < out2.cols; ++u) {
      const Eigen::Vector3d dir =
          setup.world_from_projector.linear() * setup.projector.rayThrough({u, v});
      const Eigen::Vector3d hit =
          *test::hitPlane(setup.world_from_projector.translation(), dir, kWallNormal, kWallZ);
      if (hit.x() > -0.01) continue;
      const Eigen::Vector2d q = in.view.project(hit);
      if (q.x() > 60.5 || q.x() < -1.5) {
        EXPECT_EQ(out2.at<cv::Vec3b>(v, u), cv::Vec3b(10, 20, 30)) << u << "," << v;
        ++outside;
      }
    }
  EXPECT_GT(outside, 1000);
}

// Vertex colours are linear RGB, encoded with gamma 1/2.2; normals light by a head light.
TEST(CpuCorrection, ColouredAndLitContent) {
  const WallSetup setup(false, 64, 48);
  const VirtualScreen& s = setup.view.screen;
  ContentScene content;
  ContentMesh q;
  q.positions = {s.at(0, 0).cast<float>(), s.at(1, 0).cast<float>(), s.at(0, 1).cast<float>(),
                 s.at(1, 1).cast<float>()};
  q.triangles = {{0, 2, 1}, {1, 2, 3}};
  q.colors.assign(4, Eigen::Vector3f(0.5f, 0.25f, 1.0f));
  content.meshes.push_back(q);
  CpuCorrectionRenderer r;
  const cv::Mat unlit = r.renderPass1(content, setup.view, 0.3);
  const cv::Vec3b expected(255,
                           static_cast<std::uint8_t>(std::lround(255 * std::pow(0.25, 1 / 2.2))),
                           static_cast<std::uint8_t>(std::lround(255 * std::pow(0.5, 1 / 2.2))));
  EXPECT_EQ(unlit.at<cv::Vec3b>(24, 32), expected);
  // Normals facing away from the eye: only the ambient share (0.3) lights it.
  content.meshes[0].normals.assign(4, (-s.normal()).cast<float>());
  const cv::Mat ambient = r.renderPass1(content, setup.view, 0.3);
  const double red = 255 * std::pow(0.5, 1 / 2.2);
  EXPECT_NEAR(ambient.at<cv::Vec3b>(24, 32)[2], red * std::pow(0.3, 1 / 2.2), 0.51);
  // Facing the screen's front: the head light's cosine at that pixel's point.
  content.meshes[0].normals.assign(4, s.normal().cast<float>());
  const cv::Mat lit = r.renderPass1(content, setup.view, 0.3);
  const Eigen::Vector3d p = s.at(32.5 / 64, 24.5 / 48);
  const double cosine = s.normal().dot((setup.view.eye - p).normalized());
  EXPECT_NEAR(lit.at<cv::Vec3b>(24, 32)[2], red * std::pow(0.3 + 0.7 * cosine, 1 / 2.2), 0.51);
}

TEST(CpuCorrection, ThreadCountDoesNotChangeTheImage) {
  WallSetup setup(true, 320, 240, 480, 270);
  setup.wall = test::kinectGridMesh(test::WallWithBox(), Eigen::Isometry3d::Identity());
  const ContentScene content =
      test::screenQuad(setup.view.screen, test::chessboardTexture(7, 5, 20, 20));
  CpuCorrectionRenderer r;
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat a = r.render(setup.inputs(content));
  cv::setNumThreads(std::max(2, threads));
  const cv::Mat b = r.render(setup.inputs(content));
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(a.reshape(1)), static_cast<int>(a.total()));  // it drew something
}

TEST(CpuCorrection, InvalidInputsNameTheField) {
  const WallSetup setup(false, 64, 48);
  const ContentScene content =
      test::screenQuad(setup.view.screen, cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(255)));
  CpuCorrectionRenderer r;
  auto message = [&](const CorrectionInputs& in) -> std::string {
    try {
      r.render(in);
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "";
  };
  CorrectionInputs in = setup.inputs(content);
  in.content = nullptr;
  EXPECT_NE(message(in).find("content"), std::string::npos);
  in = setup.inputs(content);
  in.view = OffAxisView::make(setup.view.screen.centre() - setup.view.screen.normal(),
                              setup.view.screen, 64, 48);
  EXPECT_NE(message(in).find("view:"), std::string::npos);
  SurfaceMesh broken = setup.wall;
  broken.triangles.emplace_back(0, 1, 99);
  in = setup.inputs(content);
  in.surface = &broken;
  EXPECT_NE(message(in).find("surface.triangles"), std::string::npos);
  ContentScene bad_texture = content;
  bad_texture.meshes[0].texture = 3;
  in = setup.inputs(bad_texture);
  EXPECT_NE(message(in).find("content.meshes[0].texture"), std::string::npos);
  in = setup.inputs(content);
  in.projector.fx = 0.0;
  EXPECT_NE(message(in).find("projector: fx"), std::string::npos);
}

}  // namespace
}  // namespace air
