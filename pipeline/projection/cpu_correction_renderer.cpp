#include "projection/cpu_correction_renderer.hpp"

#include <chrono>
#include <cmath>

#include "geometry/errors.hpp"
#include "projection/image_sampling.hpp"
#include "projection/projector_frustum.hpp"

namespace air {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void toBytes(const cv::Scalar& s, std::uint8_t out[3]) {
  for (int c = 0; c < 3; ++c) out[c] = projection_detail::toByte(static_cast<float>(s[c]));
}

// Pass 2, one row: where each ideal pixel's surface point lies in pass 1 (u, v) and whether it
// shows there. A plain function over restrict pointers with a branch-free body: it vectorises.
void pass1Positions(const float* __restrict inv_z, int width, float rx, float ry, float rz,
                    float gxx, float gxy, float gxz, float gvx, float gvy, float gvz, float umax,
                    float vmax, float* __restrict bx, float* __restrict by,
                    std::uint32_t* __restrict st) {
  for (int x = 0; x < width; ++x) {
    const float iz = inv_z[x];
    const auto xf = static_cast<float>(x);
    const float hz = rz + gxz * xf + gvz * iz;
    const float u = (rx + gxx * xf + gvx * iz) / hz;
    const float v = (ry + gxy * xf + gvy * iz) / hz;
    const bool shown =
        (iz > 0.0f) & (hz > 0.0f) & (u >= -0.5f) & (u <= umax) & (v >= -0.5f) & (v <= vmax);
    bx[x] = shown ? u : 0.0f;
    by[x] = shown ? v : 0.0f;
    st[x] = shown ? projection_detail::TapBatch::kSample : projection_detail::TapBatch::kBackground;
  }
}

// Pass 1, a run of n pixels from (x0, y) on one textured triangle: the texel positions
// (TX·p, TY·p) / (S·p), p = (x, y, 1), and whether the pixel has one (S·p != 0: not edge-on).
// The run's start in double, the steps in float (as GL interpolates); branch-free: it
// vectorises. Positions of edge-on pixels may be inf or NaN: prepareTaps clamps them.
void texelRun(const double* s, const double* tx, const double* ty, int x0, int y, int n,
              float* __restrict bx, float* __restrict by, std::uint32_t* __restrict st) {
  const auto s_start = static_cast<float>(s[0] * x0 + s[1] * y + s[2]);
  const auto tx_start = static_cast<float>(tx[0] * x0 + tx[1] * y + tx[2]);
  const auto ty_start = static_cast<float>(ty[0] * x0 + ty[1] * y + ty[2]);
  const auto s_step = static_cast<float>(s[0]), tx_step = static_cast<float>(tx[0]);
  const auto ty_step = static_cast<float>(ty[0]);
  for (int i = 0; i < n; ++i) {
    const auto x = static_cast<float>(i);
    const float sum = s_step * x + s_start;
    const float inv = 1.0f / sum;
    bx[i] = (tx_step * x + tx_start) * inv;
    by[i] = (ty_step * x + ty_start) * inv;
    st[i] = sum != 0.0f ? projection_detail::TapBatch::kSample
                        : projection_detail::TapBatch::kBackground;
  }
}

constexpr float kInvGamma = 1.0f / 2.2f;

}  // namespace

cv::Mat CpuCorrectionRenderer::renderPass1(const ContentScene& content, const OffAxisView& view,
                                           double ambient) {
  cv::Mat out;
  renderPass1Into(content, view, ambient, out);
  return out;
}

