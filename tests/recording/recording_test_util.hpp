#pragma once
// Helpers shared by the recording and CLI tests: temporary folders, a deterministic synthetic
// RGB-D source, and a byte-for-byte comparison of two folder trees.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "ports/device_ports.hpp"

namespace air::rec::testing {

namespace fs = std::filesystem;

/// A fresh, empty folder under the system temp dir, removed when the object goes.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::random_device rd;
    path_ = fs::temp_directory_path() /
            ("air_test_" + tag + "_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  std::string operator/(const std::string& p) const { return (path_ / p).string(); }

 private:
  fs::path path_;
};

inline std::string readBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary | std::ios::ate);
  std::string bytes(static_cast<std::size_t>(f.tellg()), '\0');
  f.seekg(0);
  f.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

inline void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << bytes;
}

/// Every regular file under `root`, relative path -> bytes.
inline std::map<std::string, std::string> treeBytes(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = readBytes(e.path());
  return out;
}

/// Asserts that both trees hold the same files with the same bytes; returns the file count.
inline std::size_t expectIdenticalTrees(const fs::path& a, const fs::path& b) {
  const auto ta = treeBytes(a);
  const auto tb = treeBytes(b);
  for (const auto& [name, bytes] : ta) {
    const auto it = tb.find(name);
    if (it == tb.end()) {
      ADD_FAILURE() << name << " is in " << a << " but not in " << b;
      continue;
    }
    EXPECT_TRUE(bytes == it->second)
        << name << " differs (" << bytes.size() << " vs " << it->second.size() << " bytes)";
  }
  for (const auto& [name, bytes] : tb)
    if (!ta.count(name)) ADD_FAILURE() << name << " is in " << b << " but not in " << a;
  return ta.size();
}

/// Deterministic RGB-D frames with everything a depth quantizer must handle: smooth surfaces,
/// holes (0), NaN, negative values, depths beyond the 16-bit range, values exactly half a
/// quantum apart; timestamps with sub-microsecond parts and color stamped apart from depth.
class SyntheticSource final : public RgbdSource {
 public:
  SyntheticSource(std::string name, cv::Size depth_size, cv::Size color_size, std::uint32_t seed,
                  Timestamp start, Timestamp period)
      : name_(std::move(name)), rng_(seed), cv_rng_(seed), start_(start), period_(period) {
    intrinsics_.depth = PinholeCamera::fromFov(depth_size.width, depth_size.height, 70.0);
    intrinsics_.depth.dist = {0.1, -0.05, 0.001, -0.002, 0.01};
    intrinsics_.color = PinholeCamera::fromFov(color_size.width, color_size.height, 84.1);
    intrinsics_.color_from_depth.translate(Eigen::Vector3d(-0.052, 0.0013, 0.0007));
    intrinsics_.color_from_depth.rotate(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()));
  }

  std::string name() const override { return name_; }
  RgbdIntrinsics intrinsics() const override { return intrinsics_; }

  std::optional<RgbdFrame> grab() override {
    RgbdFrame f;
    f.sequence = next_;
    // Jitter of a few hundred ns: timestamps that no microsecond format keeps.
    f.depth_time =
        start_ + static_cast<Timestamp>(next_) * period_ + static_cast<Timestamp>(rng_() % 1000);
    f.color_time = f.depth_time + 1234 + static_cast<Timestamp>(rng_() % 77);
    f.depth.create(intrinsics_.depth.size(), CV_32FC1);
    std::uniform_real_distribution<float> noise(-0.01f, 0.01f);
    for (int r = 0; r < f.depth.rows; ++r)
      for (int c = 0; c < f.depth.cols; ++c) {
        float d = 1.0f + 0.002f * static_cast<float>(r) + 0.001f * static_cast<float>(c) +
                  0.01f * static_cast<float>(next_) + noise(rng_);
        const int k = (r * 7 + c * 13 + static_cast<int>(next_)) % 97;
        if (k == 0) d = 0.0f;
        if (k == 1) d = std::numeric_limits<float>::quiet_NaN();
        if (k == 2) d = -0.5f;
        if (k == 3) d = 14.0f;                                      // beyond 65535 / 5000 m
        if (k == 4) d = static_cast<float>((2 * c + 1) / 10000.0);  // n + 1/2 quanta
        if (k == 5) d = 65535.0f / 5000.0f;                         // the largest value kept
        f.depth.at<float>(r, c) = d;
      }
    f.color.create(intrinsics_.color.size(), CV_8UC3);
    cv_rng_.fill(f.color, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
    ++next_;
    return f;
  }

 private:
  std::string name_;
  RgbdIntrinsics intrinsics_;
  std::mt19937 rng_;
  cv::RNG cv_rng_;
  Timestamp start_;
  Timestamp period_;
  std::uint64_t next_ = 0;
};

}  // namespace air::rec::testing
