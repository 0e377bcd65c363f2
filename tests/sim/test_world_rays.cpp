// Ray hits against analytic answers: planes, boxes, spheres, cylinders, mesh files, checker and
// image albedo, occlusion, and determinism across thread splits.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

using namespace air::sim;

namespace {

// Tessellation aims at 0.2 mm (kFacetTolerance in tessellation.hpp); the brief's bound is 0.5 mm.
// Hits must lie within 0.25 mm of the true surface: 0.2 mm facets + float32 rounding (< 1 um at
// these distances) + the approximation of the sphere bound (r d^2 / 4) to second order.
constexpr double kFacetTol = 0.25e-3;

Material uniform(const std::string& name, float a) {
  Material m;
  m.name = name;
  m.albedo = Eigen::Vector3f::Constant(a);
  return m;
}

SceneDescription emptyScene() {
  SceneDescription s;
  s.name = "test";
  s.materials.push_back(uniform("grey", 0.5f));
  return s;
}

Shape shape(Shape::Kind kind, const Eigen::Vector3d& size, const Eigen::Vector3d& position,
            const Eigen::Vector3d& rotation_deg = Eigen::Vector3d::Zero(),
            const std::string& material = "grey") {
  Shape s;
  s.kind = kind;
  s.name = "s";
  s.size = size;
  s.world_from_object.linear() = air::rotationFromEulerDegrees(rotation_deg);
  s.world_from_object.translation() = position;
  s.material = material;
  return s;
}

Hit cast(const World& w, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir,
         float spread = 0.0f) {
  Ray r;
  r.origin = origin;
  r.direction = dir;
  r.spread = spread;
  Hit h;
  w.intersect(&r, &h, 1);
  return h;
}

}  // namespace

TEST(WorldRays, PlaneDistanceAndNormal) {
  SceneDescription s = emptyScene();
  s.shapes.push_back(shape(Shape::Kind::Plane, {4, 3, 0}, {0.2, -0.1, 2.0}, {0, 30, 0}));
  const World w(s);
  const Eigen::Vector3d n = s.shapes[0].world_from_object.linear().col(2);
  const Eigen::Vector3d p0 = s.shapes[0].world_from_object.translation();
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, -0.2, 1), Eigen::Vector3d(-0.4, 0.3, 2.0)}) {
    const Hit h = cast(w, Eigen::Vector3f::Zero(), d.cast<float>());
    ASSERT_TRUE(h.valid);
    const double t = p0.dot(n) / d.dot(n);  // t in units of |d|
    EXPECT_NEAR(h.t, t, 2e-6 * t);          // float32 intersection: relative 1e-6
    EXPECT_NEAR(std::abs(h.normal.cast<double>().dot(n)), 1.0, 1e-6);
    EXPECT_LT(h.normal.dot(d.cast<float>()), 0.0f);  // faces the ray origin
    EXPECT_NEAR((h.point.cast<double>() - t * d).norm(), 0.0, 1e-5);
    EXPECT_EQ(w.objectNames()[h.object], "s");
  }
  // Outside the finite rectangle: nothing.
  EXPECT_FALSE(cast(w, Eigen::Vector3f::Zero(), Eigen::Vector3f(3.0f, 0.0f, 1.0f)).valid);
}

TEST(WorldRays, BoxFaceAgainstSlabIntersection) {
  SceneDescription s = emptyScene();
  const Eigen::Vector3d size(0.4, 0.6, 0.8);
  s.shapes.push_back(shape(Shape::Kind::Box, size, {0.1, -0.1, 1.5}, {10, 25, -5}));
  const World w(s);
  const Eigen::Isometry3d obj_from_world = s.shapes[0].world_from_object.inverse();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  int hits = 0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d d = (Eigen::Vector3d(0.1 + u(rng), -0.1 + u(rng), 1.5)).normalized();
    // Slab method in the box frame.
    const Eigen::Vector3d o = obj_from_world.translation(), dl = obj_from_world.linear() * d;
    double t0 = 0, t1 = 1e9;
    int axis = -1;
    for (int a = 0; a < 3; ++a) {
      double ta = (-0.5 * size[a] - o[a]) / dl[a], tb = (0.5 * size[a] - o[a]) / dl[a];
      if (ta > tb) std::swap(ta, tb);
      if (ta > t0) {
        t0 = ta;
        axis = a;
      }
      t1 = std::min(t1, tb);
    }
    const Hit h = cast(w, Eigen::Vector3f::Zero(), d.cast<float>());
    if (t0 > t1) {
      EXPECT_FALSE(h.valid);
      continue;
    }
    ++hits;
    ASSERT_TRUE(h.valid);
    EXPECT_NEAR(h.t, t0, 1e-5);  // planar faces are exact; float32 rounding at 1.5 m
    const Eigen::Vector3d face_normal = s.shapes[0].world_from_object.linear().col(axis);
    EXPECT_NEAR(std::abs(h.normal.cast<double>().dot(face_normal)), 1.0, 1e-5);
  }
  EXPECT_GT(hits, 100);
}

