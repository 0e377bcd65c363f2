#include "sim/cloud_mesh.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/organized_fast_mesh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "geometry/errors.hpp"

namespace air::sim {

namespace fs = std::filesystem;

namespace {

bool finite(const Eigen::Vector3f& p) {
  return p.allFinite() && p.z() > 0.0f;
}

bool isTable(std::uint32_t label) {
  return label >= 1 && label <= 9;
}
bool isObject(std::uint32_t label) {
  return label >= 20;
}

// The table plane n.x + d = 0 (n unit, d > 0: the camera on its upper side) by RANSAC over
// `candidates` (indices into the cloud).
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitY();
  double d = 0.0;
  int inliers = 0;
  [[nodiscard]] double distance(const Eigen::Vector3f& p) const {
    return n.dot(p.cast<double>()) + d;
  }
};

Plane fitTable(const OrganisedCloud& cloud, const std::vector<int>& candidates, double inlier_m) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  pts->reserve(candidates.size());
  for (int i : candidates) {
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    pts->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  Plane plane;
  if (pts->size() < 100) return plane;
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(inlier_m);
  seg.setMaxIterations(1000);
  seg.setInputCloud(pts);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients c;
  seg.segment(inliers, c);
  if (c.values.size() != 4) return plane;
  Eigen::Vector3d n(static_cast<double>(c.values[0]), static_cast<double>(c.values[1]),
                    static_cast<double>(c.values[2]));
  auto d = static_cast<double>(c.values[3]);
  const double norm = n.norm();
  if (!(norm > 0.0)) return plane;
  n /= norm;
  d /= norm;
  if (d < 0.0) {
    n = -n;
    d = -d;
  }
  plane.n = n;
  plane.d = d;
  plane.inliers = static_cast<int>(inliers.indices.size());
  return plane;
}

// The bilateral smoothing of CloudMeshOptions: the kept points' depths, weighted by pixel
// distance and depth difference, over a window of two sigmas; each point scaled along its ray.
void smoothAlongRays(const OrganisedCloud& cloud, const std::vector<char>& keep,
                     const CloudMeshOptions& o, pcl::PointCloud<pcl::PointXYZ>& pts) {
  const int w = cloud.width, h = cloud.height;
  const int r = std::max(1, static_cast<int>(std::ceil(2.0 * o.smooth_sigma_px)));
  const double ks = -0.5 / (o.smooth_sigma_px * o.smooth_sigma_px);
  const double kr = -0.5 / (o.smooth_sigma_m * o.smooth_sigma_m);
  const int side = 2 * r + 1;
  std::vector<double> spatial(static_cast<std::size_t>(side) * static_cast<std::size_t>(side));
  const auto cell = [side, r](int dx, int dy) {
    return static_cast<std::size_t>(dy + r) * static_cast<std::size_t>(side) +
           static_cast<std::size_t>(dx + r);
  };
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) spatial[cell(dx, dy)] = std::exp(ks * (dx * dx + dy * dy));
  const auto index = [w](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = index(x, y);
      if (!keep[i]) continue;
      const auto z0 = static_cast<double>(cloud.points[i].z());
      double sw = 0.0, sz = 0.0;
      for (int dy = std::max(-r, -y); dy <= std::min(r, h - 1 - y); ++dy)
        for (int dx = std::max(-r, -x); dx <= std::min(r, w - 1 - x); ++dx) {
          const std::size_t j = index(x + dx, y + dy);
          if (!keep[j]) continue;
          const double zj = static_cast<double>(cloud.points[j].z());
          const double dz = zj - z0;
          const double wt = spatial[cell(dx, dy)] * std::exp(kr * dz * dz);
          sw += wt;
          sz += wt * zj;
        }
      const auto scale = static_cast<float>((sz / sw) / z0);
      const Eigen::Vector3f p = cloud.points[i] * scale;
      pts[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
    }
}

}  // namespace

