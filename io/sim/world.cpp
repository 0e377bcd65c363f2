#include "sim/world.hpp"

#include <embree3/rtcore.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "geometry/errors.hpp"
#include "sim/mesh_io.hpp"
#include "sim/tessellation.hpp"

namespace air::sim {

namespace {

constexpr int kPacket = 16;          // rtcIntersect16 / rtcOccluded16 (AVX-512; emulated below)
constexpr unsigned kMaxThreads = 2;  // the rig renders two cameras at once; two threads each
constexpr std::size_t kMinRaysPerThread = 4096;  // below this a thread costs more than it saves

// ------------------------------------------------------------------ surfaces (shading)

/// What a geometry's albedo looks like, resolved from its Material (or a board's print).
struct Surface {
  enum class Kind { Uniform, Checker, Image, Board };
  Kind kind = Kind::Uniform;
  Eigen::Vector3f a{0.7f, 0.7f, 0.7f};     ///< Uniform; Checker even cells; Board white
  Eigen::Vector3f b{0.05f, 0.05f, 0.05f};  ///< Checker odd cells; Board black
  double square = 0.1;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  ///< Board: the squares' region (board coordinates)
  /// Board: its print's errors (Board::print_offsets; none: a perfect print).
  std::shared_ptr<const Board> print;
  // Image: summed-area table, (h + 1) x (w + 1) x 3, of the linear image.
  int w = 0, h = 0;
  double size_u = 1.0, size_v = 1.0;
  std::vector<double> sat;
};

/// Integral of the square wave that is +1 on [0, s), -1 on [s, 2 s), ... : a triangle wave.
inline double squareWaveIntegral(double x, double s) {
  const double q = x / s;
  const double f = q - 2.0 * std::floor(0.5 * q);  // in [0, 2)
  return s * (f <= 1.0 ? f : 2.0 - f);
}

inline double squareWave(double x, double s) {
  return (static_cast<long long>(std::floor(x / s)) & 1) == 0 ? 1.0 : -1.0;
}

/// Second integral of that square wave (its first integral's integral), from 0.
inline double squareWaveIntegral2(double x, double s) {
  const double k = std::floor(x / (2.0 * s));
  const double f = x - 2.0 * s * k;  // in [0, 2 s)
  const double p = f <= s ? 0.5 * f * f : 2.0 * s * f - 0.5 * f * f - s * s;
  return k * s * s + p;  // each period adds the triangle wave's area, s^2
}

// Printed patterns are filtered with a tent of half-width w (w = the pixel footprint), i.e. the
// pixel's box convolved with a box of the same size standing in for lens blur. Tent-filtered
// value of f: (F2(x + w) - 2 F2(x) + F2(x - w)) / w^2, F2 the second integral of f. Both the
// checker and the board's squares are separable in x and y, so the 2D filter is exact. A box
// alone (the minimum) leaves cornerSubPix with phase-dependent ("pixel-locking") errors of
// ~0.1 px; the tent brings them to ~0.01 px (tests/sim/test_world_board.cpp).

/// Tent-filtered square wave; the sample itself when w ~ 0.
inline double filteredSquareWave(double x, double w, double s) {
  if (w < 1e-6 * s) return squareWave(x, s);
  return (squareWaveIntegral2(x + w, s) - 2.0 * squareWaveIntegral2(x, s) +
          squareWaveIntegral2(x - w, s)) /
         (w * w);
}

/// Second integrals of the indicator of [lo, hi] and of the square wave restricted to it.
inline void clippedIntegrals2(double x, double s, double lo, double hi, double& inside,
                              double& wave) {
  const double c = std::clamp(x, lo, hi);
  const double t1_lo = squareWaveIntegral(lo, s);
  inside = 0.5 * (c - lo) * (c - lo) + (c - lo) * (x - c);
  wave = squareWaveIntegral2(c, s) - squareWaveIntegral2(lo, s) - t1_lo * (c - lo) +
         (squareWaveIntegral(c, s) - t1_lo) * (x - c);
}

/// Tent-filtered indicator of [lo, hi] and square wave restricted to it.
inline void filteredClipped(double x, double w, double s, double lo, double hi, double& inside,
                            double& wave) {
  if (w < 1e-6 * s) {
    const bool in = x >= lo && x < hi;
    inside = in ? 1.0 : 0.0;
    wave = in ? squareWave(x, s) : 0.0;
    return;
  }
  double i0, q0, ip, qp, im, qm;
  clippedIntegrals2(x, s, lo, hi, i0, q0);
  clippedIntegrals2(x + w, s, lo, hi, ip, qp);
  clippedIntegrals2(x - w, s, lo, hi, im, qm);
  inside = (ip - 2.0 * i0 + im) / (w * w);
  wave = (qp - 2.0 * q0 + qm) / (w * w);
}

Eigen::Vector3d satAt(const Surface& s, double x, double y) {
  // Bilinear interpolation of the summed-area table is the exact area integral of the texels.
  x = std::clamp(x, 0.0, static_cast<double>(s.w));
  y = std::clamp(y, 0.0, static_cast<double>(s.h));
  const int ix = std::min(static_cast<int>(x), s.w - 1),
            iy = std::min(static_cast<int>(y), s.h - 1);
  const double fx = x - ix, fy = y - iy;
  const auto stride = static_cast<std::size_t>(s.w + 1);
  const double* p =
      s.sat.data() + (static_cast<std::size_t>(iy) * stride + static_cast<std::size_t>(ix)) * 3;
  const double* q = p + stride * 3;
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c)
    out[c] = (1 - fy) * ((1 - fx) * p[c] + fx * p[3 + c]) + fy * ((1 - fx) * q[c] + fx * q[3 + c]);
  return out;
}

/// Integral of the image repeated over the plane, from (0, 0) to (x, y) in texels.
Eigen::Vector3d periodicIntegral(const Surface& s, double x, double y) {
  const double qx = std::floor(x / s.w), qy = std::floor(y / s.h);
  const double rx = x - qx * s.w, ry = y - qy * s.h;
  return qx * qy * satAt(s, s.w, s.h) + qx * satAt(s, s.w, ry) + qy * satAt(s, rx, s.h) +
         satAt(s, rx, ry);
}

/// Area integral of the repeated image over [xa, xb] x [ya, yb] (texels).
Eigen::Vector3d areaIntegral(const Surface& s, double xa, double xb, double ya, double yb) {
  const double tx = std::floor(xa / s.w), ty = std::floor(ya / s.h);
  const double ox = tx * s.w, oy = ty * s.h;
  if (xb - ox <= s.w && yb - oy <= s.h) {
    // Within one tile (the common case): four lookups.
    xa -= ox, xb -= ox, ya -= oy, yb -= oy;
    return satAt(s, xb, yb) - satAt(s, xa, yb) - satAt(s, xb, ya) + satAt(s, xa, ya);
  }
  return periodicIntegral(s, xb, yb) - periodicIntegral(s, xa, yb) - periodicIntegral(s, xb, ya) +
         periodicIntegral(s, xa, ya);
}

/// Albedo of a textured surface at uv (metres) filtered over a footprint of wu x wv metres: the
/// tent above for checker and board prints, the area (box) for images.
Eigen::Vector3f filteredAlbedo(const Surface& s, double u, double v, double wu, double wv) {
  switch (s.kind) {
    case Surface::Kind::Uniform:
      return s.a;
    case Surface::Kind::Checker: {
      // Product of the two filtered square waves is the filtered checker (separable kernel).
      const double even =
          0.5 * (1.0 + filteredSquareWave(u, wu, s.square) * filteredSquareWave(v, wv, s.square));
      return (s.a.cast<double>() * even + s.b.cast<double>() * (1.0 - even)).cast<float>();
    }
    case Surface::Kind::Board: {
      // The printed pattern's nominal point here: the print's offset taken out (to first order,
      // the offsets being a fraction of a millimetre over squares of centimetres).
      if (s.print) {
        const Eigen::Vector2d o = s.print->printOffset(u, v);
        u -= o.x();
        v -= o.y();
      }
      // black = inside * (1 + sq_x sq_y) / 2, separable in x and y, so its filter is exact.
      double ix, qx, iy, qy;
      filteredClipped(u, wu, s.square, s.x0, s.x1, ix, qx);
      filteredClipped(v, wv, s.square, s.y0, s.y1, iy, qy);
      const double black = std::clamp(0.5 * (ix * iy + qx * qy), 0.0, 1.0);
      return (s.a.cast<double>() * (1.0 - black) + s.b.cast<double>() * black).cast<float>();
    }
    case Surface::Kind::Image: {
      // Area sampling over the footprint (at least one texel: that is bilinear filtering).
      const double x = u / s.size_u * s.w, y = v / s.size_v * s.h;
      const double wx = std::max(wu / s.size_u * s.w, 1.0), wy = std::max(wv / s.size_v * s.h, 1.0);
      const double xa = x - 0.5 * wx, xb = x + 0.5 * wx, ya = y - 0.5 * wy, yb = y + 0.5 * wy;
      return (areaIntegral(s, xa, xb, ya, yb) / (wx * wy)).cast<float>();
    }
  }
  return s.a;
}

Surface surfaceOf(const Material& m) {
  Surface s;
  s.a = m.albedo;
  switch (m.pattern) {
    case Material::Pattern::Uniform:
      s.kind = Surface::Kind::Uniform;
      break;
    case Material::Pattern::Checker:
      s.kind = Surface::Kind::Checker;
      s.b = m.albedo2;
      s.square = m.square;
      break;
    case Material::Pattern::Image: {
      if (m.image.empty() || m.image.type() != CV_32FC3) {
        s.kind = Surface::Kind::Uniform;  // not loaded (a hand-made description): plain albedo
        break;
      }
      s.kind = Surface::Kind::Image;
      s.w = m.image.cols;
      s.h = m.image.rows;
      s.size_u = m.image_size.x();
      s.size_v = m.image_size.y();
      const auto stride = static_cast<std::size_t>(s.w + 1);
      s.sat.assign(static_cast<std::size_t>(s.h + 1) * stride * 3, 0.0);
      for (int y = 0; y < s.h; ++y)
        for (int x = 0; x < s.w; ++x) {
          const cv::Vec3f& p = m.image.at<cv::Vec3f>(y, x);
          for (int c = 0; c < 3; ++c) {
            const auto at = [&](int xx, int yy) -> double& {
              return s
                  .sat[(static_cast<std::size_t>(yy) * stride + static_cast<std::size_t>(xx)) * 3 +
                       static_cast<std::size_t>(c)];
            };
            at(x + 1, y + 1) = static_cast<double>(p[c]) + at(x, y + 1) + at(x + 1, y) - at(x, y);
          }
        }
      break;
    }
  }
  return s;
}

// ------------------------------------------------------------------ geometry records

enum class Motion { Static, Person, Sheet, Board };

struct Geom {
  RTCGeometry handle = nullptr;
  unsigned id = 0;
  std::uint32_t object = 0;
  int surface = 0;
  Motion motion = Motion::Static;
  int source = -1;  ///< index of the person, shape or board that moves it
  std::vector<Eigen::Vector2f> uv;
  /// Per triangle, the linear map from a 3D direction in its plane to uv (textured only): a
  /// pixel's footprint maps into texture space through it.
  std::vector<Eigen::Matrix<float, 2, 3>> uv_from_tangent;
  std::vector<Eigen::Vector3f> local;  ///< Person: at the floor origin; Board: board frame
  float* vertices = nullptr;           ///< Embree's vertex buffer (world), 3 floats per vertex
  const unsigned* indices = nullptr;   ///< Embree's index buffer
  std::size_t vertex_count = 0;
};

/// Floating-point mode Embree wants (flush denormals to zero), restored on scope exit so the
/// caller's thread is left as it was.
class FlushDenormals {
 public:
  FlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }
  ~FlushDenormals() { _mm_setcsr(saved_); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  unsigned saved_;
};

/// Runs fn(first_packet, end_packet) over `n` rays in packets of kPacket, split over up to
/// kMaxThreads threads. Packet boundaries are fixed by the ray index alone, so results do not
/// depend on the number of threads.
template <class Fn>
void forPackets(std::size_t n, unsigned max_threads, Fn fn) {
  const std::size_t packets = (n + kPacket - 1) / kPacket;
  unsigned threads =
      std::max(1u, std::min({kMaxThreads, max_threads, std::thread::hardware_concurrency()}));
  threads = static_cast<unsigned>(
      std::min<std::size_t>(threads, std::max<std::size_t>(1, n / kMinRaysPerThread)));
  if (threads <= 1) {
    FlushDenormals ftz;
    fn(std::size_t{0}, packets);
    return;
  }
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads; ++k)
    pool.emplace_back([&, k] {
      FlushDenormals ftz;
      fn(packets * k / threads, packets * (k + 1) / threads);
    });
  {
    FlushDenormals ftz;
    fn(std::size_t{0}, packets / threads);
  }
  for (auto& t : pool) t.join();
}

}  // namespace

