#pragma once
// The virtual world as Embree sees it: every shape of a scene tessellated into triangles, with
// materials, at a given time. Embree stays out of this header.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>

#include "sim/scene.hpp"

namespace air::sim {

struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();  ///< need not be unit
  float tnear = 0.0f;
  float tfar = std::numeric_limits<float>::infinity();
  /// Angular size of the pixel the ray samples (radians), for filtering printed textures; 0 = none.
  float spread = 0.0f;
};

struct Hit {
  bool valid = false;
  float t = 0.0f;  ///< distance in units of |direction|
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  ///< unit, geometric, facing the ray origin
  Eigen::Vector3f albedo = Eigen::Vector3f::Zero();  ///< linear RGB, filtered over the footprint
  std::uint32_t object = 0;                          ///< index into World::objectNames()
};

class World {
 public:
  explicit World(const SceneDescription& scene);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Moves people and sheets to time `t` (seconds); rebuilds only what moved.
  void setTime(double t);
  double time() const;
  /// Places board `board` at its pose `pose` (-1 hides it).
  void setBoardPose(int board, int pose);

  /// Closest hits of `n` rays on up to `max_threads` threads (callers that already run in
  /// parallel pass 1); deterministic whatever the thread count.
  void intersect(const Ray* rays, Hit* hits, std::size_t n, unsigned max_threads = 2) const;
  /// The same without evaluating materials (Hit::albedo stays zero): what a depth sensor needs.
  void intersectGeometry(const Ray* rays, Hit* hits, std::size_t n, unsigned max_threads = 2) const;
  /// For each ray, whether anything lies between tnear and tfar.
  void occluded(const Ray* rays, std::uint8_t* blocked, std::size_t n,
                unsigned max_threads = 2) const;

  const SceneDescription& scene() const;
  const std::vector<std::string>& objectNames() const;
  std::size_t triangleCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air::sim
