#include "depth/depth_mesher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "depth/depth_checks.hpp"
#include "geometry/errors.hpp"

namespace air {

std::string MeshOptions::invalidReason() const {
  if (step < 1 || step > 8) return "step: must be in 1-8";
  if (std::string r = edges.invalidReason(); !r.empty()) return "edges." + r;
  if (!(min_grazing_deg >= 0.0 && min_grazing_deg < 90.0))
    return "min_grazing_deg: must be in 0-90";
  return {};
}

DepthMesher::DepthMesher(std::shared_ptr<const DepthRays> rays, MeshOptions options)
    : rays_(std::move(rays)), options_(options) {
  if (!rays_) throw InvalidInput("DepthMesher: no depth camera rays");
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("MeshOptions: " + reason);
  grazing_test_ = options_.min_grazing_deg > 0.0;
  sin2_grazing_ = static_cast<float>(
      std::pow(std::sin(options_.min_grazing_deg * 3.14159265358979323846 / 180.0), 2.0));
}

DepthMesher::DepthMesher(const PinholeCamera& camera, MeshOptions options)
    : DepthMesher(std::make_shared<const DepthRays>(camera), options) {}

SurfaceMesh DepthMesher::mesh(const cv::Mat& depth, const cv::Mat& filled,
                              const Eigen::Isometry3d& world_from_camera) {
  SurfaceMesh out;
  mesh(depth, filled, world_from_camera, out);
  return out;
}

namespace {

// The four triangles a quad a b / c d can contribute (corner order a = 0, b = 1, c = 2, d = 3),
// each counter-clockwise seen from the camera (y is down in the image).
constexpr int kTriangles[4][3] = {{0, 2, 3}, {0, 3, 1}, {0, 2, 1}, {1, 2, 3}};

}  // namespace

bool DepthMesher::facesCamera(const SurfaceMesh& mesh, const int corner[4], int t,
                              const Eigen::Vector3f& camera_centre) const {
  const Eigen::Vector3f& p0 = mesh.vertices[static_cast<std::size_t>(corner[kTriangles[t][0]])];
  const Eigen::Vector3f& p1 = mesh.vertices[static_cast<std::size_t>(corner[kTriangles[t][1]])];
  const Eigen::Vector3f& p2 = mesh.vertices[static_cast<std::size_t>(corner[kTriangles[t][2]])];
  const Eigen::Vector3f normal = (p1 - p0).cross(p2 - p0);
  const Eigen::Vector3f ray = (p0 + p1 + p2) * (1.0f / 3.0f) - camera_centre;
  const float along = normal.dot(ray);
  return along * along >= sin2_grazing_ * normal.squaredNorm() * ray.squaredNorm();
}

void DepthMesher::mesh(const cv::Mat& depth, const cv::Mat& filled,
                       const Eigen::Isometry3d& world_from_camera, SurfaceMesh& out) {
  const cv::Size size = rays_->camera().size();
  depth_detail::requireDepthImage(depth, "mesher depth", size);
  if (!filled.empty()) depth_detail::requireMask(filled, "mesher filled mask", size);
  const int s = options_.step;
  const int gw = (size.width - 1) / s + 1;
  const int gh = (size.height - 1) / s + 1;
  const DepthRays& rays = *rays_;

  // Pass 1: measured grid points per row, then each row's first vertex.
  std::vector<int> row_vertices(static_cast<std::size_t>(gh) + 1, 0);
  cv::parallel_for_(cv::Range(0, gh), [&](const cv::Range& range) {
    for (int j = range.start; j < range.end; ++j) {
      const float* z = depth.ptr<float>(j * s);
      int n = 0;
      for (int i = 0; i < gw; ++i) n += depth_detail::measured(z[i * s]);
      row_vertices[static_cast<std::size_t>(j) + 1] = n;
    }
  });
  for (int j = 0; j < gh; ++j)
    row_vertices[static_cast<std::size_t>(j) + 1] += row_vertices[static_cast<std::size_t>(j)];
  const auto vertex_count = static_cast<std::size_t>(row_vertices.back());
  out.vertices.resize(vertex_count);
  out.filled.resize(vertex_count);

  // Pass 2: vertices in world, and the grid's vertex index (-1 = none).
  index_.resize(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh));
  const Eigen::Matrix3f rotation = world_from_camera.rotation().cast<float>();
  const Eigen::Vector3f translation = world_from_camera.translation().cast<float>();
  cv::parallel_for_(cv::Range(0, gh), [&](const cv::Range& range) {
    for (int j = range.start; j < range.end; ++j) {
      const int v = j * s;
      const float* z = depth.ptr<float>(v);
      const std::uint8_t* f = filled.empty() ? nullptr : filled.ptr<std::uint8_t>(v);
      int k = row_vertices[static_cast<std::size_t>(j)];
      int* row_index = index_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(gw);
      for (int i = 0; i < gw; ++i) {
        const int u = i * s;
        if (!depth_detail::measured(z[u])) {
          row_index[i] = -1;
          continue;
        }
        const auto ks = static_cast<std::size_t>(k);
        out.vertices[ks] = rotation * rays.point(u, v, z[u]) + translation;
        out.filled[ks] = (f != nullptr && f[u] != 0) ? 1 : 0;
        row_index[i] = k++;
      }
    }
  });

