// People and sheets move with setTime exactly as personFloorPosition / sheetDisplacement say;
// boards switch poses with setBoardPose.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

using namespace air::sim;

namespace {

SceneDescription base() {
  SceneDescription s;
  s.name = "motion";
  Material m;
  m.name = "grey";
  s.materials.push_back(m);
  return s;
}

Hit cast(const World& w, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) {
  Ray r;
  r.origin = origin;
  r.direction = dir;
  Hit h;
  w.intersect(&r, &h, 1);
  return h;
}

// Tessellated cylinder / sphere: the front-most point may fall on a chord, up to the 0.2 mm
// facet tolerance inside the true surface; plus float32 rounding.
constexpr float kCurvedTol = 0.3e-3f;

}  // namespace

TEST(WorldMotion, PersonWalksBackAndForthAlongThePath) {
  SceneDescription s = base();
  Person p;
  p.name = "walker";
  p.path = {Eigen::Vector3d(0, 1, 3), Eigen::Vector3d(0, 1, 5)};  // floor at y = 1 (y is down)
  p.speed = 0.5;
  p.height = 1.75;
  p.body_radius = 0.2;
  p.head_radius = 0.1;
  p.material = "grey";
  s.people.push_back(p);
  World w(s);
  // Path length 2 m at 0.5 m/s: there at t = 4, back at t = 8.
  for (const auto& [t, z] : std::vector<std::pair<double, double>>{
           {0.0, 3.0}, {2.0, 4.0}, {4.0, 5.0}, {5.0, 4.5}, {8.0, 3.0}, {9.0, 3.5}}) {
    SCOPED_TRACE("t " + std::to_string(t));
    w.setTime(t);
    EXPECT_DOUBLE_EQ(w.time(), t);
    EXPECT_NEAR(personFloorPosition(p, t).z(), z, 1e-12);
    // Body (a cylinder from the floor to 1.55 m) at 0.5 m above the floor: y = 0.5.
    const Hit body = cast(w, Eigen::Vector3f(0, 0.5f, 0), Eigen::Vector3f(0, 0, 1));
    ASSERT_TRUE(body.valid);
    EXPECT_NEAR(body.t, z - p.body_radius, kCurvedTol);
    // Head (a sphere centred 1.65 m above the floor).
    const Eigen::Vector3d head = personHeadCentre(p, t, s.truth.world_up);
    EXPECT_NEAR(head.y(), 1.0 - 1.65, 1e-12);
    const Hit h =
        cast(w, Eigen::Vector3f(0, static_cast<float>(head.y()), 0), Eigen::Vector3f(0, 0, 1));
    ASSERT_TRUE(h.valid);
    EXPECT_NEAR(h.t, z - p.head_radius, kCurvedTol);
    // Above the head: nothing.
    EXPECT_FALSE(cast(w, Eigen::Vector3f(0, -0.8f, 0), Eigen::Vector3f(0, 0, 1)).valid);
  }
}

TEST(WorldMotion, SheetFollowsTheTravellingWave) {
  SceneDescription s = base();
  Shape sheet;
  sheet.kind = Shape::Kind::Sheet;
  sheet.name = "curtain";
  sheet.size = Eigen::Vector3d(1.0, 1.0, 0.0);
  sheet.world_from_object.translation() = Eigen::Vector3d(0, 0, 2);
  sheet.sheet.amplitude = 0.05;
  sheet.sheet.wavelength = 0.8;
  sheet.sheet.frequency = 0.5;
  sheet.sheet.resolution = 11;  // vertices every 0.1 m
  sheet.sheet.pinned_top = true;
  sheet.material = "grey";
  s.shapes.push_back(sheet);
  World w(s);
  for (double t : {0.0, 0.3, 1.1, 2.5}) {
    SCOPED_TRACE("t " + std::to_string(t));
    w.setTime(t);
    for (int i = 1; i < 10; i += 2)
      for (int j = 1; j < 10; j += 3) {
        const double x = -0.5 + 0.1 * i, y = -0.5 + 0.1 * j;
        // Rays along z through grid vertices hit the displaced vertex itself (exact).
        const Hit h = cast(w, Eigen::Vector3f(float(x), float(y), 0), Eigen::Vector3f(0, 0, 1));
        ASSERT_TRUE(h.valid);
        const double expected = 2.0 + sheetDisplacement(sheet, x, y, t);
        EXPECT_NEAR(h.t, expected, 2e-6);  // float32 at 2 m
      }
  }
  // The wave formula itself: pinned at the top edge, full amplitude at the bottom.
  EXPECT_DOUBLE_EQ(sheetDisplacement(sheet, 0.1, -0.5, 0.0), 0.0);
  EXPECT_NEAR(sheetDisplacement(sheet, 0.2, 0.5, 0.0), 0.05 * std::sin(2 * air::kPi * 0.25), 1e-12);
  // Moving half a period later shifts the wave by half a wavelength: the sign flips.
  EXPECT_NEAR(sheetDisplacement(sheet, 0.2, 0.5, 1.0), -sheetDisplacement(sheet, 0.2, 0.5, 0.0),
              1e-12);
}

TEST(WorldMotion, BoardsSwitchPosesAndHide) {
  SceneDescription s = base();
  Shape wall;
  wall.kind = Shape::Kind::Plane;
  wall.name = "wall";
  wall.size = Eigen::Vector3d(4, 4, 0);
  wall.world_from_object.translation() = Eigen::Vector3d(0, 0, 3);
  wall.material = "grey";
  s.shapes.push_back(wall);
  Board b;
  b.name = "b";
  Eigen::Isometry3d p0 = Eigen::Isometry3d::Identity(), p1 = Eigen::Isometry3d::Identity();
  p0.translation() = Eigen::Vector3d(-0.05, -0.05, 1.0);
  p1.translation() = Eigen::Vector3d(-0.05, -0.05, 1.7);
  b.poses = {p0, p1};
  s.boards.push_back(b);
  World w(s);
  const auto t = [&] { return cast(w, Eigen::Vector3f::Zero(), Eigen::Vector3f(0, 0, 1)); };
  EXPECT_NEAR(t().t, 1.0f, 1e-6f);
  w.setBoardPose(0, 1);
  EXPECT_NEAR(t().t, 1.7f, 1e-6f);
  EXPECT_EQ(w.scene().boards[0].active_pose, 1);
  w.setBoardPose(0, -1);
  EXPECT_NEAR(t().t, 3.0f, 1e-6f);  // hidden: the wall behind
  EXPECT_EQ(w.objectNames()[t().object], "wall");
  w.setBoardPose(0, 0);
  EXPECT_NEAR(t().t, 1.0f, 1e-6f);
  EXPECT_THROW(w.setBoardPose(0, 2), air::InvalidInput);
  EXPECT_THROW(w.setBoardPose(1, 0), air::InvalidInput);
}

TEST(WorldMotion, ShippedSheetSceneMoves) {
  const SceneDescription s = loadScene("eval_sheet");
  World w(s);
  const Hit a = cast(w, Eigen::Vector3f(0.2f, 0.3f, 0), Eigen::Vector3f(0, 0, 1));
  w.setTime(1.0);
  const Hit b = cast(w, Eigen::Vector3f(0.2f, 0.3f, 0), Eigen::Vector3f(0, 0, 1));
  ASSERT_TRUE(a.valid && b.valid);
  EXPECT_GT(std::abs(a.t - b.t), 1e-3f);  // the curtain moved by millimetres at least
}