/// Fills g.uv_from_tangent from the current vertices: for the triangle (p0, p1, p2) with uv
/// (q0, q1, q2), the map J with J (a e1 + b e2) = a dq1 + b dq2, least squares off the plane.
void updateUvJacobians(Geom& g) {
  if (g.uv.empty()) return;
  const std::size_t triangles = g.uv_from_tangent.size();
  for (std::size_t f = 0; f < triangles; ++f) {
    const unsigned* tri = g.indices + 3 * f;
    const auto vtx = [&](unsigned i) {
      return Eigen::Vector3d(g.vertices[3 * i], g.vertices[3 * i + 1], g.vertices[3 * i + 2]);
    };
    const Eigen::Vector3d p0 = vtx(tri[0]), e1 = vtx(tri[1]) - p0, e2 = vtx(tri[2]) - p0;
    const Eigen::Vector2d uv0 = g.uv[tri[0]].cast<double>();
    Eigen::Matrix2d duv;
    duv.col(0) = g.uv[tri[1]].cast<double>() - uv0;
    duv.col(1) = g.uv[tri[2]].cast<double>() - uv0;
    Eigen::Matrix<double, 3, 2> edges;
    edges.col(0) = e1;
    edges.col(1) = e2;
    const Eigen::Matrix2d gram = edges.transpose() * edges;
    if (std::abs(gram.determinant()) <= 1e-30) {
      g.uv_from_tangent[f].setZero();
      continue;
    }
    g.uv_from_tangent[f] = (duv * gram.inverse() * edges.transpose()).cast<float>();
  }
}