int OrganisedCloud::validPoints() const {
  return static_cast<int>(std::count_if(points.begin(), points.end(), finite));
}

OrganisedCloud loadOrganisedCloud(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw FileError(path, "", "not found");
  // The header first: PCL 1.13's reader crashes on a file whose header declares no points.
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  if (reader.readHeader(path, header) < 0 || header.fields.empty() ||
      static_cast<std::uint64_t>(header.width) * header.height == 0)
    throw FileError(path, "", "cannot be read as a PCD point cloud (no fields or no points)");
  pcl::PCLPointCloud2 blob;
  if (reader.read(path, blob) < 0) throw FileError(path, "", "cannot be read as a PCD point cloud");
  if (pcl::getFieldIndex(blob, "x") < 0 || pcl::getFieldIndex(blob, "y") < 0 ||
      pcl::getFieldIndex(blob, "z") < 0)
    throw FileError(path, "FIELDS", "has no x y z fields");
  if (blob.height <= 1)
    throw FileError(path, "HEIGHT",
                    "is not an organised cloud (height " + std::to_string(blob.height) +
                        "): only a depth camera's pixel grid can be meshed this way");
  OrganisedCloud cloud;
  cloud.file = path;
  cloud.width = static_cast<int>(blob.width);
  cloud.height = static_cast<int>(blob.height);
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  cloud.points.resize(n);
  if (pcl::getFieldIndex(blob, "label") >= 0) {
    pcl::PointCloud<pcl::PointXYZL> c;
    pcl::fromPCLPointCloud2(blob, c);
    cloud.labels.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      cloud.points[i] = c[i].getVector3fMap();
      cloud.labels[i] = c[i].label;
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> c;
    pcl::fromPCLPointCloud2(blob, c);
    for (std::size_t i = 0; i < n; ++i) cloud.points[i] = c[i].getVector3fMap();
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (Eigen::Vector3f& p : cloud.points)
    if (!finite(p)) p = Eigen::Vector3f::Constant(nan);
  if (cloud.validPoints() == 0) throw FileError(path, "", "holds no valid point");
  return cloud;
}

CloudMesh meshOrganisedCloud(const OrganisedCloud& cloud, const CloudMeshOptions& o) {
  const std::string& name = cloud.file.empty() ? std::string("the cloud") : cloud.file;
  if (o.step_px < 1) throw InvalidInput(name + ": the triangle step must be at least 1 pixel");
  if (o.smooth_sigma_px < 0.0 || o.smooth_sigma_px > 20.0 || o.smooth_sigma_m < 0.0)
    throw InvalidInput(name + ": the smoothing must be 0 (off) or 0-20 px and a positive depth");
  if (!(o.veil_angle_deg > 0.0 && o.veil_angle_deg < 90.0))
    throw InvalidInput(name + ": the veil angle must be between 0 and 90 degrees");
  if (o.min_piece_triangles < 1)
    throw InvalidInput(name + ": the smallest piece kept must have at least 1 triangle");
  const bool objects = o.keep == CloudMeshOptions::Keep::Objects;
  if (objects && !cloud.hasLabels())
    throw InvalidInput(name +
                       ": has no `label` field, so its objects cannot be told from its table "
                       "(mesh all of it instead)");
  const std::size_t n = cloud.points.size();
  CloudMesh out;
  CloudMeshReport& r = out.report;
  std::vector<int> table_candidates, object_idx;
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(cloud.points[i])) continue;
    ++r.valid_points;
    const int ii = static_cast<int>(i);
    if (!cloud.hasLabels() || isTable(cloud.labels[i])) {
      table_candidates.push_back(ii);
    } else if (isObject(cloud.labels[i])) {
      object_idx.push_back(ii);
    }
  }
  if (objects && object_idx.empty())
    throw InvalidInput(name + ": no point is labelled as an object (label 20 or more)");

  // The levelled frame: y' = -n (down), z' = the camera's axis along the table, x' = y' x z'.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Plane table;
  const bool need_plane = o.level || objects;
  if (need_plane) {
    table = fitTable(cloud, table_candidates, o.table_inlier_m);
    if (table.inliers < 100)
      throw InvalidInput(name + ": no table plane found (" + std::to_string(table.inliers) +
                         " points within " + std::to_string(o.table_inlier_m * 1e3) +
                         " mm of the best plane)");
    r.table_tilt_deg =
        90.0 - std::acos(std::min(1.0, std::abs(table.n.z()))) * 180.0 / 3.14159265358979;
    const Eigen::Vector3d y = -table.n;
    Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - table.n.z() * table.n;
    if (z.norm() < 1e-6)
      throw InvalidInput(name + ": the camera looks straight down on the table: no forward");
    z.normalize();
    const Eigen::Vector3d x = y.cross(z);
    R.row(0) = x.transpose();
    R.row(1) = y.transpose();
    R.row(2) = z.transpose();
    // Origin: the centre of the objects (or of the table's inliers) dropped onto the plane.
    const std::vector<int>& centre_of =
        objects || !object_idx.empty() ? object_idx : table_candidates;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : centre_of) c += cloud.points[static_cast<std::size_t>(i)].cast<double>();
    c /= static_cast<double>(std::max<std::size_t>(1, centre_of.size()));
    origin = c - table.distance(c.cast<float>()) * table.n;
  }
  auto levelled = [&](const Eigen::Vector3f& p) -> Eigen::Vector3d {
    return R * (p.cast<double>() - origin);
  };

  // Which points are meshed.
  std::vector<char> keep(n, 0);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  if (objects) {
    for (int i : object_idx) {
      keep[static_cast<std::size_t>(i)] = 1;
      const Eigen::Vector3d q = levelled(cloud.points[static_cast<std::size_t>(i)]);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    r.object_points = static_cast<int>(object_idx.size());
    for (int i : table_candidates) {
      const Eigen::Vector3d q = levelled(cloud.points[static_cast<std::size_t>(i)]);
      if (q.x() < lo.x() - o.table_margin_m || q.x() > hi.x() + o.table_margin_m ||
          q.z() < lo.z() - o.table_margin_m || q.z() > hi.z() + o.table_margin_m)
        continue;
      keep[static_cast<std::size_t>(i)] = 1;
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(cloud.points[i])) continue;
      keep[i] = 1;
      if (cloud.hasLabels() && isObject(cloud.labels[i])) ++r.object_points;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d q = levelled(cloud.points[i]);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    ++r.kept_points;
    if (need_plane && std::abs(table.distance(cloud.points[i])) <= o.table_inlier_m)
      ++r.table_points;
  }
  if (r.kept_points == 0) throw InvalidInput(name + ": nothing left to mesh");
  r.extent = hi - lo;
  if (need_plane) r.extent.y() = -lo.y();  // height above the table

  // PCL's organised fast mesh on the kept points (the rest NaN), in the camera's frame, where
  // its shadow-edge test looks along the camera's rays. No maximum edge length: in PCL 1.13 one
  // replaces the shadow test's verdict (OrganizedFastMesh::isShadowed).
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  pts->width = static_cast<std::uint32_t>(cloud.width);
  pts->height = static_cast<std::uint32_t>(cloud.height);
  pts->is_dense = false;
  pts->resize(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    (*pts)[i] = keep[i] ? pcl::PointXYZ(p.x(), p.y(), p.z()) : pcl::PointXYZ(nan, nan, nan);
  }
  if (o.smooth_sigma_px > 0.0 && o.smooth_sigma_m > 0.0) smoothAlongRays(cloud, keep, o, *pts);
  pcl::OrganizedFastMesh<pcl::PointXYZ> ofm;
  ofm.setInputCloud(pts);
  ofm.setTrianglePixelSize(o.step_px + 1);  // PCL counts the vertices of an edge, minus one
  ofm.setTriangulationType(pcl::OrganizedFastMesh<pcl::PointXYZ>::TRIANGLE_ADAPTIVE_CUT);
  ofm.useDepthAsDistance(true);
  ofm.setAngleTolerance(static_cast<float>(o.veil_angle_deg * 3.14159265358979 / 180.0));
  ofm.setDistanceTolerance(-1.0f);  // every edge that close to its ray, however short
  std::vector<pcl::Vertices> polygons;
  ofm.reconstruct(polygons);

  // Connected pieces (triangles sharing a point), by union-find over the cloud's points.
  std::vector<int> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<int>(i);
  const auto find = [&](int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  };
  for (const pcl::Vertices& poly : polygons) {
    if (poly.vertices.size() != 3) continue;
    const int a = find(static_cast<int>(poly.vertices[0]));
    for (std::size_t k = 1; k < 3; ++k) {
      const int b = find(static_cast<int>(poly.vertices[k]));
      if (a != b) parent[static_cast<std::size_t>(b)] = a;
    }
  }
  std::vector<int> piece_triangles(n, 0);
  for (const pcl::Vertices& poly : polygons)
    if (poly.vertices.size() == 3)
      ++piece_triangles[static_cast<std::size_t>(find(static_cast<int>(poly.vertices[0])))];
  for (std::size_t i = 0; i < n; ++i)
    if (piece_triangles[i] > 0 && piece_triangles[i] < o.min_piece_triangles) ++r.pieces_dropped;

  // Compact: only the used points become vertices.
  std::vector<int> index(n, -1);
  TriangleMesh& mesh = out.mesh;
  for (const pcl::Vertices& poly : polygons) {
    if (poly.vertices.size() != 3) continue;
    if (piece_triangles[static_cast<std::size_t>(find(static_cast<int>(poly.vertices[0])))] <
        o.min_piece_triangles)
      continue;
    std::array<std::uint32_t, 3> t{};
    for (int k = 0; k < 3; ++k) {
      const auto src = static_cast<std::size_t>(poly.vertices[static_cast<std::size_t>(k)]);
      if (index[src] < 0) {
        index[src] = static_cast<int>(mesh.vertices.size());
        const pcl::PointXYZ& q = (*pts)[src];
        const Eigen::Vector3f p(q.x, q.y, q.z);
        mesh.vertices.push_back(o.level ? levelled(p).cast<float>() : p);
      }
      t[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(index[src]);
    }
    mesh.triangles.push_back(t);
  }
  r.vertices = static_cast<int>(mesh.vertices.size());
  r.triangles = static_cast<int>(mesh.triangles.size());
  if (r.triangles == 0)
    throw InvalidInput(name + ": no triangle could be made (too few neighbouring valid points)");
  return out;
}

void savePly(const std::string& path, const TriangleMesh& mesh,
             const std::vector<std::string>& comments) {
  const std::string tmp = path + ".part";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw FileError(path, "", "cannot be written");
    f << "ply\nformat binary_little_endian 1.0\n";
    for (const std::string& c : comments) f << "comment " << c << "\n";
    f << "element vertex " << mesh.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << mesh.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Eigen::Vector3f& p : mesh.vertices) {
      const float xyz[3] = {p.x(), p.y(), p.z()};
      f.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    }
    for (const auto& t : mesh.triangles) {
      const unsigned char three = 3;
      f.write(reinterpret_cast<const char*>(&three), 1);
      const std::int32_t idx[3] = {static_cast<std::int32_t>(t[0]), static_cast<std::int32_t>(t[1]),
                                   static_cast<std::int32_t>(t[2])};
      f.write(reinterpret_cast<const char*>(idx), sizeof idx);
    }
    if (!f) {
      f.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw FileError(path, "", "cannot be written (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw FileError(path, "", "cannot be written: " + ec.message());
  }
}

}  // namespace air::sim
