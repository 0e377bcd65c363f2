// SCRATCH (to be removed): why the pan axis point misses 1 mm.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/calib3d.hpp>

#include "calibration/calibration_steps.hpp"
#include "calibration/motor_axis_calibration.hpp"
#include "calibration/rig_comparison.hpp"
#include "geometry/pose.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"

using namespace air;

struct Cap {
  AxisSample s;
  std::vector<cv::Point2f> truth;
  int kind;
};

static double lineMm(const MotorAxis& a, const MotorAxis& b) {
  const Eigen::Vector3d pa = a.point - a.direction * a.direction.dot(a.point);
  const Eigen::Vector3d pb = b.point - b.direction * b.direction.dot(b.point);
  return 1000.0 * (pa - pb).norm();
}
static Eigen::Vector3d lineVec(const MotorAxis& a, const MotorAxis& b) {
  const Eigen::Vector3d pa = a.point - a.direction * a.direction.dot(a.point);
  const Eigen::Vector3d pb = b.point - b.direction * b.direction.dot(b.point);
  return 1000.0 * (pa - pb);
}
static double angDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

static void report(const char* what, const MotorCalibrationResult& r, const PanTiltKinematics& t) {
  const auto& k = r.full.kinematics;
  const Eigen::Vector3d pv = lineVec(k.pan, t.pan), tv = lineVec(k.tilt, t.tilt);
  std::printf(
      "%-28s rms %.4f | pan dir %.4f pt %.3f (%.3f %.3f %.3f) gain %.4f%% | tilt dir %.4f pt "
      "%.3f (%.3f %.3f %.3f) gain %.4f%%\n",
      what, r.full.rms_px, angDeg(k.pan.direction, t.pan.direction), lineMm(k.pan, t.pan), pv.x(),
      pv.y(), pv.z(), 100 * std::abs(k.pan.gain / t.pan.gain - 1),
      angDeg(k.tilt.direction, t.tilt.direction), lineMm(k.tilt, t.tilt), tv.x(), tv.y(), tv.z(),
      100 * std::abs(k.tilt.gain / t.tilt.gain - 1));
}