TEST(WorldRays, SphereRadiusWithinFacetTolerance) {
  SceneDescription s = emptyScene();
  const Eigen::Vector3d c(0.2, 0.1, 2.0);
  const double r = 0.3;
  s.shapes.push_back(shape(Shape::Kind::Sphere, Eigen::Vector3d::Constant(r), c));
  const World w(s);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.95, 0.95);
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d target = c + r * Eigen::Vector3d(u(rng), u(rng), -0.2);
    const Eigen::Vector3d d = target.normalized();
    const double b = d.dot(c), disc = b * b - (c.squaredNorm() - r * r);
    if (disc <= 0.0) continue;
    const Hit h = cast(w, Eigen::Vector3f::Zero(), d.cast<float>());
    ASSERT_TRUE(h.valid);
    const Eigen::Vector3d p = h.point.cast<double>();
    worst = std::max(worst, std::abs((p - c).norm() - r));
    // Facet normals deviate from the true one by at most about one facet's angle (~3 deg here).
    EXPECT_GT(h.normal.cast<double>().dot((p - c).normalized()), std::cos(air::degToRad(4.0)));
  }
  EXPECT_LT(worst, kFacetTol);
  EXPECT_GT(worst, 0.0);  // it is a tessellation, not exact: the test would see a regression
}

TEST(WorldRays, CylinderRadiusAndCaps) {
  SceneDescription s = emptyScene();
  const double r = 0.4, height = 1.0;
  s.shapes.push_back(shape(Shape::Kind::Cylinder, {r, height, 0}, {0.1, 0.0, 2.0}));
  const World w(s);
  const Eigen::Vector3d c(0.1, 0.0, 2.0);
  double worst = 0.0;
  for (int k = -20; k <= 20; ++k) {
    const Eigen::Vector3d d = Eigen::Vector3d(0.1 + 0.019 * k, 0.3 * std::sin(k), 2.0).normalized();
    const Hit h = cast(w, Eigen::Vector3f::Zero(), d.cast<float>());
    ASSERT_TRUE(h.valid);
    const Eigen::Vector3d p = h.point.cast<double>() - c;
    worst = std::max(worst, std::abs(std::hypot(p.x(), p.z()) - r));
    EXPECT_NEAR(std::abs(h.normal.y()), 0.0f, 1e-5f);  // side normals are horizontal
  }
  EXPECT_LT(worst, kFacetTol);
  // The top cap, seen from above: a flat disc at y = -height / 2.
  const Hit top = cast(w, Eigen::Vector3f(0.1f, -2.0f, 2.05f), Eigen::Vector3f(0, 1, 0));
  ASSERT_TRUE(top.valid);
  EXPECT_NEAR(top.point.y(), -0.5 * height, 1e-5);
  EXPECT_NEAR(top.normal.y(), -1.0f, 1e-5f);
}

