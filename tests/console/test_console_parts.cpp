// The console's parts without a window: settings files, the pipe placement (composition, files,
// the RANSAC plane snap), scripts, and the frame loop's engine on the virtual rig (what the views
// get each frame, live changes taking effect, errors going to the log).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "console/console_engine.hpp"
#include "console/console_frame.hpp"
#include "console/console_script.hpp"
#include "console/console_settings.hpp"
#include "console/pipe_placement.hpp"
#include "geometry/errors.hpp"
#include "recording_test_util.hpp"
#include "sim/scene.hpp"

namespace air::console {
namespace {

using rec::testing::TempDir;

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string fileErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(ConsoleSettings, RoundTripAndApply) {
  TempDir dir("console_settings");
  ConsoleSettings s;
  s.app = ContentKind::Panorama;
  s.pan_deg = 12.5;
  s.tilt_deg = -7.0;
  s.depth_filter = false;
  s.temporal_frames = 5;
  s.max_hole_radius_px = 20.0;
  s.eye_below_top_m = 0.09;
  s.eye_forward_m = 0.02;
  s.latency_ms = 120.0;
  s.panorama_yaw_deg = 45.0;
  s.panorama_pitch_deg = -10.0;
  saveConsoleSettings(s, dir / "s.yaml");
  const ConsoleSettings r = loadConsoleSettings(dir / "s.yaml");
  EXPECT_EQ(r.app, ContentKind::Panorama);
  EXPECT_DOUBLE_EQ(r.pan_deg, 12.5);
  EXPECT_DOUBLE_EQ(r.tilt_deg, -7.0);
  EXPECT_FALSE(r.depth_filter);
  EXPECT_EQ(r.temporal_frames, 5);
  EXPECT_DOUBLE_EQ(r.max_hole_radius_px, 20.0);
  EXPECT_DOUBLE_EQ(r.latency_ms, 120.0);
  EXPECT_DOUBLE_EQ(r.panorama_yaw_deg, 45.0);
  const FramePipelineOptions o = applySettings(r, {});
  EXPECT_EQ(o.content, ContentKind::Panorama);
  EXPECT_FALSE(o.surface.filter);
  EXPECT_EQ(o.surface.filter_options.temporal_frames, 5);
  EXPECT_DOUBLE_EQ(o.head.viewer.display_latency, 0.12);
  EXPECT_DOUBLE_EQ(o.head.head.eye_below_top, 0.09);
  EXPECT_NEAR(o.content_options.panorama.yaw_rad, M_PI / 4, 1e-12);
  EXPECT_TRUE(r.surfaceDiffers(ConsoleSettings()));
}

TEST(ConsoleSettings, BadFilesNameTheFileAndField) {
  TempDir dir("console_settings_bad");
  EXPECT_NE(fileErrorOf([&] { loadConsoleSettings(dir / "missing.yaml"); }).find("missing.yaml"),
            std::string::npos);
  write(dir / "unknown.yaml", "pan_deg: 3\nzoom: 2\n");
  EXPECT_NE(fileErrorOf([&] { loadConsoleSettings(dir / "unknown.yaml"); }).find("zoom"),
            std::string::npos);
  write(dir / "type.yaml", "latency_ms: fast\n");
  EXPECT_NE(fileErrorOf([&] { loadConsoleSettings(dir / "type.yaml"); }).find("latency_ms"),
            std::string::npos);
  write(dir / "range.yaml", "tilt_deg: 80\n");
  EXPECT_NE(fileErrorOf([&] { loadConsoleSettings(dir / "range.yaml"); }).find("tilt_deg"),
            std::string::npos);
  write(dir / "app.yaml", "app: cinema\n");
  EXPECT_NE(fileErrorOf([&] { loadConsoleSettings(dir / "app.yaml"); }).find("app"),
            std::string::npos);
  write(dir / "syntax.yaml", "pan_deg: [1,\n");
  EXPECT_NE(fileErrorOf([&] { loadConsoleSettings(dir / "syntax.yaml"); }).find("syntax.yaml"),
            std::string::npos);
}

ContentScene twoPoints(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  ContentScene s;
  ContentMesh m;
  m.positions = {a, b};
  s.meshes.push_back(m);
  return s;
}

TEST(PipePlacement, ComposedIsTheMotionAfterThePlacement) {
  LayoutPlacement p;
  p.pivot = {0.2, -0.1, 2.0};
  p.translation = {0.1, 0.3, -0.2};
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  p.scale = 1.3;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const double s = 0.8;
  m.topLeftCorner<3, 3>() =
      s * Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  m.block<3, 1>(0, 3) = Eigen::Vector3d(0.5, -0.2, 0.1);
  const LayoutPlacement c = composed(m, p);
  for (const Eigen::Vector3d& x :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, -2, 3), Eigen::Vector3d(0.2, -0.1, 2.0)}) {
    const Eigen::Vector3d want = (m * p.apply(x).homogeneous()).head<3>();
    EXPECT_LT((c.apply(x) - want).norm(), 1e-12) << x.transpose();
  }
  EXPECT_NEAR(c.scale, 1.3 * 0.8, 1e-12);
}

