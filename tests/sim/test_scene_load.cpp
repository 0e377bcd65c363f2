// Shipped scenes: every one loads, builds a World, and carries what the brief asks of it (a true
// rig with deliberate imperfections, boards visible where calibration needs them, a person in
// view of the rear camera).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "calibration/calibration_steps.hpp"
#include "geometry/pose.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

using air::degToRad;
using air::radToDeg;
using namespace air::sim;

namespace {

const std::vector<std::string> kRequired = {"room",
                                            "eval_flat_wall",
                                            "eval_tilted_box",
                                            "eval_curved",
                                            "eval_complex_1",
                                            "eval_complex_2",
                                            "eval_sheet",
                                            "eval_real_boxes",
                                            "eval_real_stacked",
                                            "eval_real_cylinders",
                                            "calibration",
                                            "living_room"};

/// Whether camera `cam` at world_from_cam sees world point p inside its image with `border` px.
bool projectsInside(const air::PinholeCamera& cam, const Eigen::Isometry3d& world_from_cam,
                    const Eigen::Vector3d& p, double border = 2.0) {
  const Eigen::Vector3d c = world_from_cam.inverse() * p;
  if (c.z() <= 0.1) return false;
  const Eigen::Vector2d px = cam.project(c);
  return px.x() >= border && px.y() >= border && px.x() <= cam.width - 1 - border &&
         px.y() <= cam.height - 1 - border;
}

/// Whether the segment from the camera centre to p is free (p itself excluded).
bool unoccluded(const World& world, const Eigen::Vector3d& from, const Eigen::Vector3d& p) {
  Ray r;
  r.origin = from.cast<float>();
  r.direction = (p - from).cast<float>();
  r.tnear = 1e-4f;
  r.tfar = 1.0f - 1e-3f;  // stop 0.1 % (2 mm at 2 m) short of p, which lies on the board face
  std::uint8_t blocked = 0;
  world.occluded(&r, &blocked, 1);
  return blocked == 0;
}

}  // namespace

TEST(ShippedScenes, AllRequiredScenesAreShipped) {
  const auto names = shippedScenes();
  for (const auto& n : kRequired)
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n << " missing";
}

TEST(ShippedScenes, EveryShippedSceneLoadsAndBuildsAWorld) {
  for (const auto& name : shippedScenes()) {
    SCOPED_TRACE(name);
    const SceneDescription scene = loadScene(name);
    EXPECT_EQ(scene.name, name);
    EXPECT_FALSE(scene.description.empty());
    EXPECT_TRUE(scene.truth.invalidReason().empty()) << scene.truth.invalidReason();
    World world(scene);
    EXPECT_GT(world.triangleCount(), 0u);
    // A ray straight ahead of the front camera hits something in every scene.
    Ray r;
    Hit h;
    world.intersect(&r, &h, 1);
    EXPECT_TRUE(h.valid);
  }
}

TEST(ShippedScenes, EveryRigIsDeliberatelyImperfect) {
  for (const auto& name : shippedScenes()) {
    SCOPED_TRACE(name);
    const auto rig = loadScene(name).truth;
    const auto& pan = rig.motors.pan;
    const auto& tilt = rig.motors.tilt;
    // Tilted axes ~1-2 deg off ideal.
    const double pan_tilt_deg =
        radToDeg(std::acos(std::abs(pan.direction.dot(Eigen::Vector3d(0, -1, 0)))));
    const double tilt_tilt_deg =
        radToDeg(std::acos(std::abs(tilt.direction.dot(Eigen::Vector3d(1, 0, 0)))));
    EXPECT_GT(pan_tilt_deg, 0.5);
    EXPECT_LT(pan_tilt_deg, 3.0);
    EXPECT_GT(tilt_tilt_deg, 0.5);
    EXPECT_LT(tilt_tilt_deg, 3.0);
    // Axis points offset by a few centimetres.
    EXPECT_GT(pan.point.norm(), 0.01);
    EXPECT_LT(pan.point.norm(), 0.1);
    EXPECT_GT(tilt.point.norm(), 0.01);
    EXPECT_LT(tilt.point.norm(), 0.1);
    // Gain errors of a few per cent, offsets of ~1-2 deg.
    for (const auto* a : {&pan, &tilt}) {
      EXPECT_GT(std::abs(a->gain - 1.0), 0.01);
      EXPECT_LT(std::abs(a->gain - 1.0), 0.08);
      EXPECT_GT(std::abs(radToDeg(a->offset)), 0.5);
      EXPECT_LT(std::abs(radToDeg(a->offset)), 3.0);
    }
    // Projector lens shift: principal point near the bottom edge.
    EXPECT_GT(rig.projector.cy, 0.9 * rig.projector.height);
    EXPECT_LT(rig.projector.cy, 1.1 * rig.projector.height);
    // The rear camera looks backwards: its optical axis is roughly world -z.
    const Eigen::Vector3d rear_axis = rig.world_from_rear.linear().col(2);
    EXPECT_LT(rear_axis.z(), -0.9);
  }
}

