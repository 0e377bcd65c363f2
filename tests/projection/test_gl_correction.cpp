// The OpenGL renderer against the CPU reference on the same inputs (label gl, under xvfb-run):
// at least 99 % of pixels within 2 grey levels, on a wall with a box, a textured chessboard quad
// and lit, coloured content, through a distorted projector; and its errors (no context, an old
// context, a shader that does not compile).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geometry/pose.hpp"
#include "gl_test_context.hpp"
#include "projection/cpu_correction_renderer.hpp"
#include "projection/gl_correction_renderer.hpp"
#include "projection/projector_footprint.hpp"
#include "projection/virtual_screen_fit.hpp"
#include "projection_scenes.hpp"

namespace air {
namespace {

const Eigen::Vector3d kUp(0, -1, 0);

struct Agreement {
  double within = 0.0;  // fraction of pixels whose channels all differ by <= 2
  double mean_abs = 0.0;
  int max_abs = 0;
};

Agreement compare(const cv::Mat& a, const cv::Mat& b) {
  Agreement r;
  if (a.size() != b.size() || a.type() != b.type()) return r;
  cv::Mat d;
  cv::absdiff(a, b, d);
  long long ok = 0, sum = 0;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const cv::Vec3b v = d.at<cv::Vec3b>(y, x);
      const int m = std::max({v[0], v[1], v[2]});
      ok += m <= 2;
      sum += v[0] + v[1] + v[2];
      r.max_abs = std::max(r.max_abs, m);
    }
  r.within = static_cast<double>(ok) / d.total();
  r.mean_abs = static_cast<double>(sum) / (3.0 * d.total());
  return r;
}

// Keeps the images of a failing comparison for a look (AIR_KEEP_TEST_FILES=1).
void keep(const std::string& name, const cv::Mat& cpu, const cv::Mat& gl) {
  if (std::getenv("AIR_KEEP_TEST_FILES") == nullptr) return;
  cv::imwrite(name + "_cpu.png", cpu);
  cv::imwrite(name + "_gl.png", gl);
}

// Wall, a box in front of it, a chessboard quad on the screen and a lit, coloured slab.
struct Scene {
  PinholeCamera projector = test::testProjector(960, 540, true);
  Eigen::Isometry3d world_from_projector = test::testWorldFromProjector();
  SurfaceMesh surface;
  ContentScene content;
  OffAxisView view;

  explicit Scene(bool grid_mesh) {
    if (grid_mesh) {
      surface = test::kinectGridMesh(test::WallWithBox(), Eigen::Isometry3d::Identity());
    } else {
      surface = test::wallMesh(2.5, 8.0, 6.0, 4);
      test::addBox(surface, {-0.3, -0.8, 1.9}, {0.25, -0.35, 2.3});
    }
    ScreenFitOptions fit;
    fit.aspect = 4.0 / 3.0;
    const VirtualScreen s = fitVirtualScreen(
        test::testEye(), projectorFootprint(surface, projector, world_from_projector), kUp, fit);
    view = OffAxisView::make(test::testEye(), s, 800, 600);
    content = test::screenQuad(s, test::chessboardTexture(9, 6, 32, 32), 0.1, 0.1, 0.9, 0.9);
    content.background = cv::Scalar(40, 60, 80);
    // A coloured, lit slab floating between the eye and the screen.
    ContentMesh slab;
    const Eigen::Vector3d c =
        s.centre() + 0.4 * s.normal() - 0.3 * s.width() * s.right() + 0.25 * s.height() * s.up();
    const Eigen::Matrix3d r = rotationFromEulerDegrees({20.0, 35.0, 0.0});
    const Eigen::Vector3d ax = r * Eigen::Vector3d(0.2, 0, 0), ay = r * Eigen::Vector3d(0, 0.15, 0);
    const Eigen::Vector3f n = ax.cross(ay).normalized().cast<float>();
    slab.positions = {(c - ax - ay).cast<float>(), (c + ax - ay).cast<float>(),
                      (c - ax + ay).cast<float>(), (c + ax + ay).cast<float>()};
    slab.triangles = {{0, 1, 2}, {1, 3, 2}};
    slab.colors = {{1.0f, 0.2f, 0.1f}, {0.1f, 1.0f, 0.2f}, {0.2f, 0.1f, 1.0f}, {0.9f, 0.9f, 0.2f}};
    slab.normals = {n, n, n, n};
    content.meshes.push_back(slab);
  }