TEST(PipePlacement, FileRoundTripKeepsThePose) {
  TempDir dir("placement");
  LayoutPlacement p;
  p.pivot = {0.2, -0.1, 2.0};
  p.translation = {0.1, 0.3, -0.2};
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitZ()));
  p.scale = 0.75;
  saveLayoutPlacement(p, dir / "p.yaml");
  const LayoutPlacement r = loadLayoutPlacement(dir / "p.yaml");
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, -2, 3)})
    EXPECT_LT((r.apply(x) - p.apply(x)).norm(), 1e-9);
  write(dir / "bad.yaml",
        "translation_m: [1, 2]\nrotation_wxyz: [1, 0, 0, 0]\nscale: 1\npivot_m: [0, 0, 0]\n");
  EXPECT_NE(fileErrorOf([&] { loadLayoutPlacement(dir / "bad.yaml"); }).find("translation_m"),
            std::string::npos);
  write(dir / "scale.yaml",
        "translation_m: [1, 2, 3]\nrotation_wxyz: [1, 0, 0, 0]\nscale: -1\npivot_m: [0, 0, 0]\n");
  EXPECT_NE(fileErrorOf([&] { loadLayoutPlacement(dir / "scale.yaml"); }).find("scale"),
            std::string::npos);
}

// A room corner: a wall at z = 3 (normal towards the rig at the origin) and a floor at y = 1.2
// (world y points down), 1 cm of noise, and clutter.
std::vector<Eigen::Vector3f> roomCloud() {
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0F, 0.01F);
  std::uniform_real_distribution<float> u(-1.5F, 1.5F);
  std::vector<Eigen::Vector3f> c;
  for (int i = 0; i < 20000; ++i) c.emplace_back(u(rng), 0.8F * u(rng), 3.0F + noise(rng));
  for (int i = 0; i < 12000; ++i) c.emplace_back(u(rng), 1.2F + noise(rng), 1.5F + u(rng) / 2);
  for (int i = 0; i < 3000; ++i) c.emplace_back(u(rng), u(rng), 1.5F + u(rng));
  return c;
}

TEST(PipePlacement, SnapsTheLayoutOntoTheWallAndTheFloor) {
  const std::vector<Eigen::Vector3f> cloud = roomCloud();
  const Eigen::Vector3d up(0, -1, 0);
  const PlaneFit wall = findPlane(cloud, PlaneKind::Wall, up, Eigen::Vector3d::Zero());
  // 1 cm noise over 5000 inliers: the plane lands within a few millimetres; the normal points back
  // to the viewpoint.
  EXPECT_GT(std::abs(wall.normal.z()), 0.999);
  EXPECT_LT(wall.normal.z(), 0.0);
  EXPECT_NEAR(-wall.offset / wall.normal.z(), 3.0, 0.005);
  const PlaneFit floor = findPlane(cloud, PlaneKind::Floor, up, Eigen::Vector3d::Zero());
  EXPECT_GT(std::abs(floor.normal.y()), 0.999);
  // Where the fitted floor is under the middle of its points (x = 0, z = 1.5).
  EXPECT_NEAR(-(floor.offset + 1.5 * floor.normal.z()) / floor.normal.y(), 1.2, 0.005);

  // A layout slightly turned and 1 m from the wall: after the snap its furthest point touches it.
  const ContentScene layout = twoPoints({0.0F, 0.0F, 1.5F}, {0.5F, 0.2F, 1.9F});
  LayoutPlacement p;
  p.pivot = sceneCentre(layout);
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  const LayoutPlacement snapped = snapToPlane(layout, p, wall, 0.0);
  double nearest = 1e9;  // the smallest signed distance to the wall, on the rig's side
  for (const Eigen::Vector3f& q : layout.meshes[0].positions)
    nearest = std::min(nearest, wall.normal.dot(snapped.apply(q.cast<double>())) + wall.offset);
  EXPECT_NEAR(nearest, 0.0, 1e-9);
  // The layout's axis nearest the normal now lies along it.
  const Eigen::Matrix3d r = snapped.rotation.toRotationMatrix();
  EXPECT_GT(std::abs(r.col(2).dot(wall.normal)), 1.0 - 1e-12);
}