  // Pass 3: per quad, the triangles kept (bits of kTriangles); per quad row, their number.
  // First, per grid point, which of its links to the right, down and along the two diagonals of
  // the quad below-right join one surface, in branch-free loops over a row (they vectorise);
  // then each quad's triangles from those bits.
  const int quads_w = std::max(0, gw - 1);
  const int quads_h = std::max(0, gh - 1);
  codes_.resize(static_cast<std::size_t>(quads_w) * static_cast<std::size_t>(quads_h));
  std::vector<int> row_triangles(static_cast<std::size_t>(quads_h) + 1, 0);
  const auto rel = static_cast<float>(options_.edges.relative * s);
  const auto rel_diagonal = static_cast<float>(options_.edges.relative * s * 1.41421356);
  const auto abs_term = static_cast<float>(options_.edges.absolute);
  cv::parallel_for_(cv::Range(0, quads_h), [&](const cv::Range& range) {
    std::vector<float> z0(static_cast<std::size_t>(gw));
    std::vector<float> z1(static_cast<std::size_t>(gw));
    std::vector<std::uint32_t> bits(static_cast<std::size_t>(gw));
    for (int j = range.start; j < range.end; ++j) {
      const float* top = depth.ptr<float>(j * s);
      const float* bottom = depth.ptr<float>((j + 1) * s);
      for (int i = 0; i < gw; ++i) {
        // Unmeasured (0, NaN, negative) as 0: every link to it fails the tests below.
        z0[static_cast<std::size_t>(i)] = depth_detail::measured(top[i * s]) ? top[i * s] : 0.0f;
        z1[static_cast<std::size_t>(i)] =
            depth_detail::measured(bottom[i * s]) ? bottom[i * s] : 0.0f;
      }
      const float* a = z0.data();  // a b
      const float* c = z1.data();  // c d
      std::uint32_t* q = bits.data();
      const int nq = quads_w;
      // Local copies (a store through q could alias anything captured by reference), 32-bit
      // masks throughout (0 or 1), no branches: the loop vectorises.
      const float k_rel = rel, k_diagonal = rel_diagonal, k_abs = abs_term;
      for (int i = 0; i < nq; ++i) {
        const float za = a[i], zb = a[i + 1], zc = c[i], zd = c[i + 1];
        auto joined = [k_abs](float z1v, float z2v, float relative) {
          const float near = z1v < z2v ? z1v : z2v;  // not std::min: its reference blocks SIMD
          return static_cast<std::uint32_t>(near > 0.0f) &
                 static_cast<std::uint32_t>(std::abs(z1v - z2v) <= relative * near + k_abs);
        };
        const std::uint32_t top_ok = joined(za, zb, k_rel);
        const std::uint32_t bottom_ok = joined(zc, zd, k_rel);
        const std::uint32_t left_ok = joined(za, zc, k_rel);
        const std::uint32_t right_ok = joined(zb, zd, k_rel);
        const std::uint32_t ad_ok = joined(za, zd, k_diagonal);
        const std::uint32_t bc_ok = joined(zb, zc, k_diagonal);
        const std::uint32_t t0 = left_ok & bottom_ok & ad_ok;   // a c d
        const std::uint32_t t1 = ad_ok & right_ok & top_ok;     // a d b
        const std::uint32_t t2 = left_ok & bc_ok & top_ok;      // a c b
        const std::uint32_t t3 = bc_ok & bottom_ok & right_ok;  // b c d
        const std::uint32_t all4 =
            static_cast<std::uint32_t>(za > 0.0f) & static_cast<std::uint32_t>(zb > 0.0f) &
            static_cast<std::uint32_t>(zc > 0.0f) & static_cast<std::uint32_t>(zd > 0.0f);
        // Four corners: the diagonal of smaller depth difference (a crease or an edge along it
        // stays); three: the one triangle of those three (the only one whose links can hold).
        const std::uint32_t prefer_ad =
            static_cast<std::uint32_t>(std::abs(za - zd) <= std::abs(zb - zc));
        const std::uint32_t ad_pair = t0 | (t1 << 1);
        const std::uint32_t bc_pair = (t2 << 2) | (t3 << 3);
        const std::uint32_t ad_mask = 0u - (all4 & prefer_ad);         // all ones: AD pair only
        const std::uint32_t bc_mask = 0u - (all4 & (prefer_ad ^ 1u));  // all ones: BC pair only
        const std::uint32_t keep = ((ad_pair | bc_pair) & ~(ad_mask | bc_mask)) |
                                   (ad_pair & ad_mask) | (bc_pair & bc_mask);
        q[i] = keep;
      }
      std::uint8_t* code =
          codes_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(quads_w);
      std::uint32_t n = 0;
      if (grazing_test_) {
        const int* row_top =
            index_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(gw);
        const int* row_bottom = row_top + gw;
        for (int i = 0; i < quads_w; ++i) {
          const int corner[4] = {row_top[i], row_top[i + 1], row_bottom[i], row_bottom[i + 1]};
          for (int t = 0; t < 4; ++t)
            if ((q[i] & (1u << t)) && !facesCamera(out, corner, t, translation)) q[i] &= ~(1u << t);
        }
      }
      // Branch-free (vectorises): the codes as bytes, and their triangles counted.
      for (int i = 0; i < nq; ++i) {
        const std::uint32_t cbits = q[i];
        code[i] = static_cast<std::uint8_t>(cbits);
        n += (cbits & 1u) + ((cbits >> 1) & 1u) + ((cbits >> 2) & 1u) + ((cbits >> 3) & 1u);
      }
      row_triangles[static_cast<std::size_t>(j) + 1] = static_cast<int>(n);
    }
  });
  for (int j = 0; j < quads_h; ++j)
    row_triangles[static_cast<std::size_t>(j) + 1] += row_triangles[static_cast<std::size_t>(j)];
  out.triangles.resize(static_cast<std::size_t>(row_triangles.back()));

  // Pass 4: the triangles, row after row.
  cv::parallel_for_(cv::Range(0, quads_h), [&](const cv::Range& range) {
    for (int j = range.start; j < range.end; ++j) {
      const int* top = index_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(gw);
      const int* bottom = top + gw;
      const std::uint8_t* code =
          codes_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(quads_w);
      auto k = static_cast<std::size_t>(row_triangles[static_cast<std::size_t>(j)]);
      for (int i = 0; i < quads_w; ++i) {
        const std::uint8_t c = code[i];
        if (c == 0) continue;
        const int corner[4] = {top[i], top[i + 1], bottom[i], bottom[i + 1]};
        for (int t = 0; t < 4; ++t)
          if (c & (1u << t))
            out.triangles[k++] = Eigen::Vector3i(corner[kTriangles[t][0]], corner[kTriangles[t][1]],
                                                 corner[kTriangles[t][2]]);
      }
    }
  });
}

SurfaceMesh meshDepth(const cv::Mat& depth, const PinholeCamera& camera, const MeshOptions& options,
                      const Eigen::Isometry3d& world_from_camera) {
  return DepthMesher(camera, options).mesh(depth, cv::Mat(), world_from_camera);
}

}  // namespace air
