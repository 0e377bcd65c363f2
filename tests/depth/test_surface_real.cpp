// The surface stage on the real Kinect frames in tests/data/kinect-real (design.md §8:
// "real data checks that nothing only works on clean synthetic input"):
//  - every frame goes through the whole stage without a crash, and its mesh holds no NaN or inf;
//  - holes shaped like a grazing slope's dropouts (long thin bands) are cut into the real table
//    and filled; the fill is compared with the real depth that was cut away (issue 4: <= 3 mm
//    RMS).
// The clouds are organised 640x480 (PCL reads them; invalid = NaN); the intrinsics come from
// the organised x/z and y/z of the valid points, as in tests/sim/test_real_data_kinect.cpp.
#include <gtest/gtest.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "../common/organised_cloud.hpp"
#include "depth/surface_stage.hpp"

namespace air {
namespace {

namespace fs = std::filesystem;

struct RealFrame {
  std::string name;
  cv::Mat depth;  // CV_32F, 0 = invalid
  PinholeCamera camera;
};

std::vector<fs::path> realFiles() {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(AIR_TEST_DATA_DIR) / "kinect-real";
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

RealFrame load(const fs::path& file) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (pcl::io::loadPCDFile(file.string(), cloud) != 0) return {};
  RealFrame f;
  f.name = file.filename().string();
  if (cloud.height <= 1) return f;  // not organised
  f.camera = air::test::recoverIntrinsics(cloud);
  f.depth = cv::Mat(static_cast<int>(cloud.height), static_cast<int>(cloud.width), CV_32FC1,
                    cv::Scalar(0));
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u) {
      const pcl::PointXYZ& p = cloud.at(u, v);
      if (std::isfinite(p.z) && p.z > 0.0f) f.depth.at<float>(v, u) = p.z;
    }
  return f;
}

RigCalibration rigFor(const PinholeCamera& camera) {
  RigCalibration rig;
  rig.front.depth = camera;  // world = this camera (pan = tilt = 0, the paper's motors)
  return rig;
}

// The table: RANSAC plane (PCL, 1 cm: a few sigma of the Kinect's noise at ~1 m) over all valid
// pixels; its inlier pixels.
cv::Mat tableMask(const RealFrame& f) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<cv::Point> pixel_of;
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u) {
      const float z = f.depth.at<float>(v, u);
      if (z <= 0.0f) continue;
      const Eigen::Vector3d p = f.camera.unproject(Eigen::Vector2d(u, v), z);
      cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z())));
      pixel_of.emplace_back(u, v);
    }
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.01);
  seg.setMaxIterations(1000);
  seg.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  seg.segment(inliers, coefficients);
  cv::Mat mask(f.depth.size(), CV_8UC1, cv::Scalar(0));
  for (int i : inliers.indices) mask.at<std::uint8_t>(pixel_of[static_cast<std::size_t>(i)]) = 1;
  return mask;
}

TEST(SurfaceReal, EveryRealFrameGoesThroughTheStageWithAFiniteMesh) {
  const std::vector<fs::path> files = realFiles();
  ASSERT_FALSE(files.empty()) << "no real frames in " << AIR_TEST_DATA_DIR << "/kinect-real";
  int frames = 0;
  for (const fs::path& file : files) {
    const RealFrame f = load(file);
    ASSERT_FALSE(f.depth.empty()) << file << ": not an organised cloud";
    SurfaceStage stage(rigFor(f.camera), SurfaceStageOptions::kinect360());
    RgbdFrame frame;
    frame.depth = f.depth;
    const SurfaceResult r = stage.process(frame, PanTilt{});
    ASSERT_TRUE(r.ok()) << f.name << ": " << r.failure;
    std::size_t bad = 0;
    for (const Eigen::Vector3f& p : r.mesh.vertices) bad += !p.allFinite();
    for (const Eigen::Vector3i& t : r.mesh.triangles)
      for (int k = 0; k < 3; ++k)
        bad += t[k] < 0 || t[k] >= static_cast<int>(r.mesh.vertices.size());
    EXPECT_EQ(bad, 0u) << f.name;
    EXPECT_EQ(r.mesh.filled.size(), r.mesh.vertices.size());
    // Most of each frame is meshed: the table and the objects on it fill half of the image or
    // more (the rest was cropped to NaN by the data set).
    const int valid = cv::countNonZero(f.depth > 0.0f);
    EXPECT_GT(static_cast<double>(r.mesh.triangles.size()), 1.5 * valid) << f.name;
    std::printf("%-40s fx %6.1f: %7d valid, %6d filled, %7zu triangles, %.1f ms\n", f.name.c_str(),
                f.camera.fx, valid, r.pixels_filled, r.mesh.triangles.size(), r.timings.total_ms);
    ++frames;
  }
  EXPECT_EQ(frames, static_cast<int>(files.size()));
}

