#pragma once
// Scenes built in code for the sensor tests: a true rig with Kinect-like cameras and a
// lens-shifted projector, walls and boxes at known places.
#include <Eigen/Geometry>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "../common/kinect_cameras.hpp"
#include "geometry/pose.hpp"
#include "sim/scene.hpp"

namespace air::sim::test {

/// Kinect v2 depth camera with its typical factory distortion.
inline PinholeCamera kinectV2Depth() {
  return air::test::kinectV2DepthCamera();
}

inline PinholeCamera kinectV2Color() {
  PinholeCamera c;
  c.width = 1920;
  c.height = 1080;
  c.fx = c.fy = 1060.0;
  c.cx = 959.5;
  c.cy = 539.5;
  c.dist = {0.03, -0.05, 0.0005, -0.0003, 0.01};
  return c;
}

inline PinholeCamera kinect360Depth() {
  PinholeCamera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 580.0;
  c.cx = 319.5;
  c.cy = 239.5;
  return c;
}

/// 1280x800, throw ratio 1.5, principal point near the bottom edge (sensors.md, "Projectors").
inline PinholeCamera testProjector() {
  PinholeCamera c;
  c.width = 1280;
  c.height = 800;
  c.fx = c.fy = 1920.0;
  c.cx = 639.5;
  c.cy = 760.0;
  c.dist = {0.02, -0.01, 0.0, 0.0};
  return c;
}

inline RigCalibration testTruth(DepthModel front = DepthModel::KinectV2) {
  RigCalibration t;
  t.front.depth = front == DepthModel::Kinect360 ? kinect360Depth() : kinectV2Depth();
  t.front.color = kinectV2Color();
  t.front.color_from_depth = Eigen::Isometry3d::Identity();
  t.front.color_from_depth.translation() = Eigen::Vector3d(0.052, 0.001, -0.002);
  t.rear.depth = kinect360Depth();
  t.rear.color = kinect360Depth();
  t.rear.color_from_depth.translation() = Eigen::Vector3d(0.025, 0.0, 0.0);
  t.projector = testProjector();
  // 12 cm above the camera, pitched down so the lens-shifted image is centred on the camera's
  // view (its centre row looks 10.6 degrees up in the projector's own frame).
  t.front_from_projector = Eigen::Isometry3d::Identity();
  t.front_from_projector.linear() =
      Eigen::AngleAxisd(degToRad(-10.6), Eigen::Vector3d::UnitX()).toRotationMatrix();
  t.front_from_projector.translation() = Eigen::Vector3d(0.01, -0.12, 0.02);
  t.world_from_rear = Eigen::Isometry3d::Identity();
  t.world_from_rear.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.world_from_rear.translation() = Eigen::Vector3d(0.0, 0.1, -0.2);
  t.source = "sensor tests";
  return t;
}

inline SceneDescription baseScene(const std::string& name,
                                  DepthModel front = DepthModel::KinectV2) {
  SceneDescription s;
  s.name = name;
  s.ambient = 0.3;
  s.color_noise = 2.0;
  Material matte;
  matte.name = "matte";
  matte.albedo = Eigen::Vector3f(0.8f, 0.8f, 0.8f);
  s.materials.push_back(matte);
  Material grey;
  grey.name = "grey";
  grey.albedo = Eigen::Vector3f(0.5f, 0.5f, 0.5f);
  s.materials.push_back(grey);
  s.truth = testTruth(front);
  s.front_sensor.model = front;
  s.projector.blur_px = 1.0;
  return s;
}

/// A wall `distance` metres ahead along z, turned by `yaw` about the vertical through its centre
/// (yaw = incidence angle for the ray along the optical axis), facing the camera.
inline Shape wall(double distance, double yaw = 0.0, double size = 20.0,
                  const std::string& material = "matte") {
  Shape w;
  w.kind = Shape::Kind::Plane;
  w.name = "wall";
  w.material = material;
  w.size = Eigen::Vector3d(size, size, 0.0);
  w.world_from_object = Eigen::Isometry3d::Identity();
  w.world_from_object.translation() = Eigen::Vector3d(0.0, 0.0, distance);
  w.world_from_object.linear() =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return w;
}

inline Shape box(const Eigen::Vector3d& centre, const Eigen::Vector3d& extents,
                 const std::string& material = "grey") {
  Shape b;
  b.kind = Shape::Kind::Box;
  b.name = "box";
  b.material = material;
  b.size = extents;
  b.world_from_object = Eigen::Isometry3d::Identity();
  b.world_from_object.translation() = centre;
  return b;
}

/// Writes `text` to `path` (a scene file a test then loads); throws when it cannot.
inline void writeTextFile(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  std::fputs(text.c_str(), f);
  std::fclose(f);
}

/// The scene file `source` loaded with `imperfections: {KEYS}` added (`keys` e.g.
/// "lens_mismatch: true"). The copy lies beside the original (its meshes and images are relative
/// to it), named `source` + ".imperfections_test" so that a test listing the shipped scenes
/// meanwhile does not see it, and is removed again. Throws when the file already has an
/// `imperfections:` key (none ships one today) or cannot be read.
inline SceneDescription loadWithImperfections(const std::string& source, const std::string& keys) {
  std::FILE* in = std::fopen(source.c_str(), "r");
  if (in == nullptr) throw std::runtime_error("cannot read " + source);
  std::string text;
  char buffer[4096];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, in)) > 0;)
    text.append(buffer, got);
  std::fclose(in);
  if (text.find("\nimperfections:") != std::string::npos)
    throw std::runtime_error(source + " has its own imperfections: key");
  const std::string copy = source + ".imperfections_test";
  writeTextFile(copy, text + "\nimperfections: {" + keys + "}\n");
  try {
    SceneDescription scene = loadScene(copy);
    std::remove(copy.c_str());
    return scene;
  } catch (...) {
    std::remove(copy.c_str());
    throw;
  }
}

}  // namespace air::sim::test
