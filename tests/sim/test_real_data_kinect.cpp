// The Kinect 360 model against real Kinect frames (sensors.md "Kinect 360"; design.md §8 "Real
// data ... checks that nothing only works on clean synthetic input"). For every organised real
// cloud in tests/data/kinect-real: recover the intrinsics from the organised x/z and y/z,
// find the table plane (RANSAC), measure the invalid fraction on the table's image region and the
// plane residual; render the same plane with the same intrinsics on the virtual rig and measure
// the same. The simulated figures must be within a factor of 2 of the real ones.
#include <gtest/gtest.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "../common/organised_cloud.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

namespace air::sim {
namespace {

namespace fs = std::filesystem;

// An organised depth frame as the tests see it: z per pixel (0 = invalid) and the camera.
struct DepthView {
  cv::Mat z;  // CV_32F
  PinholeCamera camera;
};

struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, pointing away from the camera
  double offset = 0.0;                                // normal . p = offset (> 0)
  cv::Mat inliers;                                    // CV_8U per pixel
  double rms = 0.0;                                   // of the inliers' distances, metres
  int count = 0;
};

struct Figures {
  double invalid_fraction = 0.0;
  double residual_rms = 0.0;
  int region_pixels = 0;
  int invalid_pixels = 0;
  // Per 10-degree bin of incidence (0-10, ..., 80-90): pixels and invalid pixels in the region.
  std::array<int, 9> bin_pixels{};
  std::array<int, 9> bin_invalid{};
  // Per 0.1 m bin of the plane's depth at the pixel (0-0.1, ..., 1.9-2.0 m).
  std::array<int, 20> depth_pixels{};
  std::array<int, 20> depth_invalid{};
};

// RANSAC plane (PCL, 1 cm threshold) over the valid pixels of `view` inside `mask` (all if empty).
PlaneFit fitPlane(const DepthView& view, const cv::Mat& mask) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<cv::Point> pixel_of;
  for (int v = 0; v < view.z.rows; ++v)
    for (int u = 0; u < view.z.cols; ++u) {
      const float z = view.z.at<float>(v, u);
      if (z <= 0.0f || (!mask.empty() && !mask.at<std::uint8_t>(v, u))) continue;
      const Eigen::Vector3d p = view.camera.unproject(Eigen::Vector2d(u, v), z);
      cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z())));
      pixel_of.emplace_back(u, v);
    }
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.01);  // the brief's ~1 cm: a few sigma of Kinect noise at 1 m
  seg.setMaxIterations(2000);
  seg.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  seg.segment(inliers, coefficients);
  PlaneFit fit;
  fit.inliers = cv::Mat(view.z.size(), CV_8U, cv::Scalar(0));
  if (coefficients.values.size() != 4 || inliers.indices.empty()) return fit;
  Eigen::Vector3d n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
  double d = coefficients.values[3];
  const double norm = n.norm();
  n /= norm;
  d /= norm;
  // n . p + d = 0; make the normal point away from the camera: n . p = -d > 0.
  if (d > 0) {
    n = -n;
    d = -d;
  }
  fit.normal = n;
  fit.offset = -d;
  double sum2 = 0.0;
  for (int i : inliers.indices) {
    const pcl::PointXYZ& p = (*cloud)[static_cast<std::size_t>(i)];
    const double dist = n.dot(Eigen::Vector3d(p.x, p.y, p.z)) - fit.offset;
    sum2 += dist * dist;
    fit.inliers.at<std::uint8_t>(pixel_of[static_cast<std::size_t>(i)]) = 1;
  }
  fit.count = static_cast<int>(inliers.indices.size());
  fit.rms = std::sqrt(sum2 / fit.count);
  return fit;
}

// The table's image region: the convex hull of its inlier pixels, less the objects standing on it
// (valid pixels more than 2 cm off the plane, grown by 12 px so their edges and the emitter
// shadows beside them, ~5-10 px at these ranges, do not count as the table's own dropouts).
cv::Mat tableRegion(const DepthView& view, const PlaneFit& plane) {
  std::vector<cv::Point> points;
  cv::findNonZero(plane.inliers, points);
  std::vector<cv::Point> hull;
  cv::convexHull(points, hull);
  cv::Mat region(view.z.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(region, hull, cv::Scalar(1));
  cv::Mat objects(view.z.size(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < view.z.rows; ++v)
    for (int u = 0; u < view.z.cols; ++u) {
      const float z = view.z.at<float>(v, u);
      if (z <= 0.0f || !region.at<std::uint8_t>(v, u)) continue;
      const Eigen::Vector3d p = view.camera.unproject(Eigen::Vector2d(u, v), z);
      if (std::abs(plane.normal.dot(p) - plane.offset) > 0.02) objects.at<std::uint8_t>(v, u) = 1;
    }
  cv::dilate(objects, objects, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(25, 25)));
  region.setTo(0, objects);
  // And 5 px clear of the hull's border (the table's own edge: mixed and missing pixels).
  cv::erode(region, region, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(11, 11)));
  return region;
}

