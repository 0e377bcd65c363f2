// The calibration scene's Gray-code board, by geometry alone (no rendering): every pose is lit
// by the projector and seen by the front color camera with the platform at commanded (0, 0), with
// room around each corner for the decoder's window, and the poses are tilted enough for the
// projector's focal length to be determined.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "geometry/pose.hpp"
#include "sim/projector_light.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace air {
namespace {

bool inside(const PinholeCamera& cam, const Eigen::Isometry3d& world_from_cam,
            const Eigen::Vector3d& p, double border) {
  const Eigen::Vector3d c = world_from_cam.inverse() * p;
  if (c.z() <= 0.1) return false;
  const Eigen::Vector2d px = cam.project(c);
  return px.x() >= border && px.y() >= border && px.x() <= cam.width - 1 - border &&
         px.y() <= cam.height - 1 - border;
}

TEST(CalibrationScene, GrayCodeBoardPosesAreLitAndSeen) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  const sim::SceneDescription scene = sim::loadScene("calibration");
  const auto it = std::find_if(scene.boards.begin(), scene.boards.end(),
                               [](const sim::Board& b) { return b.name == "graycode_board"; });
  ASSERT_NE(it, scene.boards.end());
  EXPECT_EQ(it->active_pose, -1);  // hidden until the Gray-code capture shows it
  ASSERT_GE(it->poses.size(), 6u);
  sim::World world(scene);
  const int index = static_cast<int>(it - scene.boards.begin());
  const RigCalibration& rig = scene.truth;
  // Commanded (0, 0), where the capture holds the platform (its true pose includes the offsets).
  const Eigen::Isometry3d world_from_projector = rig.worldFromProjector(0.0, 0.0);
  const Eigen::Isometry3d world_from_color = rig.worldFromFrontColor(0.0, 0.0);
  // The decoder fits a homography in a window of radius 20 camera px round each corner, ~36
  // projector px at these distances (the projector's pixels are ~0.55 of the camera's): 40 px.
  const double projector_border = 40.0;
  const double camera_border = 25.0;
  // The projector is focused on the board (README, "Imperfections", projector_defocus): the
  // finest Gray-code stripes are 1 projector pixel wide, their contrast exp(-pi^2 sigma^2 / 2)
  // (a Gaussian blur at 0.5 cycles per pixel): 17 % at the 0.6 px in focus, 2 % at 0.9 px, under
  // 1 % at 1 px. The Gray-code calibration decodes at this scene's worst corner (0.83 px) and
  // decodes nothing (the decoder's 4 grey levels per bit) at the 1.3-1.9 px of a 2 m focus.
  const sim::ProjectorLight light(rig.projector, sim::projectorLightConfig(scene));
  double worst_blur = 0.0;
  int tilted = 0;
  for (size_t k = 0; k < it->poses.size(); ++k) {
    SCOPED_TRACE("pose " + std::to_string(k));
    world.setBoardPose(index, static_cast<int>(k));
    const Eigen::Isometry3d& world_from_board = it->poses[k];
    for (const Eigen::Vector3d& c : it->cornerPoints()) {
      const Eigen::Vector3d p = world_from_board * c;
      EXPECT_TRUE(inside(rig.projector, world_from_projector, p, projector_border));
      EXPECT_TRUE(inside(rig.front.color, world_from_color, p, camera_border));
      worst_blur =
          std::max(worst_blur, light.blurSigmaAt((world_from_projector.inverse() * p).z()));
      const Eigen::Vector3d origins[] = {world_from_projector.translation(),
                                         world_from_color.translation()};
      for (const Eigen::Vector3d& from : origins) {
        sim::Ray r;
        r.origin = from.cast<float>();
        r.direction = (p - from).cast<float>();
        r.tnear = 1e-4f;
        r.tfar = 1.0f - 1e-3f;  // stop short of p, which lies on the board face
        std::uint8_t blocked = 0;
        world.occluded(&r, &blocked, 1);
        EXPECT_EQ(blocked, 0);
      }
    }
    // The printed face looks towards the rig (board -z towards the cameras).
    const Eigen::Vector3d normal = world_from_board.linear().col(2);
    EXPECT_GT(normal.dot(world_from_board.translation() - world_from_projector.translation()), 0.0);
    if (radToDeg(std::acos(normal.dot(Eigen::Vector3d::UnitZ()))) > 15.0) ++tilted;
  }
  EXPECT_GE(tilted, 6);  // Zhang's method (and so the projector's) needs several tilts
  EXPECT_GT(worst_blur, scene.projector.blur_px);  // defocus is on, a little off the focus
  EXPECT_LT(worst_blur, 0.9);
}

}  // namespace
}  // namespace air