TEST(ShippedScenes, ModelDefaultsFollowTheSensorFigures) {
  // sensors.md: Kinect v2 depth 512x424 with FOV about 70.6 x 60 deg, color 1920x1080 about 5 cm
  // away; Kinect 360 depth 640x480, about 58 deg wide.
  const auto rig = loadScene("eval_flat_wall").truth;
  EXPECT_EQ(rig.front.depth.width, 512);
  EXPECT_EQ(rig.front.depth.height, 424);
  const double hfov = radToDeg(2.0 * std::atan(0.5 * rig.front.depth.width / rig.front.depth.fx));
  const double vfov = radToDeg(2.0 * std::atan(0.5 * rig.front.depth.height / rig.front.depth.fy));
  EXPECT_NEAR(hfov, 70.6, 1.5);  // tolerance: "about" in the datasheet figures
  EXPECT_NEAR(vfov, 60.0, 1.5);
  EXPECT_EQ(rig.front.color.width, 1920);
  EXPECT_NEAR(rig.front.color_from_depth.translation().norm(), 0.05, 0.01);
  EXPECT_EQ(rig.rear.depth.width, 640);
  EXPECT_NEAR(radToDeg(2.0 * std::atan(0.5 * rig.rear.depth.width / rig.rear.depth.fx)), 58.0, 1.5);
}

TEST(ShippedScenes, AxisBoardIsSeenOverThePanTiltSweep) {
  // The motor-axes step visits the default SweepPlan's poses (pan -30..30 deg at tilt 0, tilt
  // -20..20 at pan 0, combined extras up to 2/3 of both spans) and the servo-lag step moves
  // through the default ServoLagPlan's ranges (one axis at a time, 2 deg beyond each start for
  // the rest it sets off from): every inner corner of the axis board must stay inside the front
  // color image (84 x 54 deg), unoccluded, at each of them, and inside the depth image (70 x 60
  // deg, narrower) where |pan| <= 20 deg. The poses the plans never visit (pan 30 with tilt 20)
  // need not see it: that is what lets the board stand nearer, where it tells the pan axis's
  // position from a turn (the README's calibration section).
  const SceneDescription scene = loadScene("calibration");
  const World world(scene);
  const auto it = std::find_if(scene.boards.begin(), scene.boards.end(),
                               [](const Board& b) { return b.name == "axis_board"; });
  ASSERT_NE(it, scene.boards.end());
  ASSERT_EQ(it->active_pose, 0);
  const Eigen::Isometry3d world_from_board = it->poses[0];
  const auto& rig = scene.truth;
  std::vector<air::PanTilt> poses;
  for (const air::SweepPose& p : air::SweepPlan{}.poses()) poses.push_back(p.pose);
  const air::ServoLagPlan lag;
  for (double a : {lag.pan_from_deg - 2.0, lag.pan_from_deg, lag.pan_to_deg})
    poses.push_back({degToRad(a), 0.0});
  for (double a : {lag.tilt_from_deg - 2.0, lag.tilt_from_deg, lag.tilt_to_deg})
    poses.push_back({0.0, degToRad(a)});
  ASSERT_GT(poses.size(), 40u);
  double widest = 0.0;
  for (const air::PanTilt& pt : poses) {
    SCOPED_TRACE("pan " + std::to_string(radToDeg(pt.pan)) + " tilt " +
                 std::to_string(radToDeg(pt.tilt)));
    widest = std::max(widest, std::abs(radToDeg(pt.pan)));
    const Eigen::Isometry3d wf = rig.worldFromFront(pt.pan, pt.tilt);
    const Eigen::Isometry3d wc = rig.worldFromFrontColor(pt.pan, pt.tilt);
    for (const auto& c : it->cornerPoints()) {
      const Eigen::Vector3d p = world_from_board * c;
      if (std::abs(radToDeg(pt.pan)) <= 20.0) {
        EXPECT_TRUE(projectsInside(rig.front.depth, wf, p));
      }
      EXPECT_TRUE(projectsInside(rig.front.color, wc, p));
      EXPECT_TRUE(unoccluded(world, wf.translation(), p));
    }
  }
  EXPECT_NEAR(widest, 30.0, 1e-9) << "the plan's pan sweep reaches 30 deg";
}