// ------------------------------------------------------------------ World::Impl

struct World::Impl {
  SceneDescription scene;
  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;  ///< what rays are cast into
  std::vector<Surface> surfaces;
  std::vector<Geom> geoms;  ///< geometries attached to rtc, indexed by Embree geometry id
  std::vector<std::string> object_names;
  std::size_t triangles = 0;
  double time = 0.0;

  ~Impl() {
    for (Geom& g : geoms)
      if (g.handle != nullptr) rtcReleaseGeometry(g.handle);
    if (rtc != nullptr) rtcReleaseScene(rtc);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  [[noreturn]] void deviceFailed(const std::string& what) const {
    throw std::runtime_error("Embree: " + what + " failed (error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(device))) + ")");
  }

  int surfaceFor(const std::string& material, const std::string& who) {
    for (std::size_t i = 0; i < scene.materials.size(); ++i)
      if (scene.materials[i].name == material) return static_cast<int>(i);
    throw InvalidInput("World: " + who + " uses unknown material '" + material + "'");
  }

  void add(TriangleMesh mesh, std::uint32_t object, int surface, Motion motion, int source,
           const Eigen::Isometry3d& world_from_object) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (g == nullptr) deviceFailed("rtcNewGeometry");
    Geom rec;
    rec.handle = g;
    rec.object = object;
    rec.surface = surface;
    rec.motion = motion;
    rec.source = source;
    rec.vertex_count = mesh.vertices.size();
    if (motion == Motion::Person || motion == Motion::Board) rec.local = mesh.vertices;
    rec.vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                mesh.triangles.size()));
    if (rec.vertices == nullptr || idx == nullptr) deviceFailed("rtcSetNewGeometryBuffer");
    mesh.transform(world_from_object);
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k)
        rec.vertices[3 * i + static_cast<std::size_t>(k)] = mesh.vertices[i][k];
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k)
        idx[3 * i + static_cast<std::size_t>(k)] = mesh.triangles[i][static_cast<std::size_t>(k)];
    rec.indices = idx;
    rec.uv = std::move(mesh.uvs);
    if (surfaces[static_cast<std::size_t>(surface)].kind != Surface::Kind::Uniform &&
        !rec.uv.empty()) {
      rec.uv_from_tangent.resize(mesh.triangles.size());
      updateUvJacobians(rec);
    }
    rtcSetGeometryBuildQuality(
        g, motion == Motion::Static ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_REFIT);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rtc, g);
    rec.id = id;
    triangles += mesh.triangles.size();
    if (id >= geoms.size()) geoms.resize(id + 1);
    geoms[id] = std::move(rec);
  }

  void build() {
    device = rtcNewDevice("verbose=0");
    if (device == nullptr) throw std::runtime_error("Embree: rtcNewDevice failed");
    rtc = rtcNewScene(device);
    // One single-level BVH over everything, built for speed (Embree's LOW quality): on these
    // scenes of a few thousand triangles it traverses as fast as a HIGH-quality one, and a frame
    // in which people or sheets move rebuilds it in about 2 ms. A two-level layout (static
    // geometry instanced beside the movers) refits faster but costs ~20% on every ray.
    rtcSetSceneBuildQuality(rtc, RTC_BUILD_QUALITY_LOW);
    rtcSetSceneFlags(rtc, RTC_SCENE_FLAG_DYNAMIC);

    for (const Material& m : scene.materials) surfaces.push_back(surfaceOf(m));

    for (std::size_t i = 0; i < scene.shapes.size(); ++i) {
      const Shape& s = scene.shapes[i];
      const auto object = static_cast<std::uint32_t>(object_names.size());
      object_names.push_back(s.name);
      const int surface = surfaceFor(s.material, "shape " + s.name);
      TriangleMesh mesh;
      Motion motion = Motion::Static;
      switch (s.kind) {
        case Shape::Kind::Plane:
          mesh = tessellatePlane(s.size.x(), s.size.y());
          break;
        case Shape::Kind::Box:
          mesh = tessellateBox(s.size);
          break;
        case Shape::Kind::Cylinder:
          mesh = tessellateCylinder(s.size.x(), s.size.y());
          break;
        case Shape::Kind::Sphere:
          mesh = tessellateSphere(s.size.x());
          break;
        case Shape::Kind::Mesh:
          mesh = loadMeshFile(s.mesh_path, s.mesh_scale);
          break;
        case Shape::Kind::Sheet:
          mesh = tessellateSheet(s, 0.0);
          motion = Motion::Sheet;
          break;
      }
      add(std::move(mesh), object, surface, motion, static_cast<int>(i), s.world_from_object);
    }
    const Eigen::Vector3d up = scene.truth.world_up.normalized();
    for (std::size_t i = 0; i < scene.people.size(); ++i) {
      const Person& p = scene.people[i];
      const auto object = static_cast<std::uint32_t>(object_names.size());
      object_names.push_back(p.name);
      const int surface = surfaceFor(p.material, "person " + p.name);
      add(tessellatePerson(p, up), object, surface, Motion::Person, static_cast<int>(i),
          personAt(p, 0.0));
    }
    for (std::size_t i = 0; i < scene.boards.size(); ++i) {
      const Board& b = scene.boards[i];
      const auto object = static_cast<std::uint32_t>(object_names.size());
      object_names.push_back(b.name);
      Surface print;
      print.kind = Surface::Kind::Board;
      print.a = b.white;
      print.b = b.black;
      print.square = b.square;
      print.x0 = -b.square;
      print.x1 = b.cols * b.square;
      print.y0 = -b.square;
      print.y1 = b.rows * b.square;
      if (!b.print_offsets.empty()) print.print = std::make_shared<const Board>(b);
      surfaces.push_back(print);
      const int print_surface = static_cast<int>(surfaces.size() - 1);
      Surface plate;
      plate.a = b.white;
      surfaces.push_back(plate);
      const int plate_surface = static_cast<int>(surfaces.size() - 1);
      const Eigen::Isometry3d pose =
          b.poses.empty() ? Eigen::Isometry3d::Identity()
                          : b.poses[static_cast<std::size_t>(std::max(b.active_pose, 0))];
      add(tessellateBoardFace(b), object, print_surface, Motion::Board, static_cast<int>(i), pose);
      add(tessellateBoardPlate(b), object, plate_surface, Motion::Board, static_cast<int>(i), pose);
      if (b.active_pose < 0 || b.poses.empty()) showBoard(static_cast<int>(i), false);
    }
    rtcCommitScene(rtc);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) deviceFailed("building the scene");
  }

  void showBoard(int board, bool visible) {
    for (Geom& g : geoms)
      if (g.motion == Motion::Board && g.source == board) {
        if (visible)
          rtcEnableGeometry(g.handle);
        else
          rtcDisableGeometry(g.handle);
      }
  }

  void writeVertices(Geom& g, const std::vector<Eigen::Vector3f>& world) {
    for (std::size_t i = 0; i < world.size() && i < g.vertex_count; ++i)
      for (int k = 0; k < 3; ++k) g.vertices[3 * i + static_cast<std::size_t>(k)] = world[i][k];
    updateUvJacobians(g);
    rtcUpdateGeometryBuffer(g.handle, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(g.handle);
  }

  /// Where a person's rest mesh goes at time t: a shaped body turns to face the rear camera (a
  /// user watching the projection faces the rig); a plain one (rotationally symmetric) only moves.
  Eigen::Isometry3d personAt(const Person& p, double t) const {
    if (p.shaped)
      return personPose(p, t, scene.truth.world_up, scene.truth.world_from_rear.translation());
    Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
    at.translation() = personFloorPosition(p, t);
    return at;
  }

  void setTime(double t) {
    time = t;
    bool changed = false;
    std::vector<Eigen::Vector3f> world;
    for (Geom& g : geoms) {
      if (g.motion == Motion::Person) {
        const Eigen::Isometry3f at =
            personAt(scene.people[static_cast<std::size_t>(g.source)], t).cast<float>();
        world.resize(g.local.size());
        for (std::size_t i = 0; i < g.local.size(); ++i) world[i] = at * g.local[i];
      } else if (g.motion == Motion::Sheet) {
        const Shape& s = scene.shapes[static_cast<std::size_t>(g.source)];
        sheetVertices(s, t, world);
        const Eigen::Isometry3f w = s.world_from_object.cast<float>();
        for (auto& v : world) v = w * v;
      } else {
        continue;
      }
      writeVertices(g, world);
      changed = true;
    }
    if (changed) rtcCommitScene(rtc);
  }

  void setBoardPose(int board, int pose) {
    if (board < 0 || board >= static_cast<int>(scene.boards.size()))
      throw InvalidInput("World::setBoardPose: no board " + std::to_string(board));
    Board& b = scene.boards[static_cast<std::size_t>(board)];
    if (pose < -1 || pose >= static_cast<int>(b.poses.size()))
      throw InvalidInput("World::setBoardPose: board " + b.name + " has no pose " +
                         std::to_string(pose));
    b.active_pose = pose;
    if (pose >= 0) {
      const Eigen::Isometry3f w = b.poses[static_cast<std::size_t>(pose)].cast<float>();
      std::vector<Eigen::Vector3f> world;
      for (Geom& g : geoms)
        if (g.motion == Motion::Board && g.source == board) {
          world.resize(g.local.size());
          for (std::size_t i = 0; i < g.local.size(); ++i) world[i] = w * g.local[i];
          writeVertices(g, world);
        }
    }
    showBoard(board, pose >= 0);
    rtcCommitScene(rtc);
  }

  /// Albedo at a hit, filtered over the pixel footprint for printed patterns.
  Eigen::Vector3f albedoAt(const Geom& g, unsigned prim, float bu, float bv, const Ray& ray,
                           float t, const Eigen::Vector3f& n) const {
    const Surface& surf = surfaces[static_cast<std::size_t>(g.surface)];
    if (surf.kind == Surface::Kind::Uniform || g.uv_from_tangent.empty()) return surf.a;
    const unsigned* tri = g.indices + 3 * prim;
    const Eigen::Vector2d uv0 = g.uv[tri[0]].cast<double>();
    const Eigen::Vector2d uv = uv0 + static_cast<double>(bu) * (g.uv[tri[1]].cast<double>() - uv0) +
                               static_cast<double>(bv) * (g.uv[tri[2]].cast<double>() - uv0);
    double wu = 0.0, wv = 0.0;
    const float dir_norm = ray.direction.norm();
    if (ray.spread > 0.0f && dir_norm > 0.0f) {
      // Pixel footprint: width s across the ray, s / cos(incidence) along the ray's trace on the
      // surface; mapped into uv through the triangle's (affine) uv parametrisation.
      const Eigen::Vector3f d = ray.direction / dir_norm;
      const float s = t * dir_norm * ray.spread;
      const float cos_d = d.dot(n);
      const float cos_i = std::max(std::abs(cos_d), 0.05f);
      Eigen::Vector3f along = d - cos_d * n;
      const float along_norm = along.norm();
      const Eigen::Matrix<float, 2, 3>& to_uv = g.uv_from_tangent[prim];
      if (along_norm > 1e-6f) {
        along /= along_norm;
      } else {
        // Head-on: any direction in the plane will do.
        along = n.unitOrthogonal();
      }
      const Eigen::Vector3f across = n.cross(along);
      const Eigen::Vector2f major = to_uv * along * (s / cos_i), minor = to_uv * across * s;
      wu = static_cast<double>(std::sqrt(major.x() * major.x() + minor.x() * minor.x()));
      wv = static_cast<double>(std::sqrt(major.y() * major.y() + minor.y() * minor.y()));
    }
    return filteredAlbedo(surf, uv.x(), uv.y(), wu, wv);
  }

  void intersectPackets(const Ray* rays, Hit* hits, std::size_t n, std::size_t first,
                        std::size_t end, bool with_albedo) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    // Sensor rays: a packet is 16 neighbouring pixels of one camera, as coherent as rays get.
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kPacket];
    for (int i = 0; i < kPacket; ++i) {  // what Embree reads but never writes
      rh.ray.time[i] = 0.0f;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = static_cast<unsigned>(i);
      rh.ray.flags[i] = 0;
    }
    for (std::size_t p = first; p < end; ++p) {
      const std::size_t base = p * kPacket;
      const int m = static_cast<int>(std::min<std::size_t>(kPacket, n - base));
      for (int i = 0; i < kPacket; ++i) {
        if (i >= m) {
          valid[i] = 0;
          continue;
        }
        const Ray& r = rays[base + static_cast<std::size_t>(i)];
        valid[i] = -1;
        rh.ray.org_x[i] = r.origin.x();
        rh.ray.org_y[i] = r.origin.y();
        rh.ray.org_z[i] = r.origin.z();
        rh.ray.dir_x[i] = r.direction.x();
        rh.ray.dir_y[i] = r.direction.y();
        rh.ray.dir_z[i] = r.direction.z();
        rh.ray.tnear[i] = r.tnear;
        rh.ray.tfar[i] = r.tfar;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, rtc, &ctx, &rh);
      for (int i = 0; i < m; ++i) {
        const Ray& r = rays[base + static_cast<std::size_t>(i)];
        Hit& h = hits[base + static_cast<std::size_t>(i)];
        const unsigned id = rh.hit.geomID[i];
        if (id == RTC_INVALID_GEOMETRY_ID) {
          h = Hit{};
          continue;
        }
        const Geom& g = geoms[id];
        h.valid = true;
        h.t = rh.ray.tfar[i];
        h.point = r.origin + h.t * r.direction;
        Eigen::Vector3f ng(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
        ng.normalize();
        if (ng.dot(r.direction) > 0.0f) ng = -ng;
        h.normal = ng;
        h.object = g.object;
        h.albedo = with_albedo ? albedoAt(g, rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], r, h.t, ng)
                               : Eigen::Vector3f::Zero();
      }
    }
  }

  void occludedPackets(const Ray* rays, std::uint8_t* blocked, std::size_t n, std::size_t first,
                       std::size_t end) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    // Shadow rays of neighbouring pixels towards one projector: coherent too.
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRay16 ray;
    alignas(64) int valid[kPacket];
    for (int i = 0; i < kPacket; ++i) {
      ray.time[i] = 0.0f;
      ray.mask[i] = 0xFFFFFFFFu;
      ray.id[i] = static_cast<unsigned>(i);
      ray.flags[i] = 0;
    }
    for (std::size_t p = first; p < end; ++p) {
      const std::size_t base = p * kPacket;
      const int m = static_cast<int>(std::min<std::size_t>(kPacket, n - base));
      for (int i = 0; i < kPacket; ++i) {
        if (i >= m) {
          valid[i] = 0;
          continue;
        }
        const Ray& r = rays[base + static_cast<std::size_t>(i)];
        valid[i] = -1;
        ray.org_x[i] = r.origin.x();
        ray.org_y[i] = r.origin.y();
        ray.org_z[i] = r.origin.z();
        ray.dir_x[i] = r.direction.x();
        ray.dir_y[i] = r.direction.y();
        ray.dir_z[i] = r.direction.z();
        ray.tnear[i] = r.tnear;
        ray.tfar[i] = r.tfar;
      }
      rtcOccluded16(valid, rtc, &ctx, &ray);
      for (int i = 0; i < m; ++i)
        blocked[base + static_cast<std::size_t>(i)] =
            ray.tfar[i] == -std::numeric_limits<float>::infinity() ? 1 : 0;
    }
  }
};

