#pragma once
// Where the operator put the pipe layout (issue: the operator console, "architecture pipe
// placement"): a similarity transform applied to the layout's world scene, moved with the 3D
// view's box widget, snapped to a wall or the floor found in the live cloud, saved and loaded.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "content/content_scene.hpp"

namespace air::console {

/// p_world = translation + rotation * (scale * (p_layout - pivot)) + pivot: the layout turns and
/// scales about its own centre (`pivot`, world metres, the centre of the unmoved layout's box).
struct LayoutPlacement {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< metres
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  double scale = 1.0;  ///< 1 = the layout's real size
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();

  /// The world pose of the layout's pivot frame (what the box widget shows), scale excluded.
  Eigen::Isometry3d worldFromLayoutCentre() const;
  /// p_world for a point of the unmoved layout.
  Eigen::Vector3d apply(const Eigen::Vector3d& p_layout) const;
  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

/// The placement followed by a similarity `world_motion` (rotation, uniform scale, translation:
/// what the box widget's drag gives): apply(result, p) = world_motion * apply(placement, p).
/// A non-uniform part of the motion is dropped (the scale is the cube root of its determinant).
LayoutPlacement composed(const Eigen::Matrix4d& world_motion, const LayoutPlacement& placement);

/// The centre of a scene's bounding box (world metres); zero for an empty scene.
Eigen::Vector3d sceneCentre(const ContentScene& scene);
/// The scene moved by the placement (positions and normals).
ContentScene placeScene(const ContentScene& scene, const LayoutPlacement& placement);

/// Writes the placement as YAML (atomically). Throws FileError naming the file.
void saveLayoutPlacement(const LayoutPlacement& placement, const std::string& path);
/// Reads one. Throws FileError naming the file and the field.
LayoutPlacement loadLayoutPlacement(const std::string& path);

enum class PlaneKind { Wall, Floor };
const char* toString(PlaneKind kind);

struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit, towards the side the rig sees
  double offset = 0.0;                               ///< normal . p + offset = 0 on the plane
  int inliers = 0;
  int points = 0;
};

/// The largest plane of `kind` in a world cloud, by PCL's RANSAC (SACSegmentation, a plane
/// model, 1.5 cm threshold): for a wall the normal lies within 20 deg of horizontal, for the
/// floor within 20 deg of `world_up`. `viewpoint` orients the normal towards it. Throws
/// InvalidInput saying why when no such plane has at least 5 % of the points.
PlaneFit findPlane(const std::vector<Eigen::Vector3f>& cloud, PlaneKind kind,
                   const Eigen::Vector3d& world_up, const Eigen::Vector3d& viewpoint);

/// The placement moved so that the layout lies on the plane: turned by the least rotation that
/// brings the layout axis nearest the plane's normal onto it, then pushed along the normal until
/// its furthest point from the viewer touches the plane, `standoff` metres in front of it.
LayoutPlacement snapToPlane(const ContentScene& layout, LayoutPlacement placement,
                            const PlaneFit& plane, double standoff = 0.0);

}  // namespace air::console
