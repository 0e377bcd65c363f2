// People and sheets move with setTime exactly as personFloorPosition / sheetDisplacement say;
// boards switch poses with setBoardPose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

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
  p.shaped = false;  // the plain body (the default): a cylinder and a sphere, exact distances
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

// The anthropometric body (resources/scenes/README.md, person_bodies): measured by rays across it
// at known heights, as the rear camera would see it, a person facing the camera at the origin.
TEST(WorldMotion, APersonHasShouldersArmsANeckAndAHeadWithANoseFacingTheCamera) {
  SceneDescription s = base();
  Person p;
  p.name = "user";
  p.path = {Eigen::Vector3d(0, 1, -2)};  // floor at y = 1 (y is down), 2 m from the camera
  p.height = 1.75;
  p.body_radius = 0.2;
  p.head_radius = 0.1;
  p.eye_below_top = 0.11;
  p.eye_forward = 0.09;
  p.material = "grey";
  p.shaped = true;  // the key person_bodies (loadScene sets it; a bare Person is plain)
  s.people.push_back(p);
  const Eigen::Vector3f towards_person(0, 0, -1);
  // Full width of the body at a height above the floor: rays from in front, 2 mm apart.
  auto width = [&](const World& w, double above_floor) {
    const float y = static_cast<float>(1.0 - above_floor);
    float lo = 1e9f, hi = -1e9f;
    for (float x = -0.4f; x <= 0.4f; x += 0.002f)
      if (cast(w, Eigen::Vector3f(x, y, 0), towards_person).valid) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    return hi > lo ? static_cast<double>(hi - lo) : 0.0;
  };
  // Nearest point of the face along the middle line, at a height above the floor.
  auto front = [&](const World& w, double above_floor) {
    const Hit h =
        cast(w, Eigen::Vector3f(0, static_cast<float>(1.0 - above_floor), 0), towards_person);
    return h.valid ? static_cast<double>(h.t) : 1e9;
  };
  {
    const World w(s);
    // The head: 0.8 x head_radius across at its widest (16 cm), not a 20 cm sphere; 2 mm rays.
    EXPECT_NEAR(width(w, 1.75 - 0.115), 0.16, 0.005);
    // Shoulders with the arms: the full breadth, 2 body_radius; the neck 11 cm; arms at the
    // sides at the waist (1.1 m above the floor: the arms reach down to 1.43 - 0.58 m) keep it.
    EXPECT_NEAR(width(w, 1.40), 0.40, 0.006);
    EXPECT_NEAR(width(w, 1.49), 0.11, 0.005);
    EXPECT_NEAR(width(w, 1.10), 0.40, 0.006);
    // Below the hands only the legs and hips' elliptic cylinder: 2 x (0.2 - 0.045) = 0.31 m.
    EXPECT_NEAR(width(w, 0.5), 0.31, 0.005);
    // The nose: the nearest point of the face, 3.5 cm under the eyes, standing 1.2-2.5 cm out
    // of the face around it (at the eyes' height, off its sides).
    double nearest = 1e9, nearest_height = 0.0;
    for (double above = 1.45; above <= 1.75; above += 0.002)
      if (front(w, above) < nearest) {
        nearest = front(w, above);
        nearest_height = above;
      }
    EXPECT_NEAR(nearest_height, 1.75 - 0.11 - 0.035, 0.01);
    const double face_at_eyes = front(w, 1.75 - 0.11);
    EXPECT_GT(face_at_eyes - nearest, 0.012);
    EXPECT_LT(face_at_eyes - nearest, 0.025);
    // The eyes (the tracking truth) sit in the head, behind its front by about a centimetre.
    const Eigen::Vector3d eye =
        personEyePosition(p, 0.0, s.truth.world_up, Eigen::Vector3d::Zero());
    const double eye_depth = -eye.z();  // the camera looks along -z from the origin here
    EXPECT_GT(eye_depth - face_at_eyes, 0.005);
    EXPECT_LT(eye_depth - face_at_eyes, 0.02);
  }
  // Standing off to the side, the person turns to face the camera: the nose points at it.
  s.people.front().path = {Eigen::Vector3d(1.2, 1, -2)};
  const Eigen::Isometry3d pose =
      personPose(s.people.front(), 0.0, s.truth.world_up, s.truth.world_from_rear.translation());
  const Eigen::Vector3d facing = pose.linear() * personRestForward(s.truth.world_up);
  const Eigen::Vector3d wanted = Eigen::Vector3d(-1.2, 0, 2).normalized();
  EXPECT_NEAR(facing.dot(wanted), 1.0, 1e-9);
  // The key off: the first wave's plain body, a 20 cm sphere for a head.
  s.people.front().path = {Eigen::Vector3d(0, 1, -2)};
  s.people.front().shaped = false;
  const World plain(s);
  EXPECT_NEAR(width(plain, 1.65), 0.20, 0.005);
  EXPECT_NEAR(width(plain, 1.40), 0.40, 0.005);
}

// The scene key: a scene's people get the body by default and the plain one with
// `imperfections: {person_bodies: false}`; their head proportions are read and checked.
TEST(WorldMotion, ThePersonBodiesKeyShapesTheScenesPeople) {
  const std::string path = ::testing::TempDir() + "person_bodies.yaml";
  const std::string scene =
      "name: t\nmaterials: [{name: grey}]\n"
      "people: [{name: u, path: [[0, 1, -2]], material: grey, head_breadth_ratio: 0.77, "
      "head_height_ratio: 1.2}]\n";
  for (const bool on : {false, true}) {
    air::sim::test::writeTextFile(path,
                                  scene + (on ? "" : "imperfections: {person_bodies: false}\n"));
    const SceneDescription s = loadScene(path);
    EXPECT_EQ(s.imperfections.person_bodies, on);
    ASSERT_EQ(s.people.size(), 1u);
    EXPECT_EQ(s.people.front().shaped, on);
    EXPECT_DOUBLE_EQ(s.people.front().head_breadth_ratio, 0.77);
    EXPECT_DOUBLE_EQ(s.people.front().head_height_ratio, 1.2);
    // The head's centre sits its own half-height below the top (shaped) or a radius (plain).
    const Eigen::Vector3d up = s.truth.world_up;
    const double below_top = (personFloorPosition(s.people.front(), 0.0) + up * 1.75 -
                              personHeadCentre(s.people.front(), 0.0, up))
                                 .dot(up);
    EXPECT_NEAR(below_top, on ? 0.12 : 0.1, 1e-12);
  }
  // A ratio outside a head's is refused, naming the field.
  air::sim::test::writeTextFile(path,
                                "name: t\nmaterials: [{name: grey}]\n"
                                "people: [{path: [[0, 1, -2]], material: grey, "
                                "head_height_ratio: 2.5}]\n");
  try {
    loadScene(path);
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("head_height_ratio"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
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