Figures measure(const DepthView& view, const cv::Mat& region, const PlaneFit& plane) {
  const Eigen::Vector3d& normal = plane.normal;
  Figures f;
  for (int v = 0; v < view.z.rows; ++v)
    for (int u = 0; u < view.z.cols; ++u) {
      if (!region.at<std::uint8_t>(v, u)) continue;
      const bool invalid = view.z.at<float>(v, u) <= 0.0f;
      ++f.region_pixels;
      f.invalid_pixels += invalid;
      const Eigen::Vector3d ray = view.camera.rayThrough(Eigen::Vector2d(u, v)).normalized();
      const int bin =
          std::min(8, static_cast<int>(radToDeg(std::acos(std::abs(ray.dot(normal)))) / 10));
      ++f.bin_pixels[static_cast<std::size_t>(bin)];
      f.bin_invalid[static_cast<std::size_t>(bin)] += invalid;
      const double z_plane =
          plane.offset / normal.dot(view.camera.rayThrough(Eigen::Vector2d(u, v)));
      const int zbin = std::clamp(static_cast<int>(z_plane * 10.0), 0, 19);
      ++f.depth_pixels[static_cast<std::size_t>(zbin)];
      f.depth_invalid[static_cast<std::size_t>(zbin)] += invalid;
    }
  f.invalid_fraction = static_cast<double>(f.invalid_pixels) / std::max(1, f.region_pixels);
  f.residual_rms = fitPlane(view, region).rms;
  return f;
}

// The virtual rig's Kinect 360 looking at the same plane (world = the camera at pan = tilt = 0).
DepthView simulate(const PinholeCamera& camera, const PlaneFit& plane, std::uint64_t seed) {
  SceneDescription scene = test::baseScene("real data twin", DepthModel::Kinect360);
  scene.truth.front.depth = camera;
  scene.truth.front.color = camera;  // a 640x480 colour camera, as the Kinect 360's
  scene.truth.front.color_from_depth = Eigen::Isometry3d::Identity();
  scene.front_sensor.model = DepthModel::Kinect360;
  Shape table;
  table.kind = Shape::Kind::Plane;
  table.name = "table";
  table.material = "matte";
  table.size = Eigen::Vector3d(6.0, 6.0, 0.0);
  // Object z along the normal, away from the camera (the plane faces -z, the camera).
  const Eigen::Vector3d z = plane.normal;
  const Eigen::Vector3d x = z.unitOrthogonal();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  table.world_from_object = Eigen::Isometry3d::Identity();
  table.world_from_object.linear() = r;
  table.world_from_object.translation() = plane.normal * plane.offset;
  scene.shapes.push_back(table);
  VirtualRig rig(scene, seed);
  const RgbdFrame frame = *rig.front().grab();
  return {frame.depth, camera};
}