TEST(PipePlacement, NoPlaneSaysWhy) {
  std::vector<Eigen::Vector3f> sparse(50, Eigen::Vector3f(0, 0, 1));
  try {
    findPlane(sparse, PlaneKind::Floor, {0, -1, 0}, Eigen::Vector3d::Zero());
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("too few points"), std::string::npos) << e.what();
  }
}

// The console's cloud is the depth the pipeline uses: with the depth correction taken out.
TEST(ConsoleCloud, TakesTheDepthCorrectionOut) {
  RgbdIntrinsics camera;
  camera.depth = PinholeCamera::fromFov(64, 48, 70.0);
  const cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(1.5f));
  const WorldCloud plain =
      worldCloud(depth, cv::Mat(), camera, Eigen::Isometry3d::Identity(), {0, -1, 0});
  camera.depth_correction.period_m = 0.4684;
  camera.depth_correction.harmonics_mm = {0.0, 2.5};  // 2.5 mm cos(2 pi z / period)
  camera.depth_correction.z_min = 1.0;
  camera.depth_correction.z_max = 2.0;
  const double bias = camera.depth_correction.biasAt(1.5);
  ASSERT_GT(std::abs(bias), 5e-4);
  const WorldCloud corrected =
      worldCloud(depth, cv::Mat(), camera, Eigen::Isometry3d::Identity(), {0, -1, 0});
  ASSERT_EQ(corrected.points.size(), plain.points.size());
  ASSERT_FALSE(plain.points.empty());
  // The correction's table at 1 mm steps and float points: well within 2 um.
  for (std::size_t i = 0; i < plain.points.size(); i += 97)
    EXPECT_NEAR(static_cast<double>(plain.points[i].z() - corrected.points[i].z()), bias, 2e-6);
}

TEST(ConsoleScript, ParsesAndNamesTheLineOfAnError) {
  TempDir dir("script");
  write(dir / "ok.txt",
        "# a comment\nwait 5\nkey h  # help\nslider pan 10\nbutton pipes\n\nquit\n");
  const std::vector<ScriptAction> a = loadScript(dir / "ok.txt");
  ASSERT_EQ(a.size(), 5u);
  EXPECT_EQ(a[0].verb, "wait");
  EXPECT_EQ(a[0].line, 2);
  EXPECT_EQ(a[2].args.size(), 2u);
  EXPECT_DOUBLE_EQ(scriptNumber(a[2], 1), 10.0);
  write(dir / "bad.txt", "wait 5\njump 3\n");
  EXPECT_NE(fileErrorOf([&] { loadScript(dir / "bad.txt"); }).find("line 2"), std::string::npos);
  write(dir / "args.txt", "slider pan\n");
  EXPECT_NE(fileErrorOf([&] { loadScript(dir / "args.txt"); }).find("line 1"), std::string::npos);
  EXPECT_DOUBLE_EQ(scriptNumber(a[0], 0), 5.0);
  const ScriptAction word{"wait", {"x"}, 9};
  EXPECT_THROW(scriptNumber(word, 0), InvalidInput);
}

class Engine : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0); }
};

TEST_F(Engine, AFrameHasTheCloudTheRigAndTheImages) {
  ConsoleOptions o;
  o.cloud_stride = 1;  // every pixel
  ConsoleEngine e(o);
  for (int i = 0; i < 3; ++i) e.stepOnce();
  const auto f = e.latest();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->index, 3u);
  // The living room fills most of the Kinect v2's 512 x 424 pixels.
  EXPECT_GT(f->cloud.points.size(), 100000u);
  EXPECT_EQ(f->cloud.points.size(), f->cloud.rgb.size());
  // World axes, three frames with frustums, two motor axes, the user's frustum, the footprint.
  EXPECT_GT(f->lines.segments(), 3u * 4 + 3 * 8 + 2 + 8);
  EXPECT_FALSE(f->projector_image.empty());
  EXPECT_LE(f->preview.cols, 480);
  EXPECT_FALSE(f->rear_view.empty());
  ASSERT_TRUE(f->content);
  EXPECT_FALSE(f->content->meshes.empty());  // the pipes (the default application)
  bool has_total = false;
  for (const auto& s : f->stage_ms) has_total = has_total || s.first == "total";
  EXPECT_TRUE(has_total);
}