TEST(WorldRays, CheckerAlbedoAtKnownPoints) {
  SceneDescription s = emptyScene();
  Material m;
  m.name = "check";
  m.pattern = Material::Pattern::Checker;
  m.albedo = Eigen::Vector3f(0.9f, 0.8f, 0.7f);
  m.albedo2 = Eigen::Vector3f(0.1f, 0.2f, 0.3f);
  m.square = 0.1f;
  s.materials.push_back(m);
  // 2 x 2 m plane at z = 2: uv = (x + 1, y + 1) metres.
  s.shapes.push_back(shape(Shape::Kind::Plane, {2, 2, 0}, {0, 0, 2}, {0, 0, 0}, "check"));
  const World w(s);
  const auto at = [&](double x, double y, float spread) {
    return cast(w, Eigen::Vector3f::Zero(), Eigen::Vector3f(float(x / 2), float(y / 2), 1.0f),
                spread)
        .albedo;
  };
  // Cell (10, 10) (u = 1.05, v = 1.05) is even: albedo; (11, 10) odd: albedo2.
  EXPECT_TRUE(at(0.05, 0.05, 0).isApprox(m.albedo, 1e-6f));
  EXPECT_TRUE(at(0.15, 0.05, 0).isApprox(m.albedo2, 1e-6f));
  EXPECT_TRUE(at(-0.05, 0.05, 0).isApprox(m.albedo2, 1e-6f));
  EXPECT_TRUE(at(-0.05, -0.05, 0).isApprox(m.albedo, 1e-6f));
  // Filtered, well inside a square (footprint 1 cm): the pure colour.
  EXPECT_TRUE(at(0.05, 0.05, 0.005f).isApprox(m.albedo, 1e-5f));
  // Filtered, centred on a vertical edge (x = 0.1): half and half (a symmetric filter).
  const Eigen::Vector3f mid = 0.5f * (m.albedo + m.albedo2);
  // Tolerance 3e-3: the footprint is 2 cm x |d| / cos(incidence), 0.3 % wider than 2 cm here.
  EXPECT_LT((at(0.1, 0.05, 0.01f) - mid).norm(), 3e-3f);
  // 5 mm right of the edge: the filter is a tent of half-width = footprint (2 cm), whose mass
  // left of the edge is (15 / 20)^2 / 2 = 0.28125.
  const Eigen::Vector3f off = 0.71875f * m.albedo2 + 0.28125f * m.albedo;
  EXPECT_LT((at(0.105, 0.05, 0.01f) - off).norm(), 3e-3f);
  // A footprint covering many squares averages to the mean colour.
  // 0.8 m footprint = 4 periods of the 0.1 m squares: the filter averages them exactly.
  EXPECT_LT((at(0.0, 0.0, 0.4f) - mid).norm(), 1e-4f);
}

TEST(WorldRays, ImageTextureSamplesTexels) {
  SceneDescription s = emptyScene();
  Material m;
  m.name = "img";
  m.pattern = Material::Pattern::Image;
  m.image = cv::Mat(2, 4, CV_32FC3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) m.image.at<cv::Vec3f>(y, x) = cv::Vec3f(0.1f * x, 0.5f * y, 0.3f);
  m.image_size = Eigen::Vector2f(0.4f, 0.2f);  // 0.1 m texels
  s.materials.push_back(m);
  s.shapes.push_back(shape(Shape::Kind::Plane, {0.4, 0.2, 0}, {0, 0, 1}, {0, 0, 0}, "img"));
  const World w(s);
  // Texel (x=2, y=1) has its centre at uv (0.25, 0.15) = plane (0.05, 0.05).
  const Hit h = cast(w, Eigen::Vector3f::Zero(), Eigen::Vector3f(0.05f, 0.05f, 1.0f));
  ASSERT_TRUE(h.valid);
  EXPECT_LT((h.albedo - Eigen::Vector3f(0.2f, 0.5f, 0.3f)).norm(), 1e-4f);
  // Halfway between texel centres (x=1 and x=2): bilinear average.
  const Hit mid = cast(w, Eigen::Vector3f::Zero(), Eigen::Vector3f(0.0f, 0.05f, 1.0f));
  EXPECT_LT((mid.albedo - Eigen::Vector3f(0.15f, 0.5f, 0.3f)).norm(), 1e-4f);
}

TEST(WorldRays, ShippedImageIsLinearised) {
  // The poster PNG is sRGB; the material holds linear values: sRGB 0.5 -> linear ~0.214.
  const SceneDescription s = loadScene("living_room");
  const Material* m = s.findMaterial("poster");
  ASSERT_NE(m, nullptr);
  const cv::Mat bgr = cv::imread(m->image_path, cv::IMREAD_COLOR);
  ASSERT_FALSE(bgr.empty());
  const cv::Vec3b in = bgr.at<cv::Vec3b>(10, 20);
  const cv::Vec3f out = m->image.at<cv::Vec3f>(10, 20);
  const auto lin = [](double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  EXPECT_NEAR(out[0], lin(in[2] / 255.0), 1e-5);  // RGB order in the material
  EXPECT_NEAR(out[2], lin(in[0] / 255.0), 1e-5);
}

TEST(WorldRays, OccludedAgreesWithIntersect) {
  const SceneDescription s = loadScene("eval_complex_1");
  const World w(s);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.6f, 0.6f);
  std::vector<Ray> rays(5000);
  for (auto& r : rays) {
    r.direction = Eigen::Vector3f(u(rng), u(rng), 1.0f);
    r.tfar = 1.2f + 0.5f * u(rng);
  }
  std::vector<Hit> hits(rays.size());
  std::vector<std::uint8_t> blocked(rays.size());
  w.intersect(rays.data(), hits.data(), rays.size());
  w.occluded(rays.data(), blocked.data(), rays.size());
  int n_blocked = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(blocked[i] != 0, hits[i].valid) << i;
    n_blocked += blocked[i];
  }
  EXPECT_GT(n_blocked, 100);
  EXPECT_LT(n_blocked, 4900);
}

