// The CPU rasteriser: the top-left fill rule against a brute-force second implementation (every
// pixel of a tiling covered exactly once), depth (1/w) against analytic ray-plane hits, clipping
// at the near plane, and independence from the thread count.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>

#include "projection/projector_frustum.hpp"
#include "projection/triangle_rasterizer.hpp"

namespace air {
namespace {

// Clip coordinates for pixel positions (px, py) of a W x H image at clip w = 1 (so 1/w = 1).
Eigen::Vector4d clipOfPixel(double px, double py, int w, int h) {
  return {2.0 * (px + 0.5) / w - 1.0, 1.0 - 2.0 * (py + 0.5) / h, 0.0, 1.0};
}

// Brute force: a pixel centre is inside a triangle (snapped to 1/256 px) when every edge function
// is positive, or zero on a top or left edge. Written independently of the rasteriser's
// incremental form.
bool coversBruteForce(const Eigen::Vector2d* v, int x, int y) {
  long long X[3], Y[3];
  for (int k = 0; k < 3; ++k) {
    X[k] = std::llround(v[k].x() * 256.0);
    Y[k] = std::llround(v[k].y() * 256.0);
  }
  long long area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
  if (area == 0) return false;
  int order[3] = {0, 1, 2};
  if (area < 0) std::swap(order[1], order[2]);
  const long long px = 256LL * x, py = 256LL * y;
  for (int k = 0; k < 3; ++k) {
    const int a = order[k], b = order[(k + 1) % 3];
    const long long dx = X[b] - X[a], dy = Y[b] - Y[a];
    const long long e = dx * (py - Y[a]) - dy * (px - X[a]);
    const bool top_left = (dy == 0 && dx > 0) || dy < 0;
    if (e < 0 || (e == 0 && !top_left)) return false;
  }
  return true;
}

// A jittered grid of triangles tiling a rectangle, with vertices on pixel centres, edges and
// arbitrary positions (so the fill rule's ties occur often).
TEST(TriangleRasterizer, TilingCoversEachPixelExactlyOnce) {
  const int w = 97, h = 61;
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> jitter(-60, 60);  // 1/256 px steps: off-grid positions
  std::bernoulli_distribution snap(0.4);
  const int nx = 9, ny = 6;
  std::vector<Eigen::Vector2d> pos;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      double x = 3.0 + i * 10.0, y = 2.0 + j * 9.0;  // pixel centres on the grid
      const bool border = i == 0 || j == 0 || i == nx || j == ny;
      if (!border && !snap(rng)) {
        x += jitter(rng) / 256.0 * 4.0;
        y += jitter(rng) / 256.0 * 4.0;
      } else if (!border) {
        x += 0.5;  // on a pixel edge
      }
      pos.emplace_back(x, y);
    }
  std::vector<Eigen::Vector4d> clip;
  for (const Eigen::Vector2d& p : pos) clip.push_back(clipOfPixel(p.x(), p.y(), w, h));
  std::vector<Eigen::Vector3i> tris;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      if ((i + j) % 2) {
        tris.emplace_back(a, c, b);  // both windings occur
        tris.emplace_back(b, c, d);
      } else {
        tris.emplace_back(a, b, d);
        tris.emplace_back(a, d, c);
      }
    }
  TriangleRasterizer r;
  VisibilityBuffer vis;
  r.rasterize(clip, tris, w, h, vis);

  int inside_rect = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int count = 0, which = -1;
      for (int t = 0; t < static_cast<int>(tris.size()); ++t) {
        const Eigen::Vector2d v[3] = {pos[tris[t][0]], pos[tris[t][1]], pos[tris[t][2]]};
        if (coversBruteForce(v, x, y)) {
          ++count;
          which = t;
        }
      }
      ASSERT_LE(count, 1) << "pixel " << x << "," << y << " covered twice";
      // Inside the tiled rectangle (its left and top edges belong to it, right and bottom not).
      const bool in_rect = x >= 3 && x < 3 + nx * 10 && y >= 2 && y < 2 + ny * 9;
      EXPECT_EQ(count, in_rect ? 1 : 0) << "pixel " << x << "," << y;
      inside_rect += in_rect;
      EXPECT_EQ(vis.triangle.at<std::int32_t>(y, x), which) << "pixel " << x << "," << y;
    }
  EXPECT_EQ(inside_rect, nx * 10 * ny * 9);
}

