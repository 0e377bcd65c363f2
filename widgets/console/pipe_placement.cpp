#include "console/pipe_placement.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <limits>

#include "console/console_settings.hpp"
#include "console/yaml_file.hpp"
#include "geometry/errors.hpp"

namespace air::console {

Eigen::Isometry3d LayoutPlacement::worldFromLayoutCentre() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation.normalized().toRotationMatrix();
  t.translation() = pivot + translation;
  return t;
}

Eigen::Vector3d LayoutPlacement::apply(const Eigen::Vector3d& p) const {
  return translation + rotation.normalized() * (scale * (p - pivot)) + pivot;
}

std::string LayoutPlacement::invalidReason() const {
  if (!(scale > 0.01 && scale < 100.0)) return "scale: must lie in (0.01, 100)";
  if (!translation.allFinite()) return "translation: must be finite";
  if (!pivot.allFinite()) return "pivot: must be finite";
  if (!(std::abs(rotation.norm() - 1.0) < 1e-3)) return "rotation: must be a unit quaternion";
  return {};
}

LayoutPlacement composed(const Eigen::Matrix4d& m, const LayoutPlacement& p) {
  const Eigen::Matrix3d l = m.topLeftCorner<3, 3>();
  const double det = l.determinant();
  const double s = std::cbrt(std::abs(det));
  LayoutPlacement out = p;
  if (!(s > 1e-9)) return out;
  // The nearest rotation to l / s (polar decomposition through the SVD).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(l / s, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) r = -r;
  out.scale = p.scale * s;
  out.rotation = Eigen::Quaterniond(r * p.rotation.normalized().toRotationMatrix()).normalized();
  // The pivot's image: world_motion applied to where the placement puts it.
  const Eigen::Vector3d pivot_world = (s * r) * (p.pivot + p.translation) + m.block<3, 1>(0, 3);
  out.translation = pivot_world - p.pivot;
  return out;
}

Eigen::Vector3d sceneCentre(const ContentScene& scene) {
  Eigen::AlignedBox3f box;
  for (const ContentMesh& m : scene.meshes)
    for (const Eigen::Vector3f& p : m.positions) box.extend(p);
  if (box.isEmpty()) return Eigen::Vector3d::Zero();
  return box.center().cast<double>();
}

ContentScene placeScene(const ContentScene& scene, const LayoutPlacement& placement) {
  ContentScene out = scene;
  const Eigen::Matrix3f r = placement.rotation.normalized().toRotationMatrix().cast<float>();
  for (ContentMesh& m : out.meshes) {
    for (Eigen::Vector3f& p : m.positions) p = placement.apply(p.cast<double>()).cast<float>();
    for (Eigen::Vector3f& n : m.normals) n = r * n;
  }
  return out;
}

void saveLayoutPlacement(const LayoutPlacement& p, const std::string& path) {
  YAML::Emitter e;
  e << YAML::Comment("AIR pipe layout placement: p_world = t + R (s (p - pivot)) + pivot");
  e << YAML::BeginMap;
  e << YAML::Key << "translation_m" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << p.translation.x() << p.translation.y() << p.translation.z() << YAML::EndSeq;
  const Eigen::Quaterniond q = p.rotation.normalized();
  e << YAML::Key << "rotation_wxyz" << YAML::Value << YAML::Flow << YAML::BeginSeq << q.w() << q.x()
    << q.y() << q.z() << YAML::EndSeq;
  e << YAML::Key << "scale" << YAML::Value << p.scale;
  e << YAML::Key << "pivot_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.pivot.x()
    << p.pivot.y() << p.pivot.z() << YAML::EndSeq;
  e << YAML::EndMap;
  writeTextAtomically(path, std::string(e.c_str()) + "\n");
}

namespace {

template <int N>
Eigen::Matrix<double, N, 1> readVector(const YAML::Node& root, const std::string& path,
                                       const char* key) {
  const YAML::Node n = root[key];
  if (!n) throw FileError(path, key, "missing");
  if (!n.IsSequence() || n.size() != N)
    throw FileError(path, key, "must be a list of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  try {
    for (int i = 0; i < N; ++i) v(i) = n[static_cast<size_t>(i)].as<double>();
  } catch (const YAML::Exception&) {
    throw FileError(path, key, "must be a list of " + std::to_string(N) + " numbers");
  }
  return v;
}

}  // namespace

