// The calibration scene's Gray-code board, by geometry alone (no rendering): every pose is lit
// by the projector and seen by the front color camera with the platform at commanded (0, 0), with
// room around each corner for the decoder's window, and the poses are tilted enough for the
// projector's focal length to be determined.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "calibration/chessboard.hpp"
#include "calibration/intrinsics_calibration.hpp"

#include "geometry/pose.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/projector_light.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"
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

// The shipped intrinsics board's print (board_print) and bow (board_warp) at the calibration
// scene's 22 poses, seen by the true front colour camera (its thin-prism lens) with corners of
// 0.03 px noise (the rendered corners' figure): by geometry alone, what the print does to the
// intrinsics and what releasing it (the default) gives back. The poses, seed and noise were
// fixed before the figures were seen.
TEST(CalibrationScene, TheIntrinsicsBoardsPrintIsReleased) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  const sim::SceneDescription scene = sim::loadScene("calibration");
  const auto it = std::find_if(scene.boards.begin(), scene.boards.end(),
                               [](const sim::Board& b) { return b.name == "intrinsics_board"; });
  ASSERT_NE(it, scene.boards.end());
  ASSERT_FALSE(it->print_offsets.empty());
  const PinholeCamera& truth = scene.truth.front.color;
  const Eigen::Isometry3d color_from_world = scene.truth.worldFromFrontColor(0.0, 0.0).inverse();
  BoardSpec spec;
  spec.cols = it->cols;
  spec.rows = it->rows;
  spec.square = it->square;
  const auto views = [&](bool printed) {
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.03);
    const std::vector<Eigen::Vector3d> corners =
        printed ? it->printedCornerPoints() : it->cornerPoints();
    std::vector<BoardView> out;
    for (std::size_t k = 0; k < it->poses.size(); ++k) {
      BoardView v;
      v.name = "pose " + std::to_string(k);
      v.object_points = spec.objectPoints();
      for (const Eigen::Vector3d& c : corners) {
        const Eigen::Vector3d p = color_from_world * it->poses[k] * it->surfacePoint(c.x(), c.y());
        const Eigen::Vector2d px = truth.project(p);
        v.image_points.emplace_back(static_cast<float>(px.x() + noise(rng)),
                                    static_cast<float>(px.y() + noise(rng)));
      }
      out.push_back(v);
    }
    return out;
  };
  IntrinsicsOptions exact;
  exact.release_points = false;
  IntrinsicsOptions held;
  held.hold_smooth_print = true;
  const IntrinsicsResult perfect = calibrateIntrinsics(views(false), truth.size(), exact);
  const IntrinsicsResult assumed = calibrateIntrinsics(views(true), truth.size(), exact);
  const IntrinsicsResult released = calibrateIntrinsics(views(true), truth.size(), {});
  const IntrinsicsResult smooth_held = calibrateIntrinsics(views(true), truth.size(), held);
  const auto line = [&](const char* what, const IntrinsicsResult& r) {
    std::printf("[ figures  ] %-34s fx %+.3f %%, cx %+.2f, cy %+.2f px; RMS %.3f px\n", what,
                100.0 * (r.camera.fx / truth.fx - 1.0), r.camera.cx - truth.cx,
                r.camera.cy - truth.cy, r.rms);
  };
  line("perfect print:", perfect);
  line("the print taken as exact:", assumed);
  line("released (default):", released);
  line("released, its smooth part held:", smooth_held);
  const auto centre = [&](const IntrinsicsResult& r) {
    return std::hypot(r.camera.cx - truth.cx, r.camera.cy - truth.cy);
  };
  // Measured: the perfect print's principal point 0.56 px off (the fit's own scatter at these
  // poses and noise), the print taken as exact 3.3 px, released 0.53 px, its smooth part held
  // 3.1 px (the print's error is mostly smooth here). The print's bias is present, and the
  // release takes it out to within the perfect print's own figure and half as much again.
  EXPECT_GT(centre(assumed), 2.0);
  EXPECT_LT(centre(released), 1.5 * centre(perfect));
  EXPECT_GT(centre(smooth_held), 2.0);
  EXPECT_LT(released.rms, 1.1 * perfect.rms);  // the print's share of the residual is gone
  EXPECT_GT(assumed.rms, 2.0 * perfect.rms);   // and it is most of the nominal grid's
  EXPECT_NEAR(released.rms_nominal, assumed.rms, 0.01);  // OpenCV's figure, the print in it
}