void CpuCorrectionRenderer::renderPass1Into(const ContentScene& content, const OffAxisView& view,
                                            double ambient, cv::Mat& out) {
  const int w = view.width, h = view.height;
  const Eigen::Matrix4d vp = view.viewProjection();
  clip_.clear();
  triangles_.clear();
  triangle_mesh_.clear();
  vertex_offset_.clear();
  for (std::size_t m = 0; m < content.meshes.size(); ++m) {
    const ContentMesh& mesh = content.meshes[m];
    const auto offset = static_cast<std::int32_t>(clip_.size());
    vertex_offset_.push_back(offset);
    for (const Eigen::Vector3f& p : mesh.positions)
      clip_.emplace_back(vp * p.cast<double>().homogeneous());
    for (const Eigen::Vector3i& t : mesh.triangles) {
      triangles_.emplace_back(t + Eigen::Vector3i::Constant(offset));
      triangle_mesh_.push_back(static_cast<std::int32_t>(m));
    }
  }
  raster1_.rasterize(clip_, triangles_, w, h, vis1_);

  // Perspective-correct barycentrics from homogeneous pixel coordinates: the rows of M are the
  // vertices' (u w, v w, w); a pixel (u, v, 1) has weights proportional to (u, v, 1) M^-1.
  inverse_.resize(triangles_.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(triangles_.size())), [&](const cv::Range& r) {
    for (int t = r.start; t < r.end; ++t) {
      Eigen::Matrix3d m;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector4d& c = clip_[triangles_[t][k]];
        m(k, 0) = 0.5 * w * c.x() + (0.5 * w - 0.5) * c.w();
        m(k, 1) = -0.5 * h * c.y() + (0.5 * h - 0.5) * c.w();
        m(k, 2) = c.w();
      }
      bool ok = false;
      Eigen::Matrix3d inv;
      double det = 0.0;
      m.computeInverseAndDetWithCheck(inv, det, ok, 1e-300);
      inverse_[t] = ok ? inv : Eigen::Matrix3d::Zero();
    }
  });

  out.create(h, w, CV_8UC3);  // reused from frame to frame
  std::uint8_t bg[3];
  toBytes(content.background, bg);
  const auto amb = static_cast<float>(ambient);
  const Eigen::Vector3f eye = view.eye.cast<float>();
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    // Per triangle, set up when the pixel's triangle changes: for textured, unlit meshes the
    // texel position as two planes over a third, (tx, ty) = (TX·p, TY·p) / (S·p) with p =
    // (x, y, 1), sampled a run of equal triangles at a time (the common case, vectorised);
    // otherwise the barycentrics, pixel by pixel.
    thread_local projection_detail::TapBatch batch;
    batch.resize(w);
    std::int32_t current = -1;
    const ContentMesh* mesh = nullptr;
    const cv::Mat* tex = nullptr;
    Eigen::Vector3i v(0, 0, 0);
    Eigen::Vector3d plane_s = Eigen::Vector3d::Zero(), plane_tx = plane_s, plane_ty = plane_s;
    bool fast = false;
    // One colour over the whole triangle, unlit (the checkerboard's squares, flat pipe colours):
    // its bytes are made once per triangle instead of three powf per pixel.
    bool flat = false;
    std::uint8_t flat_bgr[3] = {0, 0, 0};
    auto shadeOne = [&](int x, int y, std::int32_t id, std::uint8_t* o) {
      const Eigen::Matrix3d& mi = inverse_[id];
      const Eigen::Vector3d e = mi.row(0) * x + mi.row(1) * y + mi.row(2);
      const double sum = e.sum();
      if (!(sum != 0.0)) {
        o[0] = bg[0];
        o[1] = bg[1];
        o[2] = bg[2];
        return;
      }
      const Eigen::Vector3f b = (e / sum).cast<float>();
      float base[3] = {255.0f, 255.0f, 255.0f};  // BGR
      if (tex != nullptr) {
        const Eigen::Vector2f uv =
            b[0] * mesh->uv[v[0]] + b[1] * mesh->uv[v[1]] + b[2] * mesh->uv[v[2]];
        projection_detail::bilinear8u3(*tex, uv.x() * tex->cols - 0.5f, uv.y() * tex->rows - 0.5f,
                                       base);
      } else if (!mesh->colors.empty()) {
        const Eigen::Vector3f c =
            b[0] * mesh->colors[v[0]] + b[1] * mesh->colors[v[1]] + b[2] * mesh->colors[v[2]];
        for (int k = 0; k < 3; ++k)
          base[2 - k] = 255.0f * std::pow(std::max(c[k], 0.0f), kInvGamma);
      }
      if (!mesh->normals.empty()) {
        const Eigen::Vector3f n =
            b[0] * mesh->normals[v[0]] + b[1] * mesh->normals[v[1]] + b[2] * mesh->normals[v[2]];
        const Eigen::Vector3f p = b[0] * mesh->positions[v[0]] + b[1] * mesh->positions[v[1]] +
                                  b[2] * mesh->positions[v[2]];
        const Eigen::Vector3f l = (eye - p).normalized();
        const float nn = n.norm();
        const float cosine = nn > 0.0f ? std::max(0.0f, n.dot(l) / nn) : 0.0f;
        const float k = std::pow(amb + (1.0f - amb) * cosine, kInvGamma);
        for (float& c : base) c *= k;
      }
      o[0] = projection_detail::toByte(base[0]);
      o[1] = projection_detail::toByte(base[1]);
      o[2] = projection_detail::toByte(base[2]);
    };
    for (int y = rows.start; y < rows.end; ++y) {
      const std::int32_t* ids = vis1_.triangle.ptr<std::int32_t>(y);
      std::uint8_t* row = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < w;) {
        const std::int32_t id = ids[x];
        std::uint8_t* o = row + 3 * x;
        if (id < 0) {
          o[0] = bg[0];
          o[1] = bg[1];
          o[2] = bg[2];
          ++x;
          continue;
        }
        if (id != current) {
          current = id;
          const std::int32_t m = triangle_mesh_[id];
          mesh = &content.meshes[m];
          v = triangles_[id] - Eigen::Vector3i::Constant(vertex_offset_[m]);
          tex = mesh->texture >= 0 ? &content.textures[mesh->texture] : nullptr;
          fast = tex != nullptr && mesh->normals.empty();
          const Eigen::Matrix3d& mi = inverse_[id];
          plane_s = mi * Eigen::Vector3d::Ones();
          if (fast) {
            const Eigen::Vector3d us =
                Eigen::Vector3f(mesh->uv[v[0]].x(), mesh->uv[v[1]].x(), mesh->uv[v[2]].x())
                    .cast<double>();
            const Eigen::Vector3d vs =
                Eigen::Vector3f(mesh->uv[v[0]].y(), mesh->uv[v[1]].y(), mesh->uv[v[2]].y())
                    .cast<double>();
            plane_tx = tex->cols * (mi * us) - 0.5 * plane_s;
            plane_ty = tex->rows * (mi * vs) - 0.5 * plane_s;
          }
          flat = tex == nullptr && mesh->normals.empty() && !mesh->colors.empty() &&
                 mesh->colors[v[0]] == mesh->colors[v[1]] &&
                 mesh->colors[v[0]] == mesh->colors[v[2]];
          if (flat) {
            const Eigen::Vector3f& c = mesh->colors[v[0]];
            for (int k = 0; k < 3; ++k)
              flat_bgr[2 - k] =
                  projection_detail::toByte(255.0f * std::pow(std::max(c[k], 0.0f), kInvGamma));
          }
        }
        if (flat) {
          int end = x + 1;
          while (end < w && ids[end] == id) ++end;
          for (; x < end; ++x, o += 3) {
            o[0] = flat_bgr[0];
            o[1] = flat_bgr[1];
            o[2] = flat_bgr[2];
          }
          continue;
        }
        if (!fast) {
          shadeOne(x, y, id, o);
          ++x;
          continue;
        }
        int end = x + 1;
        while (end < w && ids[end] == id) ++end;
        const int n = end - x;
        texelRun(plane_s.data(), plane_tx.data(), plane_ty.data(), x, y, n, batch.x.data(),
                 batch.y.data(), batch.state.data());
        batch.prepare(*tex, n);
        batch.blend(*tex, n, bg, o);
        x = end;
      }
    }
  });
}

