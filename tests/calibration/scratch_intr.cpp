// SCRATCH (to be removed): intrinsics from the calibration scene's board, detector variants.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "calibration/intrinsics_calibration.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"
using namespace air;
int main(int argc, char** argv) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  const std::string dir = argv[1];
  const std::string board_name = argc > 2 ? argv[2] : "intrinsics_board";
  sim::VirtualRig rig(sim::loadScene("calibration"), 1);
  int bi = -1;
  for (size_t i = 0; i < rig.scene().boards.size(); ++i) {
    if (rig.scene().boards[i].name == board_name) bi = int(i);
    rig.setBoardPose(int(i), -1);
  }
  const sim::Board& b = rig.scene().boards[size_t(bi)];
  const bool rear = board_name == "rear_board";
  const PinholeCamera cam = rear ? rig.truth().rear.color : rig.truth().front.color;
  const Eigen::Isometry3d color_from_world = rear ? Eigen::Isometry3d(rig.truth().rear.color_from_depth * rig.truth().world_from_rear.inverse()) : Eigen::Isometry3d(rig.truth().front.color_from_depth * rig.trueWorldFromFront().inverse());
  std::filesystem::create_directories(dir);
  std::vector<cv::Mat> imgs;
  for (size_t k = 0; k < b.poses.size(); ++k) {
    const std::string path = dir + "/" + std::to_string(k) + ".png";
    cv::Mat g = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (g.empty()) {
      rig.setBoardPose(bi, int(k));
      auto f = rear ? rig.rear().grab() : rig.front().grab();
      cv::cvtColor(f->color, g, cv::COLOR_BGR2GRAY);
      cv::imwrite(path, g);
    }
    imgs.push_back(g);
  }
  BoardSpec spec; spec.cols = b.cols; spec.rows = b.rows; spec.square = b.square;
  for (int mode : {0, 2, 4, 5, 6}) {  // 0 SB; 1 SB+subpix fixed 5; 2 SB+subpix adaptive 0.25; 3 adaptive 0.15; 4 blur 0.7 + 0.25; 5 blur 1.0; 6 blur 1.5
    std::vector<BoardView> views;
    double ss = 0; size_t n = 0; Eigen::Vector2d mean(0, 0);
    for (size_t k = 0; k < imgs.size(); ++k) {
      std::vector<cv::Point2f> c;
      if (!cv::findChessboardCornersSB(imgs[k], cv::Size(b.cols, b.rows), c, cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY)) { std::printf("not found %zu\n", k); continue; }
      double nearest = 1e30;
      for (size_t i = 0; i < c.size(); ++i) for (size_t j = i + 1; j < c.size(); ++j) nearest = std::min(nearest, double(cv::norm(c[i] - c[j])));
      int half = mode == 1 ? 5 : std::clamp(int((mode == 3 ? 0.15 : 0.25) * nearest), 2, 10);
      cv::Mat src = imgs[k];
      if (mode >= 4) cv::GaussianBlur(imgs[k], src, cv::Size(0, 0), mode == 4 ? 0.7 : mode == 5 ? 1.0 : 1.5);
      if (mode > 0) cv::cornerSubPix(src, c, cv::Size(half, half), cv::Size(-1, -1), cv::TermCriteria(3, 100, 1e-4));
      // order: compare to truth; reverse if closer reversed
      std::vector<Eigen::Vector2d> t;
      for (const auto& p : b.cornerPoints()) t.push_back(cam.project(color_from_world * b.poses[k] * p));
      double fwd = 0, rev = 0;
      for (size_t i = 0; i < c.size(); ++i) { fwd += (t[i] - Eigen::Vector2d(c[i].x, c[i].y)).norm(); rev += (t[c.size() - 1 - i] - Eigen::Vector2d(c[i].x, c[i].y)).norm(); }
      if (rev < fwd) std::reverse(c.begin(), c.end());
      BoardView v; v.name = std::to_string(k); v.image_points = c;
      for (const auto& p : b.cornerPoints()) v.object_points.emplace_back(float(p.x()), float(p.y()), 0.f);
      for (size_t i = 0; i < c.size(); ++i) { Eigen::Vector2d e = Eigen::Vector2d(c[i].x, c[i].y) - t[i]; ss += e.squaredNorm(); mean += e; ++n; }
      views.push_back(v);
      if (k == 0 && mode == 2) std::printf("  view0 half %d nearest %.1f\n", half, nearest);
    }
    IntrinsicsOptions io; io.min_orientation_spread_deg = 0;
    IntrinsicsResult r = calibrateIntrinsics(views, cam.size(), io);
    std::printf("mode %d: corners vs truth rms %.4f mean (%.4f %.4f); fx %+.4f%% fy %+.4f%% cx %+.3f cy %+.3f k1 %+.5f rms %.4f\n", mode, std::sqrt(ss / n), mean.x() / n, mean.y() / n, 100 * (r.camera.fx / cam.fx - 1), 100 * (r.camera.fy / cam.fy - 1), r.camera.cx - cam.cx, r.camera.cy - cam.cy, r.camera.dist[0] - cam.dist[0], r.rms);
  }
}
