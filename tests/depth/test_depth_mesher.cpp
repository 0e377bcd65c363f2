// DepthMesher on exact synthetic depth: vertices on the true surface (distortion included),
// triangles facing the camera, none across a step, a steep but continuous slope kept.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

#include "depth/depth_mesher.hpp"
#include "depth_test_util.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

const PinholeCamera kCamera = test::kinectV2Camera();

std::shared_ptr<const DepthRays> rays() {
  static const auto r = std::make_shared<const DepthRays>(kCamera);
  return r;
}

Eigen::Vector3f normalOf(const SurfaceMesh& m, const Eigen::Vector3i& t) {
  const Eigen::Vector3f& a = m.vertices[static_cast<std::size_t>(t.x())];
  const Eigen::Vector3f& b = m.vertices[static_cast<std::size_t>(t.y())];
  const Eigen::Vector3f& c = m.vertices[static_cast<std::size_t>(t.z())];
  return (b - a).cross(c - a);
}

TEST(DepthMesher, APlaneBecomesTwoTrianglesPerQuadOnThePlaneFacingTheCamera) {
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
  const cv::Mat z = test::planeDepth(kCamera, n, 1.5);
  // Mapped to world by a pose: the plane moves with it.
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, -1.0, 0.1).normalized()).toRotationMatrix();
  world_from_camera.translation() = Eigen::Vector3d(0.1, -0.2, 0.05);
  DepthMesher mesher(rays());
  const SurfaceMesh m = mesher.mesh(z, cv::Mat(), world_from_camera);
  ASSERT_EQ(m.vertices.size(), static_cast<std::size_t>(kCamera.width * kCamera.height));
  EXPECT_EQ(m.triangles.size(),
            static_cast<std::size_t>(2 * (kCamera.width - 1) * (kCamera.height - 1)));
  const Eigen::Vector3d n_world = world_from_camera.linear() * n;
  const double d_world = 1.5 + n_world.dot(world_from_camera.translation());
  double worst = 0.0;
  for (const Eigen::Vector3f& p : m.vertices)
    worst = std::max(worst, std::abs(n_world.dot(p.cast<double>()) - d_world));
  // Float vertices a few metres from the origin: 1e-6 m.
  EXPECT_LT(worst, 2e-6);
  // Counter-clockwise seen from the camera: every normal points back towards it.
  const Eigen::Vector3f eye = world_from_camera.translation().cast<float>();
  int away = 0;
  for (const Eigen::Vector3i& t : m.triangles)
    away += normalOf(m, t).dot(m.vertices[static_cast<std::size_t>(t.x())] - eye) >= 0.0f;
  EXPECT_EQ(away, 0);
  for (std::uint8_t f : m.filled) EXPECT_EQ(f, 0);
}