LayoutPlacement loadLayoutPlacement(const std::string& path) {
  const YAML::Node root = loadYamlFile(path);
  if (!root.IsMap()) throw FileError(path, "", "must be a map");
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "translation_m" && k != "rotation_wxyz" && k != "scale" && k != "pivot_m")
      throw FileError(path, k, "unknown key (translation_m, rotation_wxyz, scale, pivot_m)");
  }
  LayoutPlacement p;
  p.translation = readVector<3>(root, path, "translation_m");
  const Eigen::Vector4d q = readVector<4>(root, path, "rotation_wxyz");
  if (!(q.norm() > 1e-6)) throw FileError(path, "rotation_wxyz", "must not be zero");
  p.rotation = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized();
  p.pivot = readVector<3>(root, path, "pivot_m");
  if (!root["scale"]) throw FileError(path, "scale", "missing");
  try {
    p.scale = root["scale"].as<double>();
  } catch (const YAML::Exception&) {
    throw FileError(path, "scale", "must be a number");
  }
  if (const std::string why = p.invalidReason(); !why.empty())
    throw FileError(path, why.substr(0, why.find(':')), why.substr(why.find(':') + 2));
  return p;
}

const char* toString(PlaneKind kind) {
  return kind == PlaneKind::Wall ? "wall" : "floor";
}

PlaneFit findPlane(const std::vector<Eigen::Vector3f>& cloud, PlaneKind kind,
                   const Eigen::Vector3d& world_up, const Eigen::Vector3d& viewpoint) {
  // Every 4th point is plenty for a room-sized plane and keeps RANSAC within milliseconds.
  auto pts = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (size_t i = 0; i < cloud.size(); i += 4) {
    const Eigen::Vector3f& p = cloud[i];
    if (p.allFinite()) pts->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  if (pts->size() < 100)
    throw InvalidInput("snap to " + std::string(toString(kind)) +
                       ": the live cloud has too few points (" + std::to_string(pts->size()) + ")");
  const Eigen::Vector3f up = world_up.normalized().cast<float>();
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.015);
  seg.setMaxIterations(500);
  const double max_angle = 20.0 * M_PI / 180.0;
  if (kind == PlaneKind::Floor) {
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setAxis(up);
  } else {
    seg.setModelType(pcl::SACMODEL_PARALLEL_PLANE);
    seg.setAxis(up);
  }
  seg.setEpsAngle(max_angle);
  seg.setInputCloud(pts);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeff;
  seg.segment(inliers, coeff);
  const int needed = static_cast<int>(0.05 * static_cast<double>(pts->size()));
  if (coeff.values.size() != 4 || static_cast<int>(inliers.indices.size()) < needed)
    throw InvalidInput("snap to " + std::string(toString(kind)) + ": no " + toString(kind) +
                       " plane found in the live cloud (best had " +
                       std::to_string(inliers.indices.size()) + " of " +
                       std::to_string(pts->size()) + " points; 5 % needed)");
  PlaneFit f;
  Eigen::Vector3d n(static_cast<double>(coeff.values[0]), static_cast<double>(coeff.values[1]),
                    static_cast<double>(coeff.values[2]));
  const double len = n.norm();
  n /= len;
  double d = static_cast<double>(coeff.values[3]) / len;
  if (n.dot(viewpoint) + d < 0.0) {
    n = -n;
    d = -d;
  }
  f.normal = n;
  f.offset = d;
  f.inliers = static_cast<int>(inliers.indices.size());
  f.points = static_cast<int>(pts->size());
  return f;
}

LayoutPlacement snapToPlane(const ContentScene& layout, LayoutPlacement p, const PlaneFit& plane,
                            double standoff) {
  // The placed layout's axis (of the placement's frame) nearest the normal goes onto it.
  const Eigen::Matrix3d r = p.rotation.normalized().toRotationMatrix();
  int best = 0;
  double best_dot = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double dot = std::abs(r.col(i).dot(plane.normal));
    if (dot > best_dot) {
      best_dot = dot;
      best = i;
    }
  }
  const Eigen::Vector3d axis = r.col(best) * (r.col(best).dot(plane.normal) < 0 ? -1.0 : 1.0);
  p.rotation = (Eigen::Quaterniond::FromTwoVectors(axis, plane.normal) * p.rotation).normalized();
  // Push along the normal: the point furthest behind (smallest signed distance) touches it.
  double lowest = std::numeric_limits<double>::infinity();
  for (const ContentMesh& m : layout.meshes)
    for (const Eigen::Vector3f& q : m.positions)
      lowest = std::min(lowest, plane.normal.dot(p.apply(q.cast<double>())) + plane.offset);
  if (std::isfinite(lowest)) p.translation += (standoff - lowest) * plane.normal;
  return p;
}

}  // namespace air::console