void CpuCorrectionRenderer::renderIdeal(const CorrectionInputs& in) {
  const PinholeCamera& cam = ideal_camera_;
  const SurfaceMesh& mesh = *in.surface;
  const Eigen::Matrix4d clip_from_world =
      clipFromCamera(cam, in.options.projector_near, in.options.projector_far) *
      in.world_from_projector.inverse().matrix();
  const std::size_t nv = mesh.vertices.size();
  clip_.resize(nv);
  cv::parallel_for_(cv::Range(0, static_cast<int>((nv + 4095) / 4096)), [&](const cv::Range& r) {
    const std::size_t end = std::min(nv, static_cast<std::size_t>(r.end) * 4096);
    for (std::size_t i = static_cast<std::size_t>(r.start) * 4096; i < end; ++i)
      clip_[i] = clip_from_world * mesh.vertices[i].cast<double>().homogeneous();
  });
  auto t0 = Clock::now();
  raster2_.rasterize(clip_, mesh.triangles, cam.width, cam.height, vis2_);
  timings_.pass2_raster_ms = msSince(t0);

  t0 = Clock::now();
  // Pass-1 pixel of the surface point at ideal pixel (x, y) and depth z, divided by z:
  // G r(x, y) + g / z with r the pixel's ray (z = 1); affine in x and y for fixed 1/z.
  const Eigen::Matrix<double, 3, 4> h = in.view.pixelFromWorld();
  const Eigen::Matrix3d g_mat = h.leftCols<3>() * in.world_from_projector.linear();
  const Eigen::Vector3d g_vec = h.leftCols<3>() * in.world_from_projector.translation() + h.col(3);
  const Eigen::Vector3d gx = g_mat.col(0) / cam.fx;
  const Eigen::Vector3d gy = g_mat.col(1) / cam.fy;
  const Eigen::Vector3d g0 = g_mat.col(2) - gx * cam.cx - gy * cam.cy;
  const double u_max = in.view.width - 0.5, v_max = in.view.height - 0.5;
  std::uint8_t bg[3];
  toBytes(in.options.background, bg);
  ideal_.create(cam.height, cam.width, CV_8UC3);
  // Float is enough here (as in the GL shader): pass-1 coordinates of a few thousand pixels
  // keep 1e-3 px.
  const auto f = [](double v) { return static_cast<float>(v); };
  const float gxx = f(gx.x()), gxy = f(gx.y()), gxz = f(gx.z());
  const float gvx = f(g_vec.x()), gvy = f(g_vec.y()), gvz = f(g_vec.z());
  const float umax = f(u_max), vmax = f(v_max);
  cv::parallel_for_(cv::Range(0, cam.height), [&](const cv::Range& rows) {
    // A local bound: 8-bit stores may alias anything else, which would keep the loop scalar.
    const int width = cam.width;
    thread_local projection_detail::TapBatch batch;
    batch.resize(width);
    float* __restrict bx = batch.x.data();
    float* __restrict by = batch.y.data();
    std::uint32_t* __restrict st = batch.state.data();
    for (int y = rows.start; y < rows.end; ++y) {
      const float* __restrict inv_z = vis2_.inv_w.ptr<float>(y);
      const Eigen::Vector3d row = g0 + gy * y;
      const float rx = f(row.x()), ry = f(row.y()), rz = f(row.z());
      pass1Positions(inv_z, width, rx, ry, rz, gxx, gxy, gxz, gvx, gvy, gvz, umax, vmax, bx, by,
                     st);
      batch.prepare(pass1_, width);
      batch.blend(pass1_, width, bg, ideal_.ptr<std::uint8_t>(y));
    }
  });
  timings_.pass2_shade_ms = msSince(t0);
}