TEST(WorldRays, ResultsDoNotDependOnTheThreadSplit) {
  // One big call (split over threads) and two calls split at a packet boundary must agree bit
  // for bit; single-ray calls agree to float rounding.
  const SceneDescription s = loadScene("living_room");
  const World w(s);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Ray> rays(20000);
  for (auto& r : rays) {
    r.direction = Eigen::Vector3f(u(rng), u(rng), u(rng));
    r.spread = 0.002f;
  }
  std::vector<Hit> a(rays.size()), b(rays.size());
  w.intersect(rays.data(), a.data(), rays.size());
  w.intersect(rays.data(), b.data(), 8192);
  w.intersect(rays.data() + 8192, b.data() + 8192, rays.size() - 8192);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(a[i].valid, b[i].valid);
    EXPECT_EQ(std::memcmp(&a[i].t, &b[i].t, sizeof(float)), 0);
    EXPECT_EQ(a[i].albedo, b[i].albedo);
    EXPECT_EQ(a[i].object, b[i].object);
  }
  for (std::size_t i = 0; i < 500; ++i) {
    Hit h;
    w.intersect(&rays[i], &h, 1);
    ASSERT_EQ(h.valid, a[i].valid);
    if (h.valid) {
      EXPECT_NEAR(h.t, a[i].t, 1e-5f * a[i].t);
    }
  }
}

namespace {

void writeCube(const std::filesystem::path& p) {
  // A 0.5 m cube centred at the origin, in each format.
  const double s = 0.25;
  const double v[8][3] = {{-s, -s, -s}, {s, -s, -s}, {s, s, -s}, {-s, s, -s},
                          {-s, -s, s},  {s, -s, s},  {s, s, s},  {-s, s, s}};
  const int q[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                       {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 5, 6, 2}};
  std::ofstream f(p);
  const std::string ext = p.extension().string();
  if (ext == ".obj") {
    for (const auto& x : v) f << "v " << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
    for (const auto& f4 : q)
      f << "f " << f4[0] + 1 << ' ' << f4[1] + 1 << ' ' << f4[2] + 1 << ' ' << f4[3] + 1 << '\n';
  } else if (ext == ".ply") {
    f << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty "
         "float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& x : v) f << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
    for (const auto& f4 : q)
      f << "4 " << f4[0] << ' ' << f4[1] << ' ' << f4[2] << ' ' << f4[3] << '\n';
  } else {
    f << "solid cube\n";
    for (const auto& f4 : q)
      for (const auto& tri :
           {std::array<int, 3>{f4[0], f4[1], f4[2]}, std::array<int, 3>{f4[0], f4[2], f4[3]}}) {
        f << "facet normal 0 0 0\nouter loop\n";
        for (int k : tri) f << "vertex " << v[k][0] << ' ' << v[k][1] << ' ' << v[k][2] << '\n';
        f << "endloop\nendfacet\n";
      }
    f << "endsolid cube\n";
  }
}

}  // namespace

TEST(WorldRays, MeshFilesInEachFormat) {
  const auto dir = std::filesystem::temp_directory_path() / "air_world_meshes";
  std::filesystem::create_directories(dir);
  for (const std::string ext : {".obj", ".stl", ".ply"}) {
    SCOPED_TRACE(ext);
    const auto path = dir / ("cube" + ext);
    writeCube(path);
    SceneDescription s = emptyScene();
    Shape m = shape(Shape::Kind::Mesh, Eigen::Vector3d::Ones(), {0, 0, 2}, {0, 0, 0});
    m.mesh_path = path.string();
    m.mesh_scale = 2.0;  // a 1 m cube
    s.shapes.push_back(m);
    const World w(s);
    EXPECT_EQ(w.triangleCount(), 12u);
    const Hit h = cast(w, Eigen::Vector3f::Zero(), Eigen::Vector3f(0.1f, 0.2f, 1.0f));
    ASSERT_TRUE(h.valid);
    EXPECT_NEAR(h.t, 1.5f, 1e-5f);  // front face at z = 2 - 0.5
    EXPECT_NEAR(h.normal.z(), -1.0f, 1e-5f);
  }
  std::filesystem::remove_all(dir);
}