  CorrectionInputs inputs(bool predistort) const {
    CorrectionInputs in;
    in.content = &content;
    in.view = view;
    in.surface = &surface;
    in.projector = projector;
    in.world_from_projector = world_from_projector;
    in.options.predistort = predistort;
    in.options.background = cv::Scalar(5, 10, 15);
    return in;
  }
};

void checkAgreement(const Scene& scene, bool predistort, const std::string& name) {
  test::HiddenGlContext context;
  ASSERT_TRUE(context.ok()) << context.error();
  GlCorrectionRenderer gl;
  CpuCorrectionRenderer cpu;
  const CorrectionInputs in = scene.inputs(predistort);
  const cv::Mat a = cpu.render(in);
  const cv::Mat b = gl.render(in);
  ASSERT_EQ(b.size(), a.size());
  ASSERT_EQ(b.type(), CV_8UC3);
  keep(name, a, b);

  // The image is not trivially uniform: most pixels show content, the chessboard has both
  // colours (so a flipped or shifted GL image could not agree by accident).
  cv::Mat bg_mask;
  cv::inRange(a, cv::Scalar(5, 10, 15), cv::Scalar(5, 10, 15), bg_mask);
  EXPECT_LT(cv::countNonZero(bg_mask), static_cast<int>(a.total() / 3));
  cv::Mat grey;
  cv::extractChannel(a, grey, 1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(grey, &lo, &hi);
  EXPECT_LT(lo, 10);
  EXPECT_GT(hi, 245);

  const Agreement p1 = compare(cpu.pass1(), gl.readPass1());
  const Agreement ideal = compare(cpu.ideal(), gl.readIdeal());
  const Agreement out = compare(a, b);
  ::testing::Test::RecordProperty("pass1_within_2", std::to_string(p1.within));
  ::testing::Test::RecordProperty("ideal_within_2", std::to_string(ideal.within));
  ::testing::Test::RecordProperty("output_within_2", std::to_string(out.within));
  std::printf(
      "[%s] %s: within 2 levels: pass 1 %.4f, ideal %.4f, output %.4f (mean |d| %.3f, max %d)\n",
      name.c_str(), gl.glDescription().c_str(), p1.within, ideal.within, out.within, out.mean_abs,
      out.max_abs);
  // The brief's criterion, per stage so a failure says where.
  EXPECT_GE(p1.within, 0.99);
  EXPECT_GE(ideal.within, 0.99);
  EXPECT_GE(out.within, 0.99);
}

TEST(GlCorrection, AgreesWithCpuOnWallWithBoxAndDistortion) {
  checkAgreement(Scene(false), true, "gl_wall_box");
}

TEST(GlCorrection, AgreesWithCpuWithoutPredistortion) {
  checkAgreement(Scene(false), false, "gl_wall_box_ideal");
}

TEST(GlCorrection, AgreesWithCpuOnAKinectGridMesh) {
  checkAgreement(Scene(true), true, "gl_kinect_grid");
}

// A second render with other inputs (sizes, eye) reuses the renderer's targets correctly.
TEST(GlCorrection, RendersAgainWithNewSizes) {
  test::HiddenGlContext context;
  ASSERT_TRUE(context.ok()) << context.error();
  GlCorrectionRenderer gl;
  CpuCorrectionRenderer cpu;
  Scene scene(false);
  (void)gl.render(scene.inputs(true));
  scene.projector = test::testProjector(640, 400, true);
  scene.view =
      OffAxisView::make(scene.view.eye + Eigen::Vector3d(0.2, 0, 0), scene.view.screen, 400, 300);
  const Agreement out = compare(cpu.render(scene.inputs(true)), gl.render(scene.inputs(true)));
  EXPECT_GE(out.within, 0.99);
}

TEST(GlCorrection, NoCurrentContextIsAClearError) {
  test::HiddenGlContext context;  // GLFW initialised, then no context current
  ASSERT_TRUE(context.ok()) << context.error();
  test::HiddenGlContext::releaseCurrent();
  try {
    GlCorrectionRenderer gl;
    FAIL() << "constructed without a context";
  } catch (const GlError& e) {
    EXPECT_NE(std::string(e.what()).find("no current OpenGL context"), std::string::npos)
        << e.what();
  }
}

TEST(GlCorrection, ShaderErrorsCarryTheCompilerLog) {
  test::HiddenGlContext context;
  ASSERT_TRUE(context.ok()) << context.error();
  const char* vs = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n";
  const char* fs = "#version 330 core\nout vec4 o;\nvoid main() { o = vec4(no_such_thing); }\n";
  try {
    GlProgram p("broken_test_program", vs, fs);
    FAIL() << "a broken shader compiled";
  } catch (const GlError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("broken_test_program"), std::string::npos) << m;
    EXPECT_NE(m.find("fragment shader does not compile"), std::string::npos) << m;
    EXPECT_NE(m.find("no_such_thing"), std::string::npos) << m;  // the compiler's log
  }
}

// Mesa reads MESA_GL_VERSION_OVERRIDE once per process, so this runs in a fresh child process.
TEST(GlCorrectionDeathTest, ContextsOlderThan33AreRefused) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        setenv("MESA_GL_VERSION_OVERRIDE", "3.0", 1);
        test::HiddenGlContext context(0, 0);
        if (!context.ok()) {
          std::fprintf(stderr, "no context: %s", context.error().c_str());
          std::_Exit(2);
        }
        try {
          GlCorrectionRenderer gl;
          std::fprintf(stderr, "accepted an OpenGL 3.0 context");
          std::_Exit(1);
        } catch (const GlError& e) {
          std::fprintf(stderr, "%s", e.what());
          std::_Exit(0);
        }
      },
      ::testing::ExitedWithCode(0), "needs OpenGL 3.3 or newer.*3\\.0");
}

}  // namespace
}  // namespace air