cv::Mat CpuCorrectionRenderer::render(const CorrectionInputs& in) {
  if (const std::string why = in.invalidReason(); !why.empty())
    throw InvalidInput("CpuCorrectionRenderer: " + why);
  const auto start = Clock::now();
  timings_ = Timings();
  renderPass1Into(*in.content, in.view, in.options.ambient, pass1_);
  timings_.pass1_ms = msSince(start);

  auto t0 = Clock::now();
  const bool predistort = in.options.predistort && in.projector.hasDistortion();
  if (predistort) {
    if (!map_ || !map_->builtFor(in.projector))
      map_ = std::make_unique<PredistortionMap>(in.projector);
    ideal_camera_ = map_->idealCamera();
  } else {
    ideal_camera_ = in.projector;
    ideal_camera_.dist.clear();
  }
  timings_.predistort_ms = msSince(t0);

  renderIdeal(in);

  t0 = Clock::now();
  // The output buffer is reused unless the caller still holds the previous image.
  if (output_.u != nullptr && output_.u->refcount > 1) output_ = cv::Mat();
  if (predistort)
    map_->apply(ideal_, in.options.background, output_);
  else
    ideal_.copyTo(output_);
  timings_.predistort_ms += msSince(t0);
  timings_.total_ms = msSince(start);
  return output_;
}

}  // namespace air