TEST(SurfaceReal, SlopeShapedHolesCutIntoTheRealTableAreFilledWithin3mm) {
  const std::vector<fs::path> files = realFiles();
  ASSERT_FALSE(files.empty()) << "no real frames in " << AIR_TEST_DATA_DIR << "/kinect-real";
  double all_sum2 = 0.0;
  int all_n = 0, tables = 0;
  for (const fs::path& file : files) {
    const RealFrame f = load(file);
    ASSERT_FALSE(f.depth.empty()) << file;
    cv::Mat table = tableMask(f);
    if (cv::countNonZero(table) < 20000) continue;  // no table in view
    ++tables;
    // Bands only where the table is all around them: its inliers, eroded by 8 px (no object,
    // no table edge, no emitter shadow inside a band or on its border).
    cv::Mat inside;
    cv::erode(table, inside, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(17, 17)));
    // Long thin bands like a slope's dropouts (6-14 px wide, 60-140 px long), at orientations
    // across the image; deterministic.
    cv::RNG rng(1234);
    cv::Mat cut_mask(f.depth.size(), CV_8UC1, cv::Scalar(0));
    int bands = 0;
    for (int attempt = 0; attempt < 400 && bands < 8; ++attempt) {
      const cv::RotatedRect band(cv::Point2f(rng.uniform(60.f, 580.f), rng.uniform(60.f, 420.f)),
                                 cv::Size2f(rng.uniform(60.f, 140.f), rng.uniform(6.f, 14.f)),
                                 rng.uniform(0.f, 180.f));
      cv::Mat one(f.depth.size(), CV_8UC1, cv::Scalar(0));
      cv::Point2f corners[4];
      band.points(corners);
      std::vector<cv::Point> polygon;
      for (const cv::Point2f& c : corners) polygon.emplace_back(c);
      cv::fillConvexPoly(one, polygon, cv::Scalar(1));
      // Entirely on the table, and apart from the other bands (their borders stay measured).
      cv::Mat grown;
      cv::dilate(one, grown, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(9, 9)));
      if (cv::countNonZero(one & ~inside) > 0 || cv::countNonZero(grown & cut_mask) > 0) continue;
      cut_mask |= one;
      ++bands;
    }
    ASSERT_GE(bands, 4) << f.name << ": the table has no room for bands";
    cv::Mat cut = f.depth.clone();
    cut.setTo(0.0f, cut_mask);
    SurfaceStage stage(rigFor(f.camera), SurfaceStageOptions::kinect360());
    RgbdFrame frame;
    frame.depth = cut;
    const SurfaceResult r = stage.process(frame, PanTilt{});
    ASSERT_TRUE(r.ok()) << r.failure;
    double sum2 = 0.0;
    int n = 0, unfilled = 0;
    for (int v = 0; v < cut.rows; ++v)
      for (int u = 0; u < cut.cols; ++u) {
        if (!cut_mask.at<std::uint8_t>(v, u)) continue;
        const float real = f.depth.at<float>(v, u);
        if (real <= 0.0f) continue;  // nothing was measured there in the first place
        if (r.source.at<std::uint8_t>(v, u) != static_cast<std::uint8_t>(DepthSource::Filled)) {
          ++unfilled;
          continue;
        }
        const double e = static_cast<double>(r.depth.at<float>(v, u) - real);
        sum2 += e * e;
        ++n;
      }
    const double rms = std::sqrt(sum2 / std::max(1, n));
    std::printf("%-40s %d bands, %5d px cut, fill rms %.2f mm against the real depth\n",
                f.name.c_str(), bands, n + unfilled, rms * 1e3);
    EXPECT_EQ(unfilled, 0) << f.name;
    // The 3 mm. The cut-away real depth has its own noise (1.6-1.9 mm RMS about the
    // table plane here, tests/sim/test_real_data_kinect), which no fill can predict.
    EXPECT_LT(rms, 3e-3) << f.name;
    all_sum2 += sum2;
    all_n += n;
  }
  ASSERT_EQ(tables, 3);  // the three mOSD frames of tests/data/kinect-real, each a table
  const double all_rms = std::sqrt(all_sum2 / std::max(1, all_n));
  std::printf("all frames: %d px filled, rms %.2f mm\n", all_n, all_rms * 1e3);
  EXPECT_LT(all_rms, 3e-3);
}

}  // namespace
}  // namespace air
