// The panorama sphere: the texture coordinate seen along a direction from the eye is the
// documented (longitude, latitude) — found render-free by casting the ray at the mesh and
// interpolating its uv — including near the poles and on both sides of the seam; winding,
// triangle extents, the rotation options and the image loading errors.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "content/panorama_content.hpp"
#include "content_test_util.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {
namespace {

const Eigen::Vector3d kUp = Eigen::Vector3d(0.05, -1.0, 0.02).normalized();  // a tilted up

cv::Mat testImage() {
  return cv::Mat(256, 512, CV_8UC3, cv::Scalar(10, 20, 30));
}

/// The (u, v) the mesh shows along `dir` from the eye.
Eigen::Vector2d uvAlong(const ContentMesh& mesh, const Eigen::Vector3d& eye,
                        const Eigen::Vector3d& dir) {
  const auto hit = test::castRay(mesh, eye, dir.normalized());
  EXPECT_TRUE(hit.has_value()) << "the sphere has a hole along " << dir.transpose();
  if (!hit) return Eigen::Vector2d::Constant(-1.0);
  return test::interpolate(mesh.uv, mesh.triangles[static_cast<std::size_t>(hit->triangle)],
                           hit->barycentric)
      .cast<double>();
}

/// The direction the documented mapping gives to (u, v).
Eigen::Vector3d directionOfUv(const Eigen::Vector2d& uv, const Eigen::Matrix3d& m) {
  return panoramaDirection((uv.x() - 0.5) * 2.0 * kPi, (0.5 - uv.y()) * kPi, m);
}

TEST(Panorama, MappingConventions) {
  const Eigen::Vector3d up(0, -1, 0);
  const Eigen::Matrix3d m = worldFromPanorama(up, {});
  // Straight ahead is world +z, longitude 0; +x (right) is +90; up is latitude +90.
  EXPECT_LT(panoramaLonLat({0, 0, 1}, m).norm(), 1e-12);
  EXPECT_LT((panoramaLonLat({1, 0, 0}, m) - Eigen::Vector2d(0.5 * kPi, 0)).norm(), 1e-12);
  EXPECT_LT((panoramaLonLat({-1, 0, 0}, m) - Eigen::Vector2d(-0.5 * kPi, 0)).norm(), 1e-12);
  EXPECT_NEAR(panoramaLonLat({0, -1, 0}, m).y(), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(std::abs(panoramaLonLat({0, 0, -1}, m).x()), kPi, 1e-12);
  EXPECT_LT((panoramaUv(0, 0) - Eigen::Vector2d(0.5, 0.5)).norm(), 1e-15);
  EXPECT_LT((panoramaUv(kPi, 0.5 * kPi) - Eigen::Vector2d(1.0, 0.0)).norm(), 1e-15);

  // yaw: the longitude seen straight ahead; pitch: the latitude seen straight ahead.
  PanoramaOptions o;
  o.yaw_rad = degToRad(40);
  o.pitch_rad = degToRad(15);
  const Eigen::Matrix3d r = worldFromPanorama(up, o);
  EXPECT_LT((panoramaLonLat({0, 0, 1}, r) - Eigen::Vector2d(o.yaw_rad, o.pitch_rad)).norm(), 1e-12);
  // Up stays on the meridian behind what is seen ahead: lat 90 - pitch, lon yaw + 180.
  const Eigen::Vector2d zen = panoramaLonLat({0, -1, 0}, r);
  EXPECT_NEAR(zen.y(), 0.5 * kPi - o.pitch_rad, 1e-12);
  EXPECT_NEAR(std::remainder(zen.x() - o.yaw_rad - kPi, 2 * kPi), 0.0, 1e-12);
  // Round trip through the direction.
  for (double lon : {-3.0, -1.0, 0.2, 2.5})
    for (double lat : {-1.4, -0.3, 0.0, 0.9, 1.5}) {
      const Eigen::Vector2d ll = panoramaLonLat(panoramaDirection(lon, lat, r), r);
      EXPECT_NEAR(ll.x(), lon, 1e-12);
      EXPECT_NEAR(ll.y(), lat, 1e-12);
    }
  EXPECT_THROW(worldFromPanorama(Eigen::Vector3d(0, 0, 1), {}), InvalidInput);
  EXPECT_THROW(worldFromPanorama(Eigen::Vector3d(0, -2, 0), {}), InvalidInput);
}

TEST(Panorama, TextureCoordinateAlongADirectionIsItsLonLat) {
  const PanoramaContent pano(testImage());
  const Eigen::Vector3d eye(0.3, -0.2, 0.5);
  PanoramaOptions o;
  o.yaw_rad = degToRad(30);
  o.pitch_rad = degToRad(10);
  const ContentScene scene = pano.scene(eye, kUp, o);
  ASSERT_EQ(scene.meshes.size(), 1U);
  const ContentMesh& mesh = scene.meshes[0];
  ASSERT_EQ(mesh.uv.size(), mesh.positions.size());
  EXPECT_EQ(mesh.texture, 0);
  const Eigen::Matrix3d m = worldFromPanorama(kUp, o);

  // A triangle spans 2.8 x 2.8 deg; uv interpolated linearly on the flat triangle (as a
  // perspective-correct renderer does) departs from the sphere's (lon, lat) by under 1e-4 in u
  // and v (0.2 px of a 2048-wide image) up to 45 deg latitude. Nearer the poles the u error
  // grows with tan(lat) while the angle it stands for shrinks with cos(lat): checked below as
  // angles.
  const double lats[] = {0.0, 0.4, -0.7, degToRad(45), degToRad(-45)};
  const double lons[] = {0.0, 0.5, -2.0, 3.0, degToRad(179.9), degToRad(-179.9)};
  for (double lat : lats)
    for (double lon : lons) {
      const Eigen::Vector2d uv = uvAlong(mesh, eye, panoramaDirection(lon, lat, m));
      const Eigen::Vector2d expected = panoramaUv(lon, lat);
      EXPECT_NEAR(uv.x(), expected.x(), 1e-4)
          << "lon " << radToDeg(lon) << " lat " << radToDeg(lat);
      EXPECT_NEAR(uv.y(), expected.y(), 1e-4)
          << "lon " << radToDeg(lon) << " lat " << radToDeg(lat);
    }
  // Either side of the seam: u near 1 just before +180 and near 0 just after -180, never the
  // ~0.5 a triangle spanning the seam would interpolate.
  EXPECT_GT(uvAlong(mesh, eye, panoramaDirection(degToRad(179.99), 0.3, m)).x(), 0.999);
  EXPECT_LT(uvAlong(mesh, eye, panoramaDirection(degToRad(-179.99), 0.3, m)).x(), 0.001);

  // Near and at the poles longitude loses meaning; what counts is the direction the texel
  // shows. In the polar caps (within 2.8 deg of a pole) the uv is off by up to half a segment
  // in longitude, on a circle of radius sin(2.8 deg): 0.5 * 0.049 * 0.049 rad = 1.2e-3 rad.
  // Elsewhere the error is ~1e-4 rad. 2e-3 rad = 0.11 deg, under a texel of the demo (0.18 deg).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::Vector3d> dirs = {panoramaDirection(0.3, degToRad(89.0), m),
                                       panoramaDirection(1.0, degToRad(80.0), m),
                                       panoramaDirection(3.1, degToRad(-85.0), m),
                                       panoramaDirection(-2.0, degToRad(-89.5), m),
                                       panoramaDirection(0.0, 0.5 * kPi, m),
                                       panoramaDirection(0.0, -0.5 * kPi, m),
                                       kUp,
                                       -kUp};
  for (int i = 0; i < 200; ++i) dirs.emplace_back(unit(rng), unit(rng), unit(rng));
  double worst = 0.0;
  for (const Eigen::Vector3d& d : dirs) {
    if (d.norm() < 0.1) continue;
    const Eigen::Vector3d seen = directionOfUv(uvAlong(mesh, eye, d), m);
    worst = std::max(worst, std::acos(std::clamp(seen.dot(d.normalized()), -1.0, 1.0)));
  }
  EXPECT_LT(worst, 2e-3);
}

TEST(Panorama, SphereAroundTheEyeFacingInwardsWithoutStretchedTriangles) {
  const PanoramaContent pano(testImage());
  const Eigen::Vector3d eye(-0.4, 0.1, 1.2);
  PanoramaOptions o;
  o.radius_m = 7.5;
  o.longitude_segments = 64;
  o.latitude_segments = 32;
  const ContentMesh mesh = pano.scene(eye, kUp, o).meshes.at(0);
  // 31 rings of 65 (seam duplicated) and two poles of 64 vertices; 2 * 64 * 31 triangles.
  EXPECT_EQ(mesh.positions.size(), 31U * 65U + 2U * 64U);
  EXPECT_EQ(mesh.triangles.size(), 2U * 64U * 31U);
  for (const auto& p : mesh.positions)  // float positions: 1e-5 relative
    EXPECT_NEAR((p.cast<double>() - eye).norm(), 7.5, 7.5e-5);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = test::faceNormal(mesh, t);
    const Eigen::Vector3d centroid =
        (test::vertex(mesh, t[0]) + test::vertex(mesh, t[1]) + test::vertex(mesh, t[2])) / 3.0;
    EXPECT_GT(n.norm(), 0.0) << "degenerate triangle";
    EXPECT_GT(n.normalized().dot((eye - centroid).normalized()), 0.99) << "faces away from the eye";
    // No triangle spans more than one segment of the image (the seam and poles would).
    double du = 0.0, dv = 0.0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        du = std::max(
            du, std::abs(double(mesh.uv[std::size_t(t[a])].x() - mesh.uv[std::size_t(t[b])].x())));
        dv = std::max(
            dv, std::abs(double(mesh.uv[std::size_t(t[a])].y() - mesh.uv[std::size_t(t[b])].y())));
      }
    EXPECT_LE(du, 1.0 / 64 + 1e-6);
    EXPECT_LE(dv, 1.0 / 32 + 1e-6);
  }
  // The seam's two columns coincide in position and differ in u (0 and 1).
  for (int j = 0; j < 31; ++j) {
    const std::size_t first = 64 + std::size_t(j) * 65, last = first + 64;
    EXPECT_LT((mesh.positions[first] - mesh.positions[last]).norm(), 1e-5F);
    EXPECT_EQ(mesh.uv[first].x(), 0.0F);
    EXPECT_EQ(mesh.uv[last].x(), 1.0F);
  }
}