int main(int argc, char** argv) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  const double pan_span = argc > 1 ? std::atof(argv[1]) : 60;
  const double tilt_span = argc > 2 ? std::atof(argv[2]) : 40;
  const int steps = argc > 3 ? std::atoi(argv[3]) : 13;
  const double dist = argc > 4 ? std::atof(argv[4]) : 2.0;
  const double square = argc > 5 ? std::atof(argv[5]) : 0.055;
  const unsigned seed = argc > 6 ? static_cast<unsigned>(std::atoi(argv[6])) : 1;
  const int cols = argc > 7 ? std::atoi(argv[7]) : 9;
  const int rows = argc > 8 ? std::atoi(argv[8]) : 6;
  const std::string scene_name = argc > 9 ? argv[9] : "calibration";
  const double margin = argc > 10 ? std::atof(argv[10]) : -1;

  sim::SceneDescription scene = sim::loadScene(scene_name);
  int axis = -1;
  for (size_t i = 0; i < scene.boards.size(); ++i)
    if (scene.boards[i].name == "axis_board") axis = static_cast<int>(i);
  sim::Board& b = scene.boards[static_cast<size_t>(axis)];
  b.square = square;
  b.cols = cols;
  b.rows = rows;
  if (margin >= 0) b.margin = margin;
  {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(0, 0, dist) - Eigen::Vector3d(0.5 * (b.cols - 1) * square,
                                                                       0.5 * (b.rows - 1) * square, 0);
    b.poses = {pose};
  }
  sim::VirtualRig rig(scene, seed);
  for (size_t i = 0; i < rig.scene().boards.size(); ++i) rig.setBoardPose(static_cast<int>(i), -1);
  rig.setBoardPose(axis, 0);
  const RigCalibration& truth = rig.truth();
  const PanTiltKinematics tg = toCommandedZeroGauge(truth.motors);
  BoardSpec spec;
  spec.cols = b.cols;
  spec.rows = b.rows;
  spec.square = b.square;

  std::vector<std::pair<int, PanTilt>> plan;
  auto grid = [](double deg) { return degToRad(std::round(deg * 2.0) / 2.0); };
  for (int i = 0; i < steps; ++i) {
    const double f = double(i) / (steps - 1) - 0.5;
    plan.push_back({0, {grid(f * pan_span), 0.0}});
  }
  for (int i = 0; i < steps; ++i) {
    const double f = double(i) / (steps - 1) - 0.5;
    plan.push_back({1, {0.0, grid(f * tilt_span)}});
  }
  for (double f : {1.0 / 3.0, 2.0 / 3.0})
    for (double sp : {-1.0, 1.0})
      for (double st : {-1.0, 1.0})
        plan.push_back({2, {grid(sp * f * pan_span / 2), grid(st * f * tilt_span / 2)}});

  std::vector<Cap> caps;
  double bias_ss = 0;
  size_t bias_n = 0;
  Eigen::Vector2d bias_mean(0, 0);
  const PinholeCamera& cam = truth.front.color;
  for (const auto& [kind, pose] : plan) {
    rig.motors().command(pose.pan, pose.tilt);
    for (int i = 0; i < 400 && rig.motors().read().moving; ++i) rig.advance(0.02);
    std::optional<RgbdFrame> f;
    if (const char* off = std::getenv("OFFLINE")) {
      f = RgbdFrame();
      f->color = cv::imread(std::string(off) + "/" + std::to_string(caps.size()) + ".png");
    } else {
      f = rig.front().grab();
    }
    BoardDetection d;
    if (std::getenv("SBONLY")) {
      cv::Mat g;
      cv::cvtColor(f->color, g, cv::COLOR_BGR2GRAY);
      d.found = cv::findChessboardCornersSB(g, cv::Size(spec.cols, spec.rows), d.corners,
                                            cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
      if (d.found) {
        const Eigen::Isometry3d cfb = truth.front.color_from_depth * rig.trueWorldFromFront().inverse() * rig.scene().boards[static_cast<size_t>(axis)].poses[0];
        const auto o = spec.objectPoints();
        const Eigen::Vector2d t0 = cam.project(cfb * Eigen::Vector3d(o[0].x, o[0].y, o[0].z));
        if ((t0 - Eigen::Vector2d(d.corners.back().x, d.corners.back().y)).norm() < (t0 - Eigen::Vector2d(d.corners.front().x, d.corners.front().y)).norm())
          std::reverse(d.corners.begin(), d.corners.end());
        if (const char* bl = std::getenv("BLUR")) {
          cv::Mat src = g;
          if (std::atof(bl) > 0) cv::GaussianBlur(g, src, cv::Size(0, 0), std::atof(bl));
          double nearest = 1e30;
          for (size_t i = 0; i < d.corners.size(); ++i) for (size_t j = i + 1; j < d.corners.size(); ++j) nearest = std::min(nearest, double(cv::norm(d.corners[i] - d.corners[j])));
          const int half = std::clamp(int(0.25 * nearest), 2, 10);
          cv::cornerSubPix(src, d.corners, cv::Size(half, half), cv::Size(-1, -1), cv::TermCriteria(3, 100, 1e-4));
        }
      }
    } else {
      d = detectBoard(f->color, spec);
    }
    if (const char* w = std::getenv("REFINE")) {
      cv::Mat g;
      cv::cvtColor(f->color, g, cv::COLOR_BGR2GRAY);
      const int ws = std::atoi(w);
      cv::cornerSubPix(g, d.corners, cv::Size(ws, ws), cv::Size(-1, -1), cv::TermCriteria(3, 100, 1e-4));
    }
    if (!d.found) {
      std::printf("not found at %.1f %.1f\n", radToDeg(pose.pan), radToDeg(pose.tilt));
      continue;
    }
    Cap c;
    c.kind = kind;
    c.s.commanded = pose;
    c.s.label = std::to_string(radToDeg(pose.pan)) + "," + std::to_string(radToDeg(pose.tilt));
    c.s.image_points = d.corners;
    c.s.object_points = spec.objectPoints();
    const Eigen::Isometry3d color_from_board = truth.front.color_from_depth *
                                               rig.trueWorldFromFront().inverse() *
                                               rig.scene().boards[static_cast<size_t>(axis)].poses[0];
    Eigen::Vector2d vm(0, 0);
    for (size_t j = 0; j < c.s.object_points.size(); ++j) {
      const cv::Point3f& o = c.s.object_points[j];
      const Eigen::Vector2d uv = cam.project(color_from_board * Eigen::Vector3d(o.x, o.y, o.z));
      c.truth.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
      const Eigen::Vector2d e(double(d.corners[j].x) - uv.x(), double(d.corners[j].y) - uv.y());
      bias_ss += e.squaredNorm();
      vm += e;
      ++bias_n;
    }
    vm /= double(c.s.object_points.size());
    bias_mean += vm;
    std::printf("  %-24s mean err (%.4f %.4f)\n", c.s.label.c_str(), vm.x(), vm.y());
    if (const char* dump = std::getenv("DUMP")) {
      std::ofstream out(dump, std::ios::app);
      for (size_t j = 0; j < c.truth.size(); ++j)
        out << kind << " " << radToDeg(pose.pan) << " " << radToDeg(pose.tilt) << " " << j << " "
            << d.corners[j].x << " " << d.corners[j].y << " " << c.truth[j].x << " "
            << c.truth[j].y << "\n";
    }
    if (const char* imgdir = std::getenv("IMGDIR")) {
      cv::imwrite(std::string(imgdir) + "/" + std::to_string(caps.size()) + ".png", f->color);
    }
    caps.push_back(c);
  }
  std::printf("detector vs truth: rms %.4f px, mean of view means (%.4f %.4f)\n",
              std::sqrt(bias_ss / bias_n), bias_mean.x() / caps.size(),
              bias_mean.y() / caps.size());
  auto build = [&](int mode, double sigma, unsigned s) {
    std::mt19937 rng(s);
    std::normal_distribution<double> n(0.0, sigma);
    MotorCalibrationInput in;
    in.camera = cam;
    in.color_from_front = truth.front.color_from_depth;
    in.order = truth.motors.order;
    for (const Cap& c : caps) {
      AxisSample a = c.s;
      if (mode == 1)
        for (size_t j = 0; j < a.image_points.size(); ++j)
          a.image_points[j] = c.truth[j] + cv::Point2f(float(n(rng)), float(n(rng)));
      (c.kind == 0 ? in.pan_sweep : c.kind == 1 ? in.tilt_sweep : in.extra).push_back(a);
    }
    return in;
  };
  report("detected, true intrinsics", calibrateMotorAxes(build(0, 0, 0)), tg);
  report("truth, no noise", calibrateMotorAxes(build(1, 0, 0)), tg);
  const double sigma = std::sqrt(bias_ss / bias_n / 2);
  for (unsigned s = 1; s <= 4; ++s) {
    char w[64];
    std::snprintf(w, sizeof(w), "truth + %.3f px noise #%u", sigma, s);
    report(w, calibrateMotorAxes(build(1, sigma, s)), tg);
  }
  return 0;
}
