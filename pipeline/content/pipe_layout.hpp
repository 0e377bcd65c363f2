#pragma once
// The architectural layout of the pipe application (paper §3.3): pipes as swept tubes built from
// straight runs and bends, and mesh files placed in world, read from a small YAML file
// (resources/content/README.md documents its keys). Parsing only: no VTK here; io/content_files
// reads the mesh files and builds the ContentScene (makeLayoutScene).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace air {

struct PipeSegment {
  enum class Kind { Straight, Bend };
  Kind kind = Kind::Straight;
  double length_m = 0.0;       ///< Straight: length of the run
  double bend_radius_m = 0.0;  ///< Bend: radius of the centreline's arc (> the pipe's radius)
  double angle_rad = 0.0;      ///< Bend: the angle turned, in (0, 2 pi]
  /// Bend: which way it turns. By default a world direction the pipe turns towards (only its
  /// part perpendicular to the tangent counts); with `turn_is_axis`, a world axis the tangent
  /// turns about (right-handed; only its part perpendicular to the tangent counts).
  Eigen::Vector3d turn = Eigen::Vector3d::Zero();
  bool turn_is_axis = false;

  static PipeSegment straight(double length_m);
  static PipeSegment bendToward(double bend_radius_m, double angle_rad,
                                const Eigen::Vector3d& toward);
  static PipeSegment bendAbout(double bend_radius_m, double angle_rad, const Eigen::Vector3d& axis);
};

struct PipeSpec {
  std::string name;
  double radius_m = 0.05;                                     ///< outer radius
  Eigen::Vector3f color = Eigen::Vector3f(0.6F, 0.6F, 0.6F);  ///< linear RGB
  Eigen::Vector3d start = Eigen::Vector3d::Zero();            ///< world, metres
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();       ///< world, unit
  std::vector<PipeSegment> segments;
  bool caps = true;  ///< close both ends with discs

  /// Empty when the pipe can be swept; otherwise "field: reason" (e.g. "segments[2].turn: ...").
  std::string invalidReason() const;
  /// Sum of the segments' centreline lengths, metres.
  double length() const;
};

/// A mesh file in world: p_world = world_from_mesh * (scale * p_file).
struct MeshPlacement {
  std::string file;  ///< as resolved (relative names are relative to the layout file)
  Eigen::Isometry3d world_from_mesh = Eigen::Isometry3d::Identity();
  double scale = 1.0;                    ///< file units to metres
  std::optional<Eigen::Vector3f> color;  ///< linear RGB; none = the file's colours, else grey
};

struct PipeLayout {
  std::string name;
  std::string description;
  std::string file;  ///< where it was read from
  std::vector<PipeSpec> pipes;
  std::vector<MeshPlacement> meshes;
};

/// Reads and validates a layout. Throws FileError naming the file, the field (for example
/// "pipes[0].segments[3].bend.radius") and the line: missing file, YAML syntax, unknown keys,
/// wrong types or ranges, a bend tighter than the pipe, a turn along the pipe.
PipeLayout loadPipeLayout(const std::string& path);

}  // namespace air