TEST_F(Engine, ChangesTakeEffectAtTheNextFrame) {
  ConsoleOptions o;
  ConsoleEngine e(o);
  e.stepOnce();
  ConsoleSettings s = e.settings();
  s.pan_deg = 20.0;
  s.app = ContentKind::Checker;
  e.setSettings(s);
  // The servo moves at its speed limit: a few frames to get there.
  for (int i = 0; i < 30; ++i) e.stepOnce();
  const auto f = e.latest();
  // Where the rig believes the platform stands: half its servos' hysteresis short of the
  // command, coming from below (the virtual rig's true servo model).
  const double hysteresis_deg = sim::loadScene(o.scene).truth.motors.pan.hysteresis * 180.0 / M_PI;
  ASSERT_GT(hysteresis_deg, 0.5);
  EXPECT_NEAR(f->angles.pan * 180.0 / M_PI, 20.0 - 0.5 * hysteresis_deg, 0.05);
  // The checker is one textured quad on the virtual screen.
  ASSERT_TRUE(f->content);
  EXPECT_EQ(f->content->meshes.size(), 1u);
  s.tilt_deg = 99.0;
  EXPECT_THROW(e.setSettings(s), InvalidInput);
}

TEST_F(Engine, ALatencyChangeKeepsTheTrackedUser) {
  ConsoleOptions o;
  o.color_every = 0;  // depth is all this needs
  ConsoleEngine e(o);
  // The rear camera learns the room (30 frames), then finds and confirms the person walking.
  int i = 0;
  while (i < 80 && !(e.latest() && e.latest()->head_valid)) {
    e.stepOnce();
    ++i;
  }
  ASSERT_TRUE(e.latest()->head_valid) << "nobody tracked after " << i << " frames";
  ConsoleSettings s = e.settings();
  s.latency_ms = 120.0;
  s.eye_below_top_m = 0.12;
  e.setSettings(s);
  // Rebuilding the tracker would forget the background and the track: 30 frames without a head.
  for (int k = 0; k < 3; ++k) {
    e.stepOnce();
    EXPECT_TRUE(e.latest()->head_valid) << "frame " << k << " after the change";
  }
}

TEST_F(Engine, MovingThePlacementMovesThePipes) {
  ConsoleOptions o;
  ConsoleEngine e(o);
  e.stepOnce();
  const auto before = e.latest()->content;
  LayoutPlacement p = e.placement();
  p.translation += Eigen::Vector3d(0.25, 0.0, 0.0);
  e.setPlacement(p);
  e.stepOnce();
  const auto after = e.latest()->content;
  ASSERT_TRUE(before && after);
  ASSERT_EQ(before->meshes.size(), after->meshes.size());
  const Eigen::Vector3f d = after->meshes[0].positions[0] - before->meshes[0].positions[0];
  EXPECT_LT((d - Eigen::Vector3f(0.25F, 0, 0)).norm(), 1e-5F);
}

TEST_F(Engine, WizardErrorsGoToTheLog) {
  ConsoleOptions o;
  ConsoleEngine e(o);
  e.wizardAccept();  // nothing to accept
  e.stepOnce();
  const std::vector<ConsoleMessage> m = e.messages();
  ASSERT_FALSE(m.empty());
  EXPECT_TRUE(m.back().error);
  EXPECT_NE(m.back().text.find("accept"), std::string::npos) << m.back().text;
}

TEST_F(Engine, ARepeatedErrorIsLoggedOnceWithItsCount) {
  ConsoleOptions o;
  ConsoleEngine e(o);
  const size_t before = e.messages().size();
  for (int i = 0; i < 3; ++i) e.log("front camera: no frame", true);
  e.log("front camera: back");
  const std::vector<ConsoleMessage> m = e.messages();
  ASSERT_EQ(m.size(), before + 3);
  EXPECT_EQ(m[before].text, "front camera: no frame");
  EXPECT_TRUE(m[before].error);
  EXPECT_EQ(m[before + 1].text, "(the message before repeated 2 more times)");
  EXPECT_EQ(m[before + 2].text, "front camera: back");
}

TEST_F(Engine, ABadRigFileNamesIt) {
  TempDir dir("console_rig");
  write(dir / "rig.yaml", "%YAML:1.0\n---\nformat_version: 1\n");
  ConsoleOptions o;
  o.rig_path = dir / "rig.yaml";
  try {
    ConsoleEngine e(o);
    FAIL() << "no error";
  } catch (const FileError& err) {
    EXPECT_NE(std::string(err.what()).find("rig.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace air::console