// The front camera (a Kinect v2) gives its infrared amplitude image with each depth image; the
// intrinsics and depth boards show in it, and their corners are found where the true depth lens
// sees the printed corners (the depth-colour step's use of it). The rear camera (a Kinect 360,
// whose infrared is its dot pattern) gives none; the key turns it off. Seed 1, the intrinsics
// board's nearest, farthest and most tilted poses and the depth board's farthest, fixed before the
// figures were seen.
TEST(CalibrationScene, TheFrontCamerasInfraredImageShowsTheBoardWhereItsLensSeesIt) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  const sim::SceneDescription scene = sim::loadScene("calibration");
  const auto index = [&](const char* name) {
    const auto it = std::find_if(scene.boards.begin(), scene.boards.end(),
                                 [&](const sim::Board& b) { return b.name == name; });
    EXPECT_NE(it, scene.boards.end()) << name;
    return static_cast<int>(it - scene.boards.begin());
  };
  const int axis = index("axis_board");
  const int near_board = index("intrinsics_board");
  const int far_board = index("depth_board");
  sim::VirtualRig rig(scene, 1);
  rig.setColorEnabled(false, false);
  rig.setBoardPose(axis, -1);  // a second 9x6 board in view would be found instead
  const PinholeCamera& depth = rig.truth().front.depth;
  struct Case {
    int board, pose;
  };
  for (const Case c :
       {Case{near_board, 5}, Case{near_board, 6}, Case{near_board, 7},
        Case{far_board, static_cast<int>(scene.boards[far_board].poses.size()) - 1}}) {
    SCOPED_TRACE(scene.boards[static_cast<size_t>(c.board)].name + " pose " +
                 std::to_string(c.pose));
    rig.setBoardPose(near_board, -1);
    rig.setBoardPose(far_board, -1);
    rig.setBoardPose(c.board, c.pose);
    const std::optional<RgbdFrame> f = rig.front().grab();
    ASSERT_TRUE(f.has_value());
    ASSERT_EQ(f->ir.type(), CV_8UC1);
    ASSERT_EQ(f->ir.size(), f->depth.size());
    const sim::Board& b = scene.boards[static_cast<size_t>(c.board)];
    BoardSpec spec;
    spec.cols = b.cols;
    spec.rows = b.rows;
    spec.square = b.square;
    const BoardDetection d = detectBoard(f->ir, spec);
    ASSERT_TRUE(d.found) << d.reason;
    const Eigen::Isometry3d depth_from_world = rig.trueWorldFromFront().inverse();
    const std::vector<Eigen::Vector3d> printed = b.printedCornerPoints();
    ASSERT_EQ(d.corners.size(), printed.size());
    double ss = 0.0;
    for (size_t i = 0; i < printed.size(); ++i) {
      const Eigen::Vector2d truth =
          depth.project(depth_from_world * b.poses[static_cast<size_t>(c.pose)] * printed[i]);
      ss += (truth - Eigen::Vector2d(d.corners[i].x, d.corners[i].y)).squaredNorm();
    }
    const double rms = std::sqrt(ss / static_cast<double>(printed.size()));
    std::printf("infrared corners against the true depth lens: %.3f px RMS\n", rms);
    // The amplitude's noise and a 512 x 424 image's 8-20 px squares: corners to a few tenths.
    EXPECT_LT(rms, 0.3);
  }
  // The amplitude's model: a white surface square on at 1 m gives 200 levels, a quarter at 2 m.
  EXPECT_NEAR(sim::DepthRenderer::infraredLevel(0.85, 1.0, 1.0, 1.0), 200.0, 1e-9);
  EXPECT_NEAR(sim::DepthRenderer::infraredLevel(0.85, 2.0, 1.0, 1.0), 50.0, 1e-9);
  EXPECT_NEAR(sim::DepthRenderer::infraredLevel(0.04, 1.0, 0.5, 1.0), 200.0 / 0.85 * 0.02, 1e-9);
  EXPECT_TRUE(rig.rear().grab()->ir.empty());
  rig.setInfraredEnabled(false, false);
  EXPECT_TRUE(rig.front().grab()->ir.empty());
}

}  // namespace
}  // namespace air
