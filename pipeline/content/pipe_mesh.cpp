#include "content/pipe_mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace {

/// A unit vector perpendicular to `t`: the ring's starting side.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& t) {
  Eigen::Index axis = 0;
  t.cwiseAbs().minCoeff(&axis);  // the world axis least aligned with t
  return t.cross(Eigen::Vector3d::Unit(axis)).normalized();
}

}  // namespace

std::string PipeMeshOptions::invalidReason() const {
  if (sides < 3) return "sides: must be at least 3";
  if (!(max_bend_step_deg > 0.0) || !(max_bend_step_deg <= 45.0))
    return "max_bend_step_deg: must be in (0, 45]";
  return {};
}

std::vector<CentrelinePoint> pipeCentreline(const PipeSpec& pipe, const PipeMeshOptions& options) {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("pipe mesh options: " + why);
  if (const std::string why = pipe.invalidReason(); !why.empty())
    throw InvalidInput("pipe '" + pipe.name + "': " + why);
  const double max_step = degToRad(options.max_bend_step_deg);

  std::vector<CentrelinePoint> out;
  CentrelinePoint p;
  p.position = pipe.start;
  p.tangent = pipe.direction.normalized();
  p.side = perpendicular(p.tangent);
  out.push_back(p);
  for (std::size_t i = 0; i < pipe.segments.size(); ++i) {
    const PipeSegment& s = pipe.segments[i];
    const CentrelinePoint start = out.back();
    if (s.kind == PipeSegment::Kind::Straight) {
      CentrelinePoint q = start;
      q.position += s.length_m * start.tangent;
      q.arc_length += s.length_m;
      q.segment = static_cast<int>(i);
      out.push_back(q);
      continue;
    }
    // The bend: an arc tangent to the current direction, in the plane of the tangent and the
    // turn; rotating everything about the bend's axis keeps the ring frame untwisted.
    const Eigen::Vector3d& t = start.tangent;
    const Eigen::Vector3d turn_perp = s.turn - s.turn.dot(t) * t;
    const Eigen::Vector3d towards =
        s.turn_is_axis ? turn_perp.normalized().cross(t) : turn_perp.normalized();
    const Eigen::Vector3d axis = t.cross(towards).normalized();
    const Eigen::Vector3d centre = start.position + s.bend_radius_m * towards;
    const int steps = std::max(1, static_cast<int>(std::ceil(s.angle_rad / max_step - 1e-9)));
    for (int k = 1; k <= steps; ++k) {
      const double phi = s.angle_rad * k / steps;
      const Eigen::AngleAxisd rot(phi, axis);
      CentrelinePoint q;
      q.position = centre + rot * (start.position - centre);
      q.tangent = (rot * start.tangent).normalized();
      q.side = (rot * start.side).normalized();
      q.arc_length = start.arc_length + s.bend_radius_m * phi;
      q.segment = static_cast<int>(i);
      out.push_back(q);
    }
  }
  return out;
}

ContentMesh makePipeMesh(const PipeSpec& pipe, const PipeMeshOptions& options) {
  const std::vector<CentrelinePoint> line = pipeCentreline(pipe, options);
  const int n = options.sides;
  const double r = pipe.radius_m;
  ContentMesh mesh;
  const auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& normal) {
    mesh.positions.emplace_back(p.cast<float>());
    mesh.normals.emplace_back(normal.cast<float>());
    mesh.colors.push_back(pipe.color);
  };
  // Rings: angle theta from `side` towards tangent x side; (d theta) x (d arc) points outwards.
  for (const CentrelinePoint& c : line) {
    const Eigen::Vector3d binormal = c.tangent.cross(c.side);
    for (int k = 0; k < n; ++k) {
      const double theta = 2.0 * kPi * k / n;
      const Eigen::Vector3d out = std::cos(theta) * c.side + std::sin(theta) * binormal;
      add(c.position + r * out, out);
    }
  }
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const int r0 = static_cast<int>(i) * n, r1 = r0 + n;
    for (int k = 0; k < n; ++k) {
      const int k1 = (k + 1) % n;
      mesh.triangles.emplace_back(r0 + k, r0 + k1, r1 + k1);
      mesh.triangles.emplace_back(r0 + k, r1 + k1, r1 + k);
    }
  }
  if (pipe.caps) {
    for (const bool at_end : {false, true}) {
      const CentrelinePoint& c = at_end ? line.back() : line.front();
      const Eigen::Vector3d normal = at_end ? c.tangent : Eigen::Vector3d(-c.tangent);
      const int centre = static_cast<int>(mesh.positions.size());
      add(c.position, normal);
      const Eigen::Vector3d binormal = c.tangent.cross(c.side);
      for (int k = 0; k < n; ++k) {
        const double theta = 2.0 * kPi * k / n;
        add(c.position + r * (std::cos(theta) * c.side + std::sin(theta) * binormal), normal);
      }
      for (int k = 0; k < n; ++k) {
        const int a = centre + 1 + k, b = centre + 1 + (k + 1) % n;
        // side x binormal = tangent: (centre, a, b) faces along +tangent.
        if (at_end) {
          mesh.triangles.emplace_back(centre, a, b);
        } else {
          mesh.triangles.emplace_back(centre, b, a);
        }
      }
    }
  }
  return mesh;
}

}  // namespace air