TEST(Panorama, FollowsTheEyeAndSharesTheImage) {
  const PanoramaContent pano(testImage());
  const ContentScene a = pano.scene({0, 0, 0}, kUp);
  const ContentScene b = pano.scene({1.0, -0.5, 2.0}, kUp);
  ASSERT_EQ(a.textures.size(), 1U);
  EXPECT_EQ(a.textures[0].data, pano.image().data);  // shared, not copied per frame
  const ContentMesh &ma = a.meshes[0], &mb = b.meshes[0];
  ASSERT_EQ(ma.positions.size(), mb.positions.size());
  for (std::size_t i = 0; i < ma.positions.size(); i += 97)
    EXPECT_LT((mb.positions[i] - ma.positions[i] - Eigen::Vector3f(1.0F, -0.5F, 2.0F)).norm(),
              1e-5F);
  EXPECT_EQ(ma.uv, mb.uv);

  PanoramaOptions bad;
  bad.pitch_rad = 2.0;
  EXPECT_THROW(pano.scene({0, 0, 0}, kUp, bad), InvalidInput);
  bad = PanoramaOptions{};
  bad.longitude_segments = 3;
  EXPECT_THROW(pano.scene({0, 0, 0}, kUp, bad), InvalidInput);
}

TEST(Panorama, ImagesOfAnyKindBecomeBgr) {
  EXPECT_THROW(PanoramaContent(cv::Mat()), InvalidInput);
  const PanoramaContent grey(cv::Mat(10, 20, CV_8UC1, cv::Scalar(77)));
  EXPECT_EQ(grey.image().type(), CV_8UC3);
  EXPECT_EQ(grey.image().at<cv::Vec3b>(3, 4), cv::Vec3b(77, 77, 77));
  const PanoramaContent deep(cv::Mat(10, 20, CV_16UC3, cv::Scalar(65535, 0, 257 * 100)));
  EXPECT_EQ(deep.image().at<cv::Vec3b>(0, 0), cv::Vec3b(255, 0, 100));
}

TEST(Panorama, LoadsJpegAndPngAndNamesTheFileItCannotRead) {
  const test::TempDir dir("panorama");
  cv::Mat img(100, 200, CV_8UC3, cv::Scalar(0, 128, 255));
  const std::string png = dir.file("wide.png"), jpg = dir.file("wide.jpg");
  ASSERT_TRUE(cv::imwrite(png, img));
  ASSERT_TRUE(cv::imwrite(jpg, img));
  const PanoramaContent p = PanoramaContent::load(png);
  EXPECT_EQ(p.image().size(), cv::Size(200, 100));
  EXPECT_EQ(p.name(), "wide");
  EXPECT_EQ(PanoramaContent::load(jpg).image().size(), cv::Size(200, 100));
  EXPECT_EQ(PanoramaContent::load(png, 50).image().size(), cv::Size(50, 25));  // reduced

  const std::string missing = dir.file("nowhere.jpg");
  const std::string garbage = dir.write("broken.jpg", "this is not a JPEG\n");
  for (const std::string& f : {missing, garbage}) {
    try {
      PanoramaContent::load(f);
      ADD_FAILURE() << f << " was accepted";
    } catch (const FileError& e) {
      EXPECT_EQ(e.file(), f);
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace air
