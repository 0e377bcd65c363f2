// `air sim mesh`'s mesher (io/sim/cloud_mesh) on a real Kinect frame from tests/data/kinect-real
// (mOSD boxes on a table), checked against a second reading of the same cloud: the table plane
// fitted here by least squares over the labelled table, the objects' height above it, the
// mesh's vertices lying on the cloud's own rays; the PLY read back through VTK (the scene's mesh
// reader); and the errors a user meets, each naming the file.
#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <unistd.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "geometry/errors.hpp"
#include "sim/cloud_mesh.hpp"
#include "sim/mesh_io.hpp"

namespace air::sim {
namespace {

namespace fs = std::filesystem;

const std::string kBoxes = std::string(AIR_TEST_DATA_DIR) + "/kinect-real/mosd-learn0.pcd";

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("air_cloud_mesh_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// Least-squares plane (normal towards the camera) through the labelled table points.
void tablePlane(const OrganisedCloud& c, Eigen::Vector3d* n, double* d) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < c.points.size(); ++i)
    if (c.labels[i] >= 1 && c.labels[i] <= 9 && c.points[i].allFinite())
      pts.push_back(c.points[i].cast<double>());
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  *n = es.eigenvectors().col(0);
  *d = -n->dot(mean);
  if (*d < 0.0) {
    *n = -*n;
    *d = -*d;
  }
}

TEST(CloudMesh, ARealFrameIsMeshedLevelledAndTrueToItsPoints) {
  const OrganisedCloud cloud = loadOrganisedCloud(kBoxes);
  ASSERT_EQ(cloud.width, 640);
  ASSERT_EQ(cloud.height, 480);
  ASSERT_TRUE(cloud.hasLabels());
  CloudMeshOptions o;
  o.keep = CloudMeshOptions::Keep::Objects;
  o.table_margin_m = 0.02;
  const CloudMesh m = meshOrganisedCloud(cloud, o);
  const CloudMeshReport& r = m.report;
  EXPECT_GT(r.triangles, 10000);
  EXPECT_EQ(r.vertices, static_cast<int>(m.mesh.vertices.size()));
  EXPECT_GT(r.object_points, 20000);

  // The second reading: the objects' height above the least-squares table plane.
  Eigen::Vector3d n;
  double d = 0.0;
  tablePlane(cloud, &n, &d);
  std::vector<double> heights;
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (cloud.labels[i] >= 20 && cloud.points[i].allFinite())
      heights.push_back(n.dot(cloud.points[i].cast<double>()) + d);
  std::sort(heights.begin(), heights.end());
  const double top = heights[heights.size() - 1 - heights.size() / 1000];  // 99.9th percentile
  // The mesher's height is its objects' highest point above its RANSAC plane: within 1 cm of
  // this (the planes differ by the table's own unevenness, the top by the flying pixels).
  EXPECT_NEAR(r.extent.y(), top, 0.01);
  // Levelled: the table is y = 0 with up = -y; the objects rise to -y by their height.
  double lowest = 0.0, highest = 0.0;
  int on_table = 0;
  for (const Eigen::Vector3f& v : m.mesh.vertices) {
    lowest = std::max(lowest, static_cast<double>(v.y()));
    highest = std::min(highest, static_cast<double>(v.y()));
    on_table += std::abs(v.y()) < 0.005f;
  }
  EXPECT_LT(lowest, 0.02);  // nothing far below the table (noise, the 1 cm RANSAC band)
  EXPECT_NEAR(-highest, r.extent.y(), 0.02);
  EXPECT_GT(on_table, r.vertices / 10);  // the 2 cm of table kept around the objects
  // The camera's view direction lies along +z: the table's far side has the larger z.
  EXPECT_NEAR(r.table_tilt_deg, 90.0 - std::acos(std::abs(n.z())) * 180.0 / M_PI, 1.0);

  // In the camera's frame (not levelled, no smoothing) every vertex is one of the cloud's
  // points, exactly.
  CloudMeshOptions raw = o;
  raw.level = false;
  raw.smooth_sigma_px = 0.0;
  const CloudMesh cm = meshOrganisedCloud(cloud, raw);
  std::vector<Eigen::Vector3f> sorted(cloud.points.begin(), cloud.points.end());
  const auto less = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  sorted.erase(std::remove_if(sorted.begin(), sorted.end(),
                              [](const Eigen::Vector3f& p) { return !p.allFinite(); }),
               sorted.end());
  std::sort(sorted.begin(), sorted.end(), less);
  int strangers = 0;
  for (const Eigen::Vector3f& v : cm.mesh.vertices)
    strangers += !std::binary_search(sorted.begin(), sorted.end(), v, less);
  EXPECT_EQ(strangers, 0);
  // No triangle edge runs within the veil angle of the camera's ray (the mixed pixels between an
  // object's silhouette and the table behind it are left out).
  int veils = 0;
  const double cos_veil = std::cos(o.veil_angle_deg * M_PI / 180.0);
  for (const auto& t : cm.mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = cm.mesh.vertices[t[static_cast<std::size_t>(k)]].cast<double>();
      const Eigen::Vector3d b =
          cm.mesh.vertices[t[static_cast<std::size_t>((k + 1) % 3)]].cast<double>();
      const Eigen::Vector3d edge = b - a;
      if (edge.norm() < 1e-9) continue;
      veils += std::abs(edge.normalized().dot(a.normalized())) > cos_veil;
    }
  EXPECT_EQ(veils, 0);
  // Smoothing moves each point along its own ray only.
  const CloudMesh sm = meshOrganisedCloud(cloud, [&] {
    CloudMeshOptions s = raw;
    s.smooth_sigma_px = 3.0;
    return s;
  }());
  ASSERT_FALSE(sm.mesh.vertices.empty());
  std::map<std::pair<long, long>, std::vector<Eigen::Vector2d>> rays;  // the cloud's x/z, y/z
  const auto key = [](const Eigen::Vector2d& q) {
    return std::make_pair(std::lround(q.x() * 2e4), std::lround(q.y() * 2e4));
  };
  for (const Eigen::Vector3f& p : cloud.points)
    if (p.allFinite()) {
      const Eigen::Vector2d q(double(p.x()) / double(p.z()), double(p.y()) / double(p.z()));
      rays[key(q)].push_back(q);
    }
  int off_ray = 0, moved = 0;
  for (const Eigen::Vector3f& v : sm.mesh.vertices) {
    const Eigen::Vector2d q(double(v.x()) / double(v.z()), double(v.y()) / double(v.z()));
    bool on = false;
    const auto k = key(q);
    for (long dx = -1; dx <= 1 && !on; ++dx)
      for (long dy = -1; dy <= 1 && !on; ++dy) {
        const auto it = rays.find({k.first + dx, k.second + dy});
        if (it == rays.end()) continue;
        for (const Eigen::Vector2d& c : it->second) on = on || (c - q).norm() < 1e-5;
      }
    off_ray += !on;
    moved += !std::binary_search(sorted.begin(), sorted.end(), v, less);
  }
  EXPECT_EQ(off_ray, 0);
  EXPECT_GT(moved, static_cast<int>(sm.mesh.vertices.size()) / 2);  // it did smooth

  // The PLY, read back by the scenes' mesh reader (VTK), holds the same triangles.
  TempDir tmp;
  const std::string ply = (tmp.path / "boxes.ply").string();
  savePly(ply, m.mesh, {"test"});
  const TriangleMesh back = loadMeshFile(ply, 1.0);
  ASSERT_EQ(back.triangles.size(), m.mesh.triangles.size());
  const auto& t0 = m.mesh.triangles.front();
  for (int k = 0; k < 3; ++k)
    EXPECT_LT((back.vertices[back.triangles.front()[static_cast<std::size_t>(k)]] -
               m.mesh.vertices[t0[static_cast<std::size_t>(k)]])
                  .norm(),
              1e-6f);
}

TEST(CloudMesh, BadInputIsRefusedByName) {
  TempDir tmp;
  const auto expectFileError = [](const std::string& path, const std::string& words) {
    try {
      (void)loadOrganisedCloud(path);
      ADD_FAILURE() << path << ": no error";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_EQ(e.file(), path);
    }
  };
  expectFileError((tmp.path / "missing.pcd").string(), "not found");
  const std::string junk = (tmp.path / "junk.pcd").string();
  { std::ofstream(junk) << "not a point cloud\n"; }
  expectFileError(junk, "cannot be read");
  // A real frame cut short: its header promises more than the file holds.
  const std::string cut = (tmp.path / "cut.pcd").string();
  {
    std::ifstream in(kBoxes, std::ios::binary);
    std::string head(5000, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(cut, std::ios::binary) << head;
  }
  expectFileError(cut, "cannot be read");
  // An unorganised cloud (height 1) cannot be meshed along a pixel grid.
  pcl::PointCloud<pcl::PointXYZ> flat;
  for (int i = 0; i < 100; ++i) flat.push_back(pcl::PointXYZ(0.01f * i, 0.0f, 1.0f));
  const std::string unorganised = (tmp.path / "flat.pcd").string();
  pcl::io::savePCDFileBinary(unorganised, flat);
  expectFileError(unorganised, "not an organised cloud");
  // Objects asked of a cloud without labels.
  OrganisedCloud c = loadOrganisedCloud(kBoxes);
  c.labels.clear();
  CloudMeshOptions o;
  o.keep = CloudMeshOptions::Keep::Objects;
  try {
    (void)meshOrganisedCloud(c, o);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("label"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mosd-learn0.pcd"), std::string::npos) << e.what();
  }
  // A PLY that cannot be written names the file and leaves nothing behind.
  const std::string nowhere = (tmp.path / "no_such_dir" / "m.ply").string();
  EXPECT_THROW(savePly(nowhere, meshOrganisedCloud(c, CloudMeshOptions{}).mesh), FileError);
  EXPECT_FALSE(fs::exists(nowhere));
}

}  // namespace
}  // namespace air::sim
