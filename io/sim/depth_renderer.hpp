#pragma once
// Renders a depth sensor's frame by casting one ray per pixel through the World, then applying
// the sensor model (sim/depth_sensor_model.hpp): lateral jitter, the emitter's shadow, flying
// pixels at edges, the systematic errors (time of flight: wiggling, per-pixel offsets, albedo
// bias, multipath; structured light: edge fattening, noise correlated over the matcher's window;
// both: warm-up drift), axial noise, quantization, dropouts and range limits.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/depth_correction.hpp"
#include "sim/depth_sensor_model.hpp"
#include "sim/noise_hash.hpp"
#include "sim/sensor_rays.hpp"

namespace air::sim {

class World;

class DepthRenderer {
 public:
  /// `noise_scale` multiplies the random figures (axial and lateral noise, random dropouts,
  /// flying pixels); the geometric ones (grazing dropouts, shadow, quantization, range) stay.
  /// The systematic errors do not follow it (they are not noise), except the correlated part of
  /// the structured-light noise, which is a share of its σ. `unit` draws what is the same in
  /// every frame of one camera (its per-pixel offsets and wiggling phase): the virtual rig passes
  /// NoiseStream(seed, stream, kUnitFrame), so they depend on the seed and camera alone.
  DepthRenderer(const DepthSensorModel& model, const PinholeCamera& camera,
                double noise_scale = 1.0, const NoiseStream& unit = NoiseStream(0, 0, kUnitFrame));

  /// The frame number of a camera's unit draws (never a frame's sequence number).
  static constexpr std::uint64_t kUnitFrame = ~std::uint64_t{0};

  /// Depth image (CV_32FC1, z in metres, 0 = invalid) at the camera's size, seen from
  /// `world_from_camera` at the rig's simulated time `time_s` (the warm-up drift is that of a
  /// camera on for model.errors.warmup_elapsed_s + time_s). Deterministic for a NoiseStream.
  /// `infrared`, where given and the model is a time-of-flight camera's, receives its amplitude
  /// image (CV_8UC1, at the depth image's pixels; see infraredLevel), else is left empty.
  cv::Mat render(const World& world, const Eigen::Isometry3d& world_from_camera,
                 const NoiseStream& noise, double time_s = 0.0, cv::Mat* infrared = nullptr) const;

  /// A time-of-flight camera's infrared amplitude (8-bit grey levels, before noise) of a surface
  /// of albedo `albedo` (standing in for its near-infrared reflectance, as the albedo bias's) at
  /// `range` metres from the camera, seen at cos(incidence) `cosine` on a ray `off_axis_cos` off
  /// the optical axis: the camera's own illumination, falling with the square of the range, with
  /// Lambert's cosine and its emitter's spread (cos² off axis); a white (0.85) surface square on at
  /// 1 m gives 200 levels, saturating nearer than 0.9 m (a Kinect v2's amplitude image, scaled to
  /// 8 bits as its viewers do).
  static double infraredLevel(double albedo, double range, double cosine, double off_axis_cos);
  /// The amplitude's noise (grey levels): shot noise of sqrt(level / 2) and a read noise of 1.
  static double infraredSigma(double level);

  const DepthSensorModel& model() const { return model_; }
  /// The model with its random figures multiplied by the noise scale: what render() applies.
  const DepthSensorModel& scaledModel() const { return scaled_; }
  const PinholeCamera& camera() const { return rays_.camera(); }
  /// This unit's range bias (its wiggling) as the depth correction a perfect calibration would
  /// find, over 0.3-10 m: the truth's depth_correction. Empty without wiggling.
  DepthCorrection trueRangeBias() const;

 private:
  // The model's angular terms tabulated against cos(incidence) (kCosBins + 1 entries, linear
  // interpolation): the per-pixel acos, cos, sqrt and exp otherwise cost more than the ray.
  static constexpr int kCosBins = 4096;
  float angular(const std::vector<float>& table, float cosine) const;

  DepthSensorModel model_;
  DepthSensorModel scaled_;
  SensorRays rays_;
  std::vector<float> cos_factor_;      // g(θ) of axialSigma
  std::vector<float> grazing_ratio2_;  // (θ / (π/2 − θ))² of axialSigma
  std::vector<float> angle_dropout_;   // dropoutProbability(θ)
  double wiggling_phase_ = 0.0;        // the unit's φ of wigglingBias
  std::vector<float> pixel_offsets_;   // the unit's fixed offset per pixel (metres); empty = none
};

}  // namespace air::sim
