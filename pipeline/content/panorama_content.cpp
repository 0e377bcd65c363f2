#include "content/panorama_content.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

std::string PanoramaOptions::invalidReason() const {
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) return "radius_m: must be positive";
  if (longitude_segments < 8) return "longitude_segments: must be at least 8";
  if (latitude_segments < 4) return "latitude_segments: must be at least 4";
  if (!std::isfinite(yaw_rad)) return "yaw_rad: must be finite";
  if (!(std::abs(pitch_rad) < 0.5 * kPi)) return "pitch_rad: must be within (-pi/2, pi/2)";
  return {};
}

Eigen::Matrix3d worldFromPanorama(const Eigen::Vector3d& world_up, const PanoramaOptions& options) {
  if (!world_up.allFinite() || std::abs(world_up.norm() - 1.0) > 1e-3)
    throw InvalidInput("panorama: world up must be a unit vector");
  const Eigen::Vector3d up = world_up.normalized();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  // Within ~8 deg of vertical the rig's forward has no meaningful horizontal direction.
  if (std::abs(z.dot(up)) > 0.99)
    throw InvalidInput("panorama: world up lies along the world z axis (no forward direction)");
  const Eigen::Vector3d forward = (z - z.dot(up) * up).normalized();
  const Eigen::Vector3d right = forward.cross(up);
  Eigen::Matrix3d basis;  // panorama-local (x right, y up, z forward) to world
  basis << right, up, forward;
  const double cp = std::cos(options.pitch_rad), sp = std::sin(options.pitch_rad);
  const double cy = std::cos(options.yaw_rad), sy = std::sin(options.yaw_rad);
  Eigen::Matrix3d pitch, yaw;  // map forward (0,0,1) to (0, sin p, cos p), then to lon = yaw
  pitch << 1, 0, 0, 0, cp, sp, 0, -sp, cp;
  yaw << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
  // p_panorama = yaw * pitch * p_local, so world = basis * (yaw * pitch)^T * p_panorama.
  return basis * pitch.transpose() * yaw.transpose();
}

Eigen::Vector2d panoramaLonLat(const Eigen::Vector3d& world_direction,
                               const Eigen::Matrix3d& world_from_panorama) {
  const Eigen::Vector3d p = (world_from_panorama.transpose() * world_direction).normalized();
  return {std::atan2(p.x(), p.z()), std::asin(std::clamp(p.y(), -1.0, 1.0))};
}

Eigen::Vector3d panoramaDirection(double lon, double lat,
                                  const Eigen::Matrix3d& world_from_panorama) {
  const Eigen::Vector3d p(std::cos(lat) * std::sin(lon), std::sin(lat),
                          std::cos(lat) * std::cos(lon));
  return world_from_panorama * p;
}

Eigen::Vector2d panoramaUv(double lon, double lat) {
  return {0.5 + lon / (2.0 * kPi), 0.5 - lat / kPi};
}

// ------------------------------------------------------------------ PanoramaContent

PanoramaContent PanoramaContent::load(const std::string& path, int max_width) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw FileError(path, "", "panorama image not found");
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw FileError(path, "", std::string("panorama image cannot be decoded: ") + e.what());
  }
  if (image.empty())
    throw FileError(path, "",
                    "not a readable image (use an equirectangular JPEG or PNG; the file is "
                    "truncated, corrupt or of another format)");
  if (max_width > 0 && image.cols > max_width) {
    const double f = static_cast<double>(max_width) / image.cols;
    cv::Mat small;
    cv::resize(image, small, cv::Size(max_width, std::max(1, cvRound(image.rows * f))), 0, 0,
               cv::INTER_AREA);
    image = small;
  }
  return PanoramaContent(image, std::filesystem::path(path).stem().string());
}

PanoramaContent::PanoramaContent(const cv::Mat& equirectangular, std::string name)
    : name_(std::move(name)) {
  if (equirectangular.empty()) throw InvalidInput("panorama: the image is empty");
  cv::Mat img = equirectangular;
  if (img.depth() == CV_16U) {
    img.convertTo(img, CV_8U, 1.0 / 257.0);
  } else if (img.depth() != CV_8U) {
    throw InvalidInput("panorama: the image must be 8 or 16 bit per channel");
  }
  if (img.channels() == 1) {
    cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  } else if (img.channels() == 4) {
    cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  } else if (img.channels() != 3) {
    throw InvalidInput("panorama: the image must have 1, 3 or 4 channels");
  }
  image_ = img;
}

ContentScene PanoramaContent::scene(const Eigen::Vector3d& eye, const Eigen::Vector3d& world_up,
                                    const PanoramaOptions& options) const {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("panorama options: " + why);
  if (!eye.allFinite()) throw InvalidInput("panorama: the eye position is not finite");
  const Eigen::Matrix3d m = worldFromPanorama(world_up, options);
  const int n = options.longitude_segments, rows = options.latitude_segments;
  const double r = options.radius_m;

  ContentMesh mesh;
  const auto ring = static_cast<std::size_t>(n) + 1U;
  mesh.positions.reserve(ring * static_cast<std::size_t>(rows - 1) +
                         2 * static_cast<std::size_t>(n));
  mesh.uv.reserve(mesh.positions.capacity());
  const auto add = [&](double lon, double lat, double u, double v) {
    mesh.positions.emplace_back((eye + r * panoramaDirection(lon, lat, m)).cast<float>());
    mesh.uv.emplace_back(static_cast<float>(u), static_cast<float>(v));
  };
  // The north pole: one vertex per segment at its middle u (indices 0 .. n-1).
  for (int k = 0; k < n; ++k) add(0.0, 0.5 * kPi, (k + 0.5) / n, 0.0);
  // Rows 1 .. rows-1; column n repeats column 0's position with u = 1 (the seam).
  for (int j = 1; j < rows; ++j) {
    const double lat = 0.5 * kPi - kPi * j / rows;
    for (int i = 0; i <= n; ++i)
      add(-kPi + 2.0 * kPi * i / n, lat, static_cast<double>(i) / n, static_cast<double>(j) / rows);
  }
  const int south = n + (rows - 1) * (n + 1);
  for (int k = 0; k < n; ++k) add(0.0, -0.5 * kPi, (k + 0.5) / n, 1.0);

  // Orders chosen so that (p1 - p0) x (p2 - p0) points at the eye (tests check it).
  const auto at = [n](int j, int i) { return n + (j - 1) * (n + 1) + i; };
  mesh.triangles.reserve(2U * static_cast<std::size_t>(n) * static_cast<std::size_t>(rows - 1));
  for (int k = 0; k < n; ++k) mesh.triangles.emplace_back(k, at(1, k), at(1, k + 1));
  for (int j = 1; j + 1 < rows; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = at(j, i), b = at(j, i + 1), c = at(j + 1, i + 1), d = at(j + 1, i);
      mesh.triangles.emplace_back(a, d, c);
      mesh.triangles.emplace_back(a, c, b);
    }
  for (int k = 0; k < n; ++k)
    mesh.triangles.emplace_back(at(rows - 1, k + 1), at(rows - 1, k), south + k);
  mesh.texture = 0;

  ContentScene out;
  out.name = name_;
  out.meshes.push_back(std::move(mesh));
  out.textures.push_back(image_);
  return out;
}

}  // namespace air
