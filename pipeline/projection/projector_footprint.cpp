#include "projection/projector_footprint.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <opencv2/core/utility.hpp>

namespace air {

namespace {

// A half space a·p >= 0 of homogeneous projector coordinates (x, y, z, 1).
using Plane = Eigen::Vector4d;

// Ideal normalised bounds of the image (pixel edges at -0.5 and size - 0.5).
std::array<double, 4> idealBounds(const PinholeCamera& cam) {
  const double u0 = -0.5, u1 = cam.width - 0.5, v0 = -0.5, v1 = cam.height - 0.5;
  if (!cam.hasDistortion())
    return {(u0 - cam.cx) / cam.fx, (u1 - cam.cx) / cam.fx, (v0 - cam.cy) / cam.fy,
            (v1 - cam.cy) / cam.fy};
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  auto extend = [&](double u, double v) {
    const Eigen::Vector3d r = cam.rayThrough({u, v});
    x0 = std::min(x0, r.x());
    x1 = std::max(x1, r.x());
    y0 = std::min(y0, r.y());
    y1 = std::max(y1, r.y());
  };
  constexpr int kSteps = 64;
  for (int k = 0; k <= kSteps; ++k) {
    const double s = static_cast<double>(k) / kSteps;
    extend(u0 + s * (u1 - u0), v0);
    extend(u0 + s * (u1 - u0), v1);
    extend(u0, v0 + s * (v1 - v0));
    extend(u1, v0 + s * (v1 - v0));
  }
  // The border bulges between samples; 1 % covers it for any real lens.
  const double mx = 0.01 * (x1 - x0), my = 0.01 * (y1 - y0);
  return {x0 - mx, x1 + mx, y0 - my, y1 + my};
}

}  // namespace

std::vector<Eigen::Vector3d> projectorFootprint(const SurfaceMesh& mesh,
                                                const PinholeCamera& projector,
                                                const Eigen::Isometry3d& world_from_projector,
                                                double near) {
  const std::array<double, 4> bounds = idealBounds(projector);
  const double x0 = bounds[0], x1 = bounds[1], y0 = bounds[2], y1 = bounds[3];
  const std::array<Plane, 5> planes = {Plane(0, 0, 1, -near), Plane(1, 0, -x0, 0),
                                       Plane(-1, 0, x1, 0), Plane(0, 1, -y0, 0),
                                       Plane(0, -1, y1, 0)};
  const Eigen::Isometry3d projector_from_world = world_from_projector.inverse();
  const std::size_t nv = mesh.vertices.size();
  std::vector<Eigen::Vector3d> local(nv);
  std::vector<std::uint8_t> code(nv, 0);
  // Fixed chunks, each with its own output, joined in chunk order: the same points in the same
  // order whatever the number of threads.
  constexpr int kChunks = 32;
  auto chunk = [](std::size_t n, int k) { return n * static_cast<std::size_t>(k) / kChunks; };
  cv::parallel_for_(cv::Range(0, kChunks), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k)
      for (std::size_t i = chunk(nv, k); i < chunk(nv, k + 1); ++i) {
        const Eigen::Vector3d l = projector_from_world * mesh.vertices[i].cast<double>();
        local[i] = l;
        // The five planes written out (as planes[] above): a loop over Vector4d dot products
        // stalls on store forwarding and cost 10 ms per Kinect v2 frame.
        const double x = l.x(), y = l.y(), z = l.z();
        code[i] =
            static_cast<std::uint8_t>((z - near < 0.0 ? 1u : 0u) | (x - x0 * z < 0.0 ? 2u : 0u) |
                                      (x1 * z - x < 0.0 ? 4u : 0u) | (y - y0 * z < 0.0 ? 8u : 0u) |
                                      (y1 * z - y < 0.0 ? 16u : 0u));
      }
  });

  const std::size_t nt = mesh.triangles.size();
  std::vector<std::uint8_t> used(nv, 0);  // written 1 only: concurrent writes agree
  std::vector<std::vector<Eigen::Vector3d>> clipped(kChunks);
  cv::parallel_for_(cv::Range(0, kChunks), [&](const cv::Range& r) {
    std::vector<Eigen::Vector3d> poly, next;
    for (int k = r.start; k < r.end; ++k) {
      std::vector<Eigen::Vector3d>& out = clipped[static_cast<std::size_t>(k)];
      for (std::size_t ti = chunk(nt, k); ti < chunk(nt, k + 1); ++ti) {
        const Eigen::Vector3i& t = mesh.triangles[ti];
        const std::uint8_t c0 = code[t[0]], c1 = code[t[1]], c2 = code[t[2]];
        if ((c0 & c1 & c2) != 0) continue;  // wholly outside one plane
        for (int j = 0; j < 3; ++j) used[t[j]] = 1;
        if ((c0 | c1 | c2) == 0) continue;  // wholly inside: its vertices are added below
        // Sutherland-Hodgman against the planes the triangle crosses.
        poly = {local[t[0]], local[t[1]], local[t[2]]};
        for (std::size_t p = 0; p < planes.size() && !poly.empty(); ++p) {
          if (((c0 | c1 | c2) & (1u << p)) == 0) continue;
          next.clear();
          for (std::size_t i = 0; i < poly.size(); ++i) {
            const Eigen::Vector3d& a = poly[i];
            const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
            const double da = planes[p].dot(a.homogeneous());
            const double db = planes[p].dot(b.homogeneous());
            if (da >= 0.0) next.push_back(a);
            if ((da >= 0.0) != (db >= 0.0)) next.emplace_back(a + (da / (da - db)) * (b - a));
          }
          poly.swap(next);
        }
        for (const Eigen::Vector3d& p : poly) out.push_back(world_from_projector * p);
      }
    }
  });
  std::vector<Eigen::Vector3d> points;
  std::size_t total = 0;
  for (const auto& c : clipped) total += c.size();
  points.reserve(total + nv);
  for (const auto& c : clipped) points.insert(points.end(), c.begin(), c.end());
  for (std::size_t i = 0; i < nv; ++i)
    if (used[i] && code[i] == 0) points.emplace_back(mesh.vertices[i].cast<double>());
  return points;
}

}  // namespace air