std::vector<fs::path> realFrames() {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(AIR_TEST_DATA_DIR) / "kinect-real";
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(RealData, Kinect360ModelMatchesRealTableFramesWithinAFactorOfTwo) {
  const std::vector<fs::path> files = realFrames();
  ASSERT_FALSE(files.empty()) << "no real frames in " << AIR_TEST_DATA_DIR << "/kinect-real";
  int compared = 0;
  Figures real_total, sim_total;
  std::printf("%-40s %9s %9s %6s | %9s %9s | %9s %9s\n", "frame", "fx", "dist m", "tilt",
              "real inv", "sim inv", "real rms", "sim rms");
  for (const fs::path& file : files) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile(file.string(), cloud), 0) << file;
    if (cloud.height != 480 || cloud.width != 640) {
      std::printf("%-40s skipped: not an organised 640x480 frame (%ux%u)\n",
                  file.filename().c_str(), cloud.width, cloud.height);
      continue;
    }
    DepthView real;
    real.camera = air::test::recoverIntrinsics(cloud);
    // A Kinect 360 has fx of about 525-590 px at 640x480 (58 degrees wide). The folder's mug
    // scene is a stereo capture (fx ~ 960): it is not what this model describes.
    if (real.camera.fx < 450.0 || real.camera.fx > 650.0) {
      std::printf("%-40s skipped: fx %.0f px is not a Kinect 360's (a stereo capture)\n",
                  file.filename().c_str(), real.camera.fx);
      continue;
    }
    real.z = cv::Mat(480, 640, CV_32F, cv::Scalar(0));
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const pcl::PointXYZ& p = cloud.at(u, v);
        if (std::isfinite(p.z) && p.z > 0.0f) real.z.at<float>(v, u) = p.z;
      }
    const PlaneFit table = fitPlane(real, cv::Mat());
    ASSERT_GT(table.count, 10000) << file << ": no table plane";
    const cv::Mat region = tableRegion(real, table);
    const Figures real_figures = measure(real, region, table);
    ASSERT_GT(real_figures.region_pixels, 5000) << file;

    const DepthView sim = simulate(real.camera, table, 17);
    const Figures sim_figures = measure(sim, region, table);
    // Incidence of the table at the region's centre, for the log.
    const cv::Moments m = cv::moments(region, true);
    const Eigen::Vector3d centre_ray =
        real.camera.rayThrough(Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00)).normalized();
    const double incidence = radToDeg(std::acos(std::abs(centre_ray.dot(table.normal))));
    const double distance = table.offset / std::abs(centre_ray.dot(table.normal));
    std::printf("%-40s %9.1f %9.2f %6.1f | %9.4f %9.4f | %8.2fmm %8.2fmm\n",
                file.filename().c_str(), real.camera.fx, distance, incidence,
                real_figures.invalid_fraction, sim_figures.invalid_fraction,
                real_figures.residual_rms * 1e3, sim_figures.residual_rms * 1e3);
    // The brief's factor of 2: the model is a literature fit, not a fit to these frames; the
    // real table is not perfectly flat and its texture changes the speckle correlation.
    EXPECT_LT(sim_figures.residual_rms, 2.0 * real_figures.residual_rms) << file;
    EXPECT_GT(sim_figures.residual_rms, 0.5 * real_figures.residual_rms) << file;
    // The invalid fraction is compared over all frames together (below): a real table loses a
    // few hundred clustered pixels per frame or none at all (mosd-learn25), at its near edge,
    // which no per-pixel model reproduces frame by frame.
    real_total.region_pixels += real_figures.region_pixels;
    real_total.invalid_pixels += real_figures.invalid_pixels;
    sim_total.region_pixels += sim_figures.region_pixels;
    sim_total.invalid_pixels += sim_figures.invalid_pixels;
    for (std::size_t b = 0; b < 9; ++b) {
      real_total.bin_pixels[b] += real_figures.bin_pixels[b];
      real_total.bin_invalid[b] += real_figures.bin_invalid[b];
      sim_total.bin_invalid[b] += sim_figures.bin_invalid[b];
    }
    for (std::size_t b = 0; b < 20; ++b) {
      real_total.depth_pixels[b] += real_figures.depth_pixels[b];
      real_total.depth_invalid[b] += real_figures.depth_invalid[b];
      sim_total.depth_invalid[b] += sim_figures.depth_invalid[b];
    }
    ++compared;
  }
  EXPECT_EQ(compared, 3);  // the three mOSD frames of tests/data/kinect-real
  std::printf("invalid fraction against incidence (all frames): bin, pixels, real, simulated\n");
  for (std::size_t b = 0; b < 9; ++b) {
    if (real_total.bin_pixels[b] == 0) continue;
    std::printf("  %2zu-%2zu deg %8d  %.4f  %.4f\n", b * 10, b * 10 + 10, real_total.bin_pixels[b],
                static_cast<double>(real_total.bin_invalid[b]) / real_total.bin_pixels[b],
                static_cast<double>(sim_total.bin_invalid[b]) / real_total.bin_pixels[b]);
  }
  std::printf("invalid fraction against depth (all frames): bin, pixels, real, simulated\n");
  for (std::size_t b = 0; b < 20; ++b) {
    if (real_total.depth_pixels[b] == 0) continue;
    std::printf("  %.1f-%.1f m %8d  %.4f  %.4f\n", b * 0.1, b * 0.1 + 0.1,
                real_total.depth_pixels[b],
                static_cast<double>(real_total.depth_invalid[b]) / real_total.depth_pixels[b],
                static_cast<double>(sim_total.depth_invalid[b]) / real_total.depth_pixels[b]);
  }
  // Against depth: where the real frames lose pixels (>= 50 of them in a bin) the model loses
  // within a factor of 2 as many; where they lose none (of >= 10k pixels) the model loses
  // under 0.3% (about 30 of 10k pixels).
  for (std::size_t b = 0; b < 20; ++b) {
    const int n = real_total.depth_pixels[b];
    const double real_fraction = static_cast<double>(real_total.depth_invalid[b]) / std::max(1, n);
    const double sim_fraction = static_cast<double>(sim_total.depth_invalid[b]) / std::max(1, n);
    if (real_total.depth_invalid[b] >= 50) {
      EXPECT_LT(sim_fraction, 2.0 * real_fraction) << "depth bin " << b * 0.1 << " m";
      EXPECT_GT(sim_fraction, 0.5 * real_fraction) << "depth bin " << b * 0.1 << " m";
    } else if (real_total.depth_invalid[b] == 0 && n >= 10000) {
      EXPECT_LT(sim_fraction, 0.003) << "depth bin " << b * 0.1 << " m";
    }
  }
  // All frames together: the invalid fraction within a factor of 2.
  const double real_all = static_cast<double>(real_total.invalid_pixels) / real_total.region_pixels;
  const double sim_all = static_cast<double>(sim_total.invalid_pixels) / sim_total.region_pixels;
  std::printf("all frames: invalid real %.4f, simulated %.4f\n", real_all, sim_all);
  EXPECT_LT(sim_all, 2.0 * real_all);
  EXPECT_GT(sim_all, 0.5 * real_all);
}

}  // namespace
}  // namespace air::sim