// ------------------------------------------------------------------ World

World::World(const SceneDescription& scene) : impl_(std::make_unique<Impl>()) {
  impl_->scene = scene;
  impl_->build();
}

World::~World() = default;

void World::setTime(double t) {
  impl_->setTime(t);
}
double World::time() const {
  return impl_->time;
}
void World::setBoardPose(int board, int pose) {
  impl_->setBoardPose(board, pose);
}

void World::intersect(const Ray* rays, Hit* hits, std::size_t n, unsigned max_threads) const {
  if (n == 0) return;
  const Impl& im = *impl_;
  forPackets(n, max_threads, [&](std::size_t first, std::size_t end) {
    im.intersectPackets(rays, hits, n, first, end, true);
  });
}

void World::intersectGeometry(const Ray* rays, Hit* hits, std::size_t n,
                              unsigned max_threads) const {
  if (n == 0) return;
  const Impl& im = *impl_;
  forPackets(n, max_threads, [&](std::size_t first, std::size_t end) {
    im.intersectPackets(rays, hits, n, first, end, false);
  });
}

void World::occluded(const Ray* rays, std::uint8_t* blocked, std::size_t n,
                     unsigned max_threads) const {
  if (n == 0) return;
  const Impl& im = *impl_;
  forPackets(n, max_threads, [&](std::size_t first, std::size_t end) {
    im.occludedPackets(rays, blocked, n, first, end);
  });
}

const SceneDescription& World::scene() const {
  return impl_->scene;
}
const std::vector<std::string>& World::objectNames() const {
  return impl_->object_names;
}
std::size_t World::triangleCount() const {
  return impl_->triangles;
}

}  // namespace air::sim
