#pragma once
// Render-free probes of ContentMeshes for the tests: ray casting with barycentric interpolation,
// bounds, areas. A second, brute-force implementation next to the renderers' rasterisation.
#include <unistd.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "content/content_scene.hpp"

namespace air::test {

struct RayHit {
  double distance = 0.0;
  int triangle = -1;
  Eigen::Vector3d barycentric;  ///< weights of the triangle's vertices 0, 1, 2
};

/// Moeller-Trumbore in double precision: the hit of origin + s * dir (s > 0) with triangle t.
inline std::optional<RayHit> intersect(const ContentMesh& mesh, std::size_t t,
                                       const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  const Eigen::Vector3d a = mesh.positions[static_cast<std::size_t>(tri[0])].cast<double>();
  const Eigen::Vector3d b = mesh.positions[static_cast<std::size_t>(tri[1])].cast<double>();
  const Eigen::Vector3d c = mesh.positions[static_cast<std::size_t>(tri[2])].cast<double>();
  const Eigen::Vector3d e1 = b - a, e2 = c - a, p = dir.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-15) return std::nullopt;
  const Eigen::Vector3d s = origin - a;
  const double u = s.dot(p) / det;
  if (u < -1e-9 || u > 1.0 + 1e-9) return std::nullopt;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = dir.dot(q) / det;
  if (v < -1e-9 || u + v > 1.0 + 1e-9) return std::nullopt;
  const double dist = e2.dot(q) / det;
  if (dist <= 0.0) return std::nullopt;
  return RayHit{dist, static_cast<int>(t), Eigen::Vector3d(1.0 - u - v, u, v)};
}

/// The nearest triangle along origin + s * dir (s > 0).
inline std::optional<RayHit> castRay(const ContentMesh& mesh, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& dir) {
  std::optional<RayHit> best;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto hit = intersect(mesh, t, origin, dir);
    if (hit && (!best || hit->distance < best->distance)) best = hit;
  }
  return best;
}

/// How many triangles the ray crosses.
inline int countHits(const ContentMesh& mesh, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& dir) {
  int n = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    n += intersect(mesh, t, origin, dir) ? 1 : 0;
  return n;
}

template <typename T>
T interpolate(const std::vector<T>& values, const Eigen::Vector3i& tri, const Eigen::Vector3d& w) {
  return static_cast<float>(w[0]) * values[static_cast<std::size_t>(tri[0])] +
         static_cast<float>(w[1]) * values[static_cast<std::size_t>(tri[1])] +
         static_cast<float>(w[2]) * values[static_cast<std::size_t>(tri[2])];
}

inline Eigen::Vector3d vertex(const ContentMesh& m, int i) {
  return m.positions[static_cast<std::size_t>(i)].cast<double>();
}

/// (p1 - p0) x (p2 - p0), not normalised.
inline Eigen::Vector3d faceNormal(const ContentMesh& m, const Eigen::Vector3i& t) {
  return (vertex(m, t[1]) - vertex(m, t[0])).cross(vertex(m, t[2]) - vertex(m, t[0]));
}

inline Eigen::AlignedBox3d bounds(const ContentMesh& m) {
  Eigen::AlignedBox3d box;
  for (const auto& p : m.positions) box.extend(p.cast<double>());
  return box;
}

/// A scratch folder under the system's temp dir, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = std::filesystem::temp_directory_path() /
            ("air_test_content_" + tag + "_" + std::to_string(::getpid()) + "_" +
             std::to_string(counter()++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::filesystem::path path_;
};

}  // namespace air::test