// A plane seen by a pinhole, part of it behind the camera (a floor reaching under the rig): 1/w
// equals 1/z of the analytic ray-plane hit at every pixel whose ray meets it in front.
TEST(TriangleRasterizer, DepthMatchesRayPlaneHitsWithNearClipping) {
  PinholeCamera cam;
  cam.width = 160;
  cam.height = 120;
  cam.fx = cam.fy = 120.0;
  cam.cx = 79.5;
  cam.cy = 59.5;
  const Eigen::Matrix4d m = clipFromCamera(cam, 0.1, 100.0);
  // The floor y = 0.8 (below the camera, y down), from z = -5 to z = 30, x from -10 to 10.
  const std::vector<Eigen::Vector3d> corners = {
      {-10, 0.8, -5}, {10, 0.8, -5}, {-10, 0.8, 30}, {10, 0.8, 30}};
  std::vector<Eigen::Vector4d> clip;
  for (const Eigen::Vector3d& c : corners) clip.emplace_back(m * c.homogeneous());
  const std::vector<Eigen::Vector3i> tris = {{0, 1, 2}, {1, 3, 2}};
  TriangleRasterizer r;
  VisibilityBuffer vis;
  r.rasterize(clip, tris, cam.width, cam.height, vis);
  int covered = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const double ry = (y - cam.cy) / cam.fy, rx = (x - cam.cx) / cam.fx;
      const float iw = vis.inv_w.at<float>(y, x);
      const double z = ry > 0 ? 0.8 / ry : -1.0;  // depth of the hit, if below the horizon
      const bool expect = z > 0.1 && z < 30.0 && std::abs(rx * z) < 10.0;
      // Pixels within 1 px of the far edge (z = 30: the horizon side) may go either way.
      const bool edge = z > 0 && (std::abs(z - 30.0) < 30.0 * 30.0 / (0.8 * cam.fy) + 1e-3 ||
                                  std::abs(std::abs(rx * z) - 10.0) < 1.5 * z / cam.fx);
      if (edge) continue;
      ASSERT_EQ(iw > 0.0f, expect) << "pixel " << x << "," << y;
      if (!expect) continue;
      ++covered;
      // float 1/w from a plane equation over snapped (1/256 px) vertices: 1e-4 relative.
      EXPECT_NEAR(static_cast<double>(iw) * z, 1.0, 1e-4) << "pixel " << x << "," << y;
    }
  EXPECT_GT(covered, cam.width * cam.height / 4);
}

// The nearer of two overlapping triangles wins, whichever comes first; the result does not
// depend on the thread count.
TEST(TriangleRasterizer, NearestWinsAndThreadsDoNotMatter) {
  const int w = 300, h = 200;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.2, 1.2), d(1.0, 5.0);
  std::vector<Eigen::Vector4d> clip;
  std::vector<Eigen::Vector3i> tris;
  for (int t = 0; t < 400; ++t) {
    const double wz = d(rng);
    for (int k = 0; k < 3; ++k) clip.emplace_back(u(rng) * wz, u(rng) * wz, 0.0, wz);
    tris.emplace_back(3 * t, 3 * t + 1, 3 * t + 2);
  }
  TriangleRasterizer r;
  VisibilityBuffer a, b;
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  r.rasterize(clip, tris, w, h, a);
  cv::setNumThreads(std::max(threads, 2));
  r.rasterize(clip, tris, w, h, b);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(a.triangle, b.triangle, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.inv_w, b.inv_w, cv::NORM_INF), 0.0);
  // Each pixel holds the nearest (largest 1/w) of the triangles that cover it by brute force;
  // here each triangle's vertices share one w, so its 1/w is constant.
  std::vector<Eigen::Vector2d> pos;
  for (const Eigen::Vector4d& c : clip)
    pos.emplace_back((c.x() / c.w() + 1.0) * w / 2 - 0.5, (1.0 - c.y() / c.w()) * h / 2 - 0.5);
  int checked = 0;
  for (int y = 0; y < h; y += 3)
    for (int x = 0; x < w; x += 3) {
      int best = -1;
      for (int t = 0; t < static_cast<int>(tris.size()); ++t) {
        const Eigen::Vector2d v[3] = {pos[3 * t], pos[3 * t + 1], pos[3 * t + 2]};
        if (coversBruteForce(v, x, y) && (best < 0 || clip[3 * t].w() < clip[3 * best].w()))
          best = t;
      }
      EXPECT_EQ(a.triangle.at<std::int32_t>(y, x), best) << "pixel " << x << "," << y;
      if (best < 0) continue;
      ++checked;
      EXPECT_FLOAT_EQ(a.inv_w.at<float>(y, x), static_cast<float>(1.0 / clip[3 * best].w()));
    }
  EXPECT_GT(checked, 1000);
}

}  // namespace
}  // namespace air