TEST(DepthMesher, NoTriangleSpansAStepButASteepContinuousSlopeIsKept) {
  // Columns 240-299: a plane seen 8 degrees off grazing at the image centre (its depth changes
  // by 1-3 % per pixel there, continuously, from 2.0 m down to 0.8 m); columns 300 on: a wall
  // at 3.5 m, behind the slope's near end by 2.7 m.
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(1.43, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
  cv::Mat z = test::planeDepth(kCamera, n, 0.2);
  z(cv::Rect(0, 0, 240, kCamera.height)).setTo(0.0f);
  z(cv::Rect(300, 0, kCamera.width - 300, kCamera.height)).setTo(3.5f);
  const SurfaceMesh m = DepthMesher(rays()).mesh(z);
  int slope = 0;
  int wall = 0;
  for (const Eigen::Vector3i& t : m.triangles) {
    float lo = 1e9f, hi = 0.0f;
    for (int k = 0; k < 3; ++k) {
      const float d = m.vertices[static_cast<std::size_t>(t[k])].z();
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    // The slope changes by < 8 cm per triangle; the step to the wall is > 1.4 m.
    EXPECT_LT(hi - lo, 0.1f);
    if (hi < 2.5f) ++slope;
    if (lo > 3.4f) ++wall;
  }
  EXPECT_EQ(slope, 2 * 59 * (kCamera.height - 1));                    // every quad of the slope
  EXPECT_EQ(wall, 2 * (kCamera.width - 301) * (kCamera.height - 1));  // and of the wall
}

TEST(DepthMesher, AMissingCornerLeavesOneTriangleAndFlagsFollowTheFilledMask) {
  cv::Mat z(kCamera.height, kCamera.width, CV_32FC1, cv::Scalar(0.0f));
  z(cv::Rect(10, 10, 2, 2)).setTo(1.0f);
  z.at<float>(11, 11) = 0.0f;  // three corners of one quad
  cv::Mat filled(z.size(), CV_8UC1, cv::Scalar(0));
  filled.at<std::uint8_t>(10, 11) = 1;
  const SurfaceMesh m = DepthMesher(rays()).mesh(z, filled);
  ASSERT_EQ(m.vertices.size(), 3u);
  ASSERT_EQ(m.triangles.size(), 1u);
  EXPECT_EQ(m.filled[0] + m.filled[1] + m.filled[2], 1);
  EXPECT_EQ(m.filled[1], 1);  // row-major: (10,10), (11,10), (10,11)
}

TEST(DepthMesher, StepTwoMeshesEverySecondPixel) {
  const cv::Mat z = test::planeDepth(kCamera, Eigen::Vector3d::UnitZ(), 2.0);
  MeshOptions options;
  options.step = 2;
  const SurfaceMesh m = DepthMesher(rays(), options).mesh(z);
  const int gw = (kCamera.width - 1) / 2 + 1;
  const int gh = (kCamera.height - 1) / 2 + 1;
  EXPECT_EQ(m.vertices.size(), static_cast<std::size_t>(gw * gh));
  EXPECT_EQ(m.triangles.size(), static_cast<std::size_t>(2 * (gw - 1) * (gh - 1)));
  // Its first vertices are pixels (0,0) and (2,0).
  const Eigen::Vector3f p1 = rays()->point(2, 0, 2.0f);
  EXPECT_LT((m.vertices[1] - p1).norm(), 1e-6f);
}

TEST(DepthMesher, TheGrazingTestDropsEdgeOnTrianglesWhenAsked) {
  // With the depth test loosened to nothing, only the grazing test can drop the triangles of a
  // plane seen 1-2 degrees off edge-on (columns 251-261 of a plane turned 89 degrees, 1.7-3 m).
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(1.553, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
  cv::Mat z = test::planeDepth(kCamera, n, 0.03);
  z(cv::Rect(0, 0, 251, kCamera.height)).setTo(0.0f);
  z(cv::Rect(262, 0, kCamera.width - 262, kCamera.height)).setTo(0.0f);
  MeshOptions loose;
  loose.edges.relative = 100.0;
  const std::size_t kept = DepthMesher(rays(), loose).mesh(z).triangles.size();
  loose.min_grazing_deg = 3.0;
  const std::size_t dropped = DepthMesher(rays(), loose).mesh(z).triangles.size();
  EXPECT_EQ(kept, static_cast<std::size_t>(2 * 10 * (kCamera.height - 1)));
  EXPECT_EQ(dropped, 0u);
}

TEST(DepthMesher, IsDeterministicAndRefusesBadInputByName) {
  const cv::Mat z = test::planeDepth(kCamera, Eigen::Vector3d(0.3, 0.1, 1.0).normalized(), 1.0);
  DepthMesher mesher(rays());
  const SurfaceMesh a = mesher.mesh(z);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const SurfaceMesh b = mesher.mesh(z);
  cv::setNumThreads(threads);
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  EXPECT_TRUE(std::equal(a.triangles.begin(), a.triangles.end(), b.triangles.begin()));
  EXPECT_TRUE(std::equal(a.vertices.begin(), a.vertices.end(), b.vertices.begin()));
  try {
    mesher.mesh(cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f)));
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("mesher depth"), std::string::npos) << e.what();
  }
  EXPECT_THROW(mesher.mesh(z, cv::Mat(3, 3, CV_8UC1)), InvalidInput);
  MeshOptions bad;
  bad.step = 0;
  EXPECT_THROW(DepthMesher(rays(), bad), InvalidInput);
  // The one-off function gives the same mesh.
  const SurfaceMesh c = meshDepth(z, kCamera);
  EXPECT_EQ(c.triangles.size(), a.triangles.size());
}

}  // namespace
}  // namespace air
