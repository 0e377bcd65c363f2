#include "projection_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/pose.hpp"

namespace air::test {

PinholeCamera testProjector(int width, int height, bool distorted) {
  PinholeCamera p;
  p.width = width;
  p.height = height;
  p.fx = 1.5 * width;
  p.fy = 1.5 * width;
  p.cx = 0.5 * width - 0.5 + 0.01 * width;
  p.cy = 0.95 * height;  // lens shift: the image lies above the optical axis
  if (distorted) p.dist = {0.09, -0.05, 0.0012, -0.0008, 0.02};
  return p;
}

Eigen::Isometry3d testWorldFromProjector() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotationFromEulerDegrees({6.0, -2.0, 0.5});
  t.translation() = Eigen::Vector3d(0.04, -0.08, 0.02);
  return t;
}

Eigen::Vector3d testEye() {
  return {0.35, -0.25, -1.3};
}

SurfaceMesh wallMesh(double z, double w, double h, int n) {
  SurfaceMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      m.vertices.emplace_back(static_cast<float>(-0.5 * w + w * i / n),
                              static_cast<float>(-0.5 * h + h * j / n), static_cast<float>(z));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.triangles.emplace_back(a, c, b);
      m.triangles.emplace_back(b, c, d);
    }
  m.filled.assign(m.vertices.size(), 0);
  return m;
}

void addBox(SurfaceMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (int k = 0; k < 8; ++k)
    mesh.vertices.emplace_back(static_cast<float>((k & 1) ? hi.x() : lo.x()),
                               static_cast<float>((k & 2) ? hi.y() : lo.y()),
                               static_cast<float>((k & 4) ? hi.z() : lo.z()));
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces) {
    mesh.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    mesh.triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
  }
  mesh.filled.resize(mesh.vertices.size(), 0);
}

std::optional<double> WallWithBox::intersect(const Eigen::Vector3d& o,
                                             const Eigen::Vector3d& d) const {
  double best = std::numeric_limits<double>::infinity();
  if (std::abs(d.z()) > 1e-12) {
    const double t = (wall_z - o.z()) / d.z();
    if (t > 0) best = t;
  }
  // Slab test for the box.
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  bool hit = true;
  for (int k = 0; k < 3 && hit; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      hit = o[k] >= box_lo[k] && o[k] <= box_hi[k];
      continue;
    }
    double a = (box_lo[k] - o[k]) / d[k], b = (box_hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    hit = t0 <= t1;
  }
  if (hit && t0 > 0.0) best = std::min(best, t0);
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

SurfaceMesh kinectGridMesh(const WallWithBox& scene, const Eigen::Isometry3d& world_from_front) {
  constexpr int kW = 512, kH = 424;
  PinholeCamera depth;
  depth.width = kW;
  depth.height = kH;
  depth.fx = 365.5;
  depth.fy = 365.5;
  depth.cx = 255.5;
  depth.cy = 211.5;
  SurfaceMesh m;
  m.vertices.resize(static_cast<std::size_t>(kW) * kH);
  std::vector<float> z(m.vertices.size(), 0.0f);
  const Eigen::Vector3d o = world_from_front.translation();
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d ray = depth.rayThrough({u, v});  // z = 1 in the camera
      const Eigen::Vector3d dir = world_from_front.linear() * ray;
      const auto t = scene.intersect(o, dir);
      const std::size_t i = static_cast<std::size_t>(v) * kW + u;
      if (!t) continue;
      z[i] = static_cast<float>(*t);
      m.vertices[i] = (o + *t * dir).cast<float>();
    }
  auto ok = [&](std::size_t a, std::size_t b) {
    return z[a] > 0 && z[b] > 0 && std::abs(z[a] - z[b]) < 0.05f;
  };
  for (int v = 0; v + 1 < kH; ++v)
    for (int u = 0; u + 1 < kW; ++u) {
      const int a = v * kW + u, b = a + 1, c = a + kW, d = c + 1;
      if (ok(a, b) && ok(a, c) && ok(b, c)) m.triangles.emplace_back(a, c, b);
      if (ok(b, c) && ok(b, d) && ok(c, d)) m.triangles.emplace_back(b, c, d);
    }
  m.filled.assign(m.vertices.size(), 0);
  return m;
}

cv::Mat chessboardTexture(int inner_cols, int inner_rows, int square, int margin) {
  const int cols = (inner_cols + 1) * square + 2 * margin;
  const int rows = (inner_rows + 1) * square + 2 * margin;
  cv::Mat t(rows, cols, CV_8UC3, cv::Scalar::all(255));
  for (int j = 0; j <= inner_rows; ++j)
    for (int i = 0; i <= inner_cols; ++i)
      if ((i + j) % 2 == 0)
        t(cv::Rect(margin + i * square, margin + j * square, square, square))
            .setTo(cv::Scalar::all(0));
  return t;
}

Eigen::Vector2d chessboardCorner(int i, int j, int square, int margin) {
  // Corner between squares i, i+1 and j, j+1: the pixel edge at margin + (i+1) square, which in
  // pixel-centre coordinates is that value - 0.5.
  return {margin + (i + 1) * square - 0.5, margin + (j + 1) * square - 0.5};
}

ContentScene screenQuad(const VirtualScreen& screen, const cv::Mat& texture, double s0, double t0,
                        double s1, double t1) {
  ContentScene scene;
  scene.name = "screen quad";
  scene.textures.push_back(texture);
  ContentMesh q;
  q.positions = {screen.at(s0, t0).cast<float>(), screen.at(s1, t0).cast<float>(),
                 screen.at(s0, t1).cast<float>(), screen.at(s1, t1).cast<float>()};
  q.uv = {{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 1.0f}};
  q.triangles = {{0, 2, 1}, {1, 2, 3}};
  q.texture = 0;
  scene.meshes.push_back(q);
  return scene;
}

std::optional<Eigen::Vector3d> hitPlane(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                        const Eigen::Vector3d& n, double d) {
  const double den = n.dot(dir);
  if (std::abs(den) < 1e-15) return std::nullopt;
  const double t = (d - n.dot(origin)) / den;
  if (!(t > 0)) return std::nullopt;
  return origin + t * dir;
}

}  // namespace air::test