TEST(ShippedScenes, RearBoardPosesAreSeenByTheRearAndTheTurnedFrontCamera) {
  const SceneDescription scene = loadScene("calibration");
  World world(scene);
  const auto it = std::find_if(scene.boards.begin(), scene.boards.end(),
                               [](const Board& b) { return b.name == "rear_board"; });
  ASSERT_NE(it, scene.boards.end());
  const int index = static_cast<int>(it - scene.boards.begin());
  ASSERT_GE(it->poses.size(), 4u);
  const auto& rig = scene.truth;
  // The front camera, the platform turned 180 deg (commanded angle for a true 180).
  const double pan_cmd = rig.motors.pan.commandedAngle(degToRad(180.0));
  const Eigen::Isometry3d wf = rig.worldFromFront(pan_cmd, 0.0);
  for (std::size_t k = 0; k < it->poses.size(); ++k) {
    SCOPED_TRACE("pose " + std::to_string(k));
    world.setBoardPose(index, static_cast<int>(k));
    for (const auto& c : it->cornerPoints()) {
      const Eigen::Vector3d p = it->poses[k] * c;
      EXPECT_TRUE(projectsInside(rig.rear.depth, rig.world_from_rear, p));
      EXPECT_TRUE(projectsInside(rig.front.depth, wf, p));
      EXPECT_TRUE(unoccluded(world, rig.world_from_rear.translation(), p));
    }
  }
}

TEST(ShippedScenes, IntrinsicsBoardPosesFillTheFrontView) {
  const SceneDescription scene = loadScene("calibration");
  const auto it = std::find_if(scene.boards.begin(), scene.boards.end(),
                               [](const Board& b) { return b.name == "intrinsics_board"; });
  ASSERT_NE(it, scene.boards.end());
  EXPECT_GE(it->poses.size(), 10u);
  int tilted = 0;
  for (const auto& pose : it->poses) {
    for (const auto& c : it->cornerPoints())
      EXPECT_TRUE(projectsInside(scene.truth.front.color,
                                 scene.truth.front.color_from_depth.inverse(),
                                 pose * c));  // the color camera is the one calibrated
    const double angle = radToDeg(std::acos(pose.linear().col(2).dot(Eigen::Vector3d::UnitZ())));
    if (angle > 15.0) ++tilted;
  }
  EXPECT_GE(tilted, 6);  // intrinsics need views at several tilts
}

TEST(ShippedScenes, LivingRoomPersonWalksInViewOfTheRearCamera) {
  const SceneDescription scene = loadScene("living_room");
  ASSERT_EQ(scene.people.size(), 1u);
  const Person& p = scene.people[0];
  const auto& rig = scene.truth;
  const World world(scene);
  for (double t = 0.0; t < 8.0; t += 0.5) {
    SCOPED_TRACE("t " + std::to_string(t));
    const Eigen::Vector3d head = personHeadCentre(p, t, rig.world_up);
    const Eigen::Vector3d top = head + rig.world_up * p.head_radius;
    const double dist = (head - rig.world_from_rear.translation()).norm();
    EXPECT_GT(dist, 1.0);
    EXPECT_LT(dist, 3.2);
    EXPECT_TRUE(projectsInside(rig.rear.depth, rig.world_from_rear, head));
    EXPECT_TRUE(projectsInside(rig.rear.depth, rig.world_from_rear, top));
  }
  // The scene also has the furniture the brief lists, and a mesh.
  int meshes = 0, cylinders = 0, boxes = 0;
  for (const auto& s : scene.shapes) {
    meshes += s.kind == Shape::Kind::Mesh;
    cylinders += s.kind == Shape::Kind::Cylinder;
    boxes += s.kind == Shape::Kind::Box;
  }
  EXPECT_GE(meshes, 1);
  EXPECT_GE(cylinders, 1);
  EXPECT_GE(boxes, 3);
}

