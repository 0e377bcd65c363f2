#pragma once
// Constant-velocity Kalman filter of one eye position in world (3D position and velocity).
// Process noise is white acceleration with spectral density q (m²/s³): over dt it adds
// q·[dt³/3, dt²/2; dt²/2, dt] per axis. Measurement noise is the measurement's own covariance
// (from the head fit, so it follows the depth noise at that range). predictPosition(t) is where
// the eye will be at display time t.
#include <Eigen/Core>
#include <string>

#include "ports/clock.hpp"

namespace air::tracking {

struct EyeFilterOptions {
  /// White-acceleration spectral density, m²/s³: a walking head's velocity changes by about
  /// sqrt(q · 1 s) = 0.7 m/s within a second (starting, stopping, turning).
  double acceleration_psd = 0.5;
  /// Velocity uncertainty of a new track (m/s, per axis): a person walks at up to ~2 m/s.
  double initial_velocity_sigma = 1.0;
  /// Longest extrapolation predictPosition() does (s); beyond, the velocity is not trusted.
  double max_prediction = 0.5;

  std::string invalidReason() const;
};

class EyeFilter {
 public:
  explicit EyeFilter(const EyeFilterOptions& options = {});

  /// Starts at `position` (covariance `r`) with zero velocity at time t.
  void reset(Timestamp t, const Eigen::Vector3d& position, const Eigen::Matrix3d& r);
  /// Moves the state to time t (t earlier than time() is ignored: frames never go back).
  void predict(Timestamp t);
  /// Fuses a measurement of the position at time() with covariance r.
  void update(const Eigen::Vector3d& z, const Eigen::Matrix3d& r);
  /// Squared Mahalanobis distance of a measurement from the predicted position.
  double mahalanobis2(const Eigen::Vector3d& z, const Eigen::Matrix3d& r) const;

  bool initialized() const { return initialized_; }
  Timestamp time() const { return time_; }
  Eigen::Vector3d position() const { return x_.head<3>(); }
  Eigen::Vector3d velocity() const { return x_.tail<3>(); }
  Eigen::Matrix3d positionCovariance() const { return p_.topLeftCorner<3, 3>(); }
  /// The position extrapolated to time t (at most max_prediction ahead), state unchanged.
  Eigen::Vector3d predictPosition(Timestamp t) const;

 private:
  EyeFilterOptions options_;
  bool initialized_ = false;
  Timestamp time_ = 0;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> p_ = Eigen::Matrix<double, 6, 6>::Identity();
};

}  // namespace air::tracking
