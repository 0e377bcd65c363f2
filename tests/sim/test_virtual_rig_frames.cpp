// The VirtualRig as a set of devices: frame stamps on the simulated clock, names, sizes, and
// determinism for a seed whatever the number of threads (design.md §6 "Deterministic for a given
// seed"; virtual_rig.hpp "Timing").
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

#include "geometry/errors.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

namespace air::sim {
namespace {

SceneDescription roomScene() {
  SceneDescription scene = test::baseScene("test room");
  scene.shapes.push_back(test::wall(2.5));
  scene.shapes.push_back(test::box(Eigen::Vector3d(0.2, 0.1, 1.5), Eigen::Vector3d(0.4, 0.3, 0.3)));
  Shape back = test::wall(-3.0);  // behind the rig, for the rear camera
  back.world_from_object.linear() =
      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  scene.shapes.push_back(back);
  scene.rear_sensor.model = DepthModel::Kinect360;
  return scene;
}

cv::Mat checkerImage(const cv::Size& size) {
  cv::Mat image(size, CV_8UC3);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u)
      image.at<cv::Vec3b>(v, u) =
          ((u / 80 + v / 80) % 2) ? cv::Vec3b(255, 255, 255) : cv::Vec3b(0, 0, 0);
  return image;
}

struct Frames {
  RgbdFrame front0, front1, rear0;
};

Frames grabSome(std::uint64_t seed, bool wiggling = true) {
  SceneDescription scene = roomScene();
  scene.imperfections.depth_wiggling = wiggling;
  VirtualRig rig(scene, seed);
  rig.projector().show(checkerImage(rig.projector().resolution()), rig.now());
  Frames f;
  f.front0 = *rig.front().grab();
  f.rear0 = *rig.rear().grab();
  rig.motors().command(0.1, -0.05);
  f.front1 = *rig.front().grab();
  return f;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         std::equal(a.datastart, a.dataend, b.datastart);
}

TEST(VirtualRigDeterminism, SameSeedSameFramesWhateverTheThreads) {
  const int threads = cv::getNumThreads();
  const Frames a = grabSome(42);
  cv::setNumThreads(1);
  const Frames b = grabSome(42);
  cv::setNumThreads(threads);
  EXPECT_TRUE(same(a.front0.depth, b.front0.depth));
  EXPECT_TRUE(same(a.front0.color, b.front0.color));
  EXPECT_TRUE(same(a.front1.depth, b.front1.depth));
  EXPECT_TRUE(same(a.front1.color, b.front1.color));
  EXPECT_TRUE(same(a.rear0.depth, b.rear0.depth));
  EXPECT_TRUE(same(a.rear0.color, b.rear0.color));
  // Consecutive frames draw new noise.
  EXPECT_FALSE(same(a.front0.color, a.front1.color));
}

TEST(VirtualRigDeterminism, OtherSeedOtherNoiseSameGeometry) {
  // Another seed is another unit: its wiggling phase (up to 2 x 2.5 mm between two units, the
  // same over the whole wall) is its own, so it is off here; its per-pixel offsets average out.
  const Frames a = grabSome(42, false);
  const Frames b = grabSome(43, false);
  EXPECT_FALSE(same(a.front0.depth, b.front0.depth));
  EXPECT_FALSE(same(a.front0.color, b.front0.color));
  EXPECT_FALSE(same(a.rear0.depth, b.rear0.depth));
  // The noise differs, the scene does not: mean depth over pixels valid in both within 0.5 mm
  // (σ of ~2 mm averaged over >100k pixels, plus a few flying pixels at the box's edge).
  cv::Mat both = (a.front0.depth > 0) & (b.front0.depth > 0);
  ASSERT_GT(cv::countNonZero(both), 100000);
  EXPECT_NEAR(cv::mean(a.front0.depth, both)[0], cv::mean(b.front0.depth, both)[0], 5e-4);
  // Colour: mean difference below 0.2 grey levels (σ = 2 per pixel, two million pixels).
  EXPECT_NEAR(cv::mean(a.front0.color)[1], cv::mean(b.front0.color)[1], 0.2);
}

TEST(VirtualRigFrames, StampsNamesAndSizes) {
  VirtualRig rig(roomScene(), 1);
  EXPECT_EQ(rig.front().name(), "virtual front Kinect v2 (scene test room)");
  EXPECT_EQ(rig.rear().name(), "virtual rear Kinect 360 (scene test room)");
  EXPECT_EQ(rig.projector().resolution(), cv::Size(1280, 800));
  EXPECT_EQ(rig.now(), 0);
  const Timestamp period = fromSeconds(1.0 / 30.0);
  for (std::uint64_t k = 0; k < 3; ++k) {
    const RgbdFrame f = *rig.front().grab();
    EXPECT_EQ(f.sequence, k);
    EXPECT_EQ(f.depth_time, static_cast<Timestamp>(k) * period);  // the 30 Hz grid
    EXPECT_EQ(f.color_time, f.depth_time);
    EXPECT_EQ(rig.now(), f.depth_time);  // the clock moved to the frame
    EXPECT_EQ(f.depth.size(), cv::Size(512, 424));
    EXPECT_EQ(f.depth.type(), CV_32FC1);
    EXPECT_EQ(f.color.size(), cv::Size(1920, 1080));
    EXPECT_EQ(f.color.type(), CV_8UC3);
  }
  // The rear camera is behind in time: its first frame is at now (the clock never goes back).
  const RgbdFrame r = *rig.rear().grab();
  EXPECT_EQ(r.sequence, 0u);
  EXPECT_EQ(r.depth_time, 2 * period);
  EXPECT_EQ(r.depth.size(), cv::Size(640, 480));
  // After a pause the next frame is the first slot at or after now.
  rig.advance(1.0);
  const Timestamp now = rig.now();
  const RgbdFrame f = *rig.front().grab();
  EXPECT_GE(f.depth_time, now);
  EXPECT_LT(f.depth_time, now + period);
  EXPECT_EQ(f.depth_time % period, 0);
}

TEST(VirtualRigFrames, ProjectorShowsFromItsTimeOnAndRejectsWrongSizes) {
  VirtualRig rig(roomScene(), 1);
  EXPECT_EQ(cv::countNonZero(rig.projectedImage().reshape(1)), 0);  // black at start
  const cv::Mat white(rig.projector().resolution(), CV_8UC3, cv::Scalar::all(255));
  rig.projector().show(white, fromSeconds(0.5));
  EXPECT_EQ(cv::countNonZero(rig.projectedImage().reshape(1)), 0);  // not yet
  const RgbdFrame before = *rig.front().grab();
  rig.advance(0.6);
  EXPECT_EQ(cv::countNonZero(rig.projectedImage().reshape(1)), white.rows * white.cols * 3);
  const RgbdFrame after = *rig.front().grab();
  // The lit wall is brighter once the image shows: ambient alone gives 255 (0.8 x 0.3)^(1/2.2)
  // = 133, with the white image 0.8 x (0.3 + ~0.98 x (2 / 2.5)^2) = 0.74 (the projector's
  // inverse-square falloff, normalised at 2 m: README, "Imperfections") gives 222.
  const cv::Rect patch(800, 350, 50, 50);  // wall above the box, inside the projected image
  EXPECT_NEAR(cv::mean(before.color(patch))[1], 133.0, 2.0);
  EXPECT_NEAR(cv::mean(after.color(patch))[1], 222.0, 4.0);  // the cosine over the patch
  EXPECT_THROW(rig.projector().show(cv::Mat(10, 10, CV_8UC3), rig.now()), InvalidInput);
}

TEST(VirtualRigFrames, RearCameraSeesTheWallBehind) {
  VirtualRig rig(roomScene(), 1);
  const RgbdFrame r = *rig.rear().grab();
  // The wall 3 m behind the world origin; the rear camera sits at z = -0.2 facing -z: 2.8 m.
  const float z = r.depth.at<float>(240, 320);
  EXPECT_NEAR(z, 2.8f, 0.05f);  // Kinect 360 noise at 2.8 m: about 12 mm; quantization 20 mm
}

}  // namespace
}  // namespace air::sim