TEST(ShippedScenes, TiltedBoxHasAGrazingFace) {
  // One face of the box is seen at 10-25 deg to the depth camera's ray through its centre.
  const SceneDescription scene = loadScene("eval_tilted_box");
  const auto it = std::find_if(scene.shapes.begin(), scene.shapes.end(),
                               [](const Shape& s) { return s.kind == Shape::Kind::Box; });
  ASSERT_NE(it, scene.shapes.end());
  double most_grazing = 90.0;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      const Eigen::Vector3d centre =
          it->world_from_object * (0.5 * sign * it->size[axis] * Eigen::Vector3d(n.cwiseAbs()));
      const Eigen::Vector3d wn = it->world_from_object.linear() * n;
      const Eigen::Vector3d ray = centre.normalized();
      if (wn.dot(ray) >= 0.0) continue;  // faces away
      const double to_surface = radToDeg(std::asin(std::abs(wn.dot(ray))));
      most_grazing = std::min(most_grazing, to_surface);
    }
  EXPECT_GE(most_grazing, 10.0);
  EXPECT_LE(most_grazing, 25.0);
}

TEST(ShippedScenes, LoadsByPathAndResolvesRelativeFiles) {
  const std::string path = resourceDir() + "/scenes/living_room.yaml";
  const SceneDescription scene = loadScene(path);
  EXPECT_EQ(scene.file, path);
  const Material* poster = scene.findMaterial("poster");
  ASSERT_NE(poster, nullptr);
  EXPECT_EQ(poster->pattern, Material::Pattern::Image);
  EXPECT_EQ(poster->image.type(), CV_32FC3);
  EXPECT_FALSE(poster->image.empty());
  for (const auto& s : scene.shapes)
    if (s.kind == Shape::Kind::Mesh) {
      EXPECT_TRUE(std::filesystem::exists(s.mesh_path)) << s.mesh_path;
    }
}

TEST(SceneFormat, PoseKeysMeanWhatTheReadmeSays) {
  const auto dir = std::filesystem::temp_directory_path() / "air_scene_pose_keys";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "poses.yaml").string();
  std::ofstream(path) << R"(name: poses
materials: [{name: m}]
shapes:
  - {type: plane, size: [1, 1], position: [1, 0, 2], face_towards: [0, 0, 0], material: m}
  - {type: plane, size: [1, 1], position: [1, 0, 2], look_at: [1, 0, 5], material: m}
  - {type: box, size: [1, 1, 1], position: [0, 0, 3], rotation_deg: [0, 90, 0], material: m}
boards:
  - {cols: 4, rows: 3, square: 0.1, poses: [{center: [0, 0, 1]}, {position: [0, 0, 1]}]}
rig:
  pan: {direction: [0.02, -1, 0], offset_deg: 2}
)";
  const SceneDescription s = loadScene(path);
  // face_towards: the front (-z) side looks at the target.
  const Eigen::Vector3d front = -(s.shapes[0].world_from_object.linear().col(2));
  EXPECT_NEAR(front.dot((Eigen::Vector3d(0, 0, 0) - Eigen::Vector3d(1, 0, 2)).normalized()), 1.0,
              1e-9);
  // look_at: +z looks at the target.
  EXPECT_NEAR(s.shapes[1].world_from_object.linear().col(2).dot(Eigen::Vector3d::UnitZ()), 1.0,
              1e-9);
  // rotation_deg: degrees about x, y, z.
  EXPECT_NEAR((s.shapes[2].world_from_object.linear() * Eigen::Vector3d::UnitX()).z(), -1.0, 1e-9);
  // center: the middle of the corner grid; position: the first inner corner.
  EXPECT_NEAR((s.boards[0].poses[0].translation() - Eigen::Vector3d(-0.15, -0.1, 1)).norm(), 0,
              1e-12);
  EXPECT_NEAR((s.boards[0].poses[1].translation() - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
  // Axis directions within 1 % of unit are normalised; offsets are degrees in the file.
  EXPECT_NEAR(s.truth.motors.pan.direction.norm(), 1.0, 1e-12);
  EXPECT_NEAR(s.truth.motors.pan.offset, degToRad(2.0), 1e-12);
  std::filesystem::remove_all(dir);
}
