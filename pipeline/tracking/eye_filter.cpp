#include "tracking/eye_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <utility>

#include "geometry/errors.hpp"

namespace air::tracking {

std::string EyeFilterOptions::invalidReason() const {
  if (!(acceleration_psd > 0.0)) return "filter.acceleration_psd: must be > 0 m^2/s^3";
  if (!(initial_velocity_sigma > 0.0)) return "filter.initial_velocity_sigma: must be > 0 m/s";
  if (!(max_prediction >= 0.0)) return "filter.max_prediction: must be >= 0 seconds";
  return {};
}

EyeFilter::EyeFilter(const EyeFilterOptions& options) : options_(options) {
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("head tracking options: " + reason);
}

void EyeFilter::reset(Timestamp t, const Eigen::Vector3d& position, const Eigen::Matrix3d& r) {
  initialized_ = true;
  time_ = t;
  x_.setZero();
  x_.head<3>() = position;
  p_.setZero();
  p_.topLeftCorner<3, 3>() = r;
  const double v2 = options_.initial_velocity_sigma * options_.initial_velocity_sigma;
  p_.bottomRightCorner<3, 3>() = v2 * Eigen::Matrix3d::Identity();
}

void EyeFilter::predict(Timestamp t) {
  if (!initialized_ || t <= time_) return;
  const double dt = toSeconds(t - time_);
  Eigen::Matrix<double, 6, 6> f = Eigen::Matrix<double, 6, 6>::Identity();
  f.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  const double q = options_.acceleration_psd;
  Eigen::Matrix<double, 6, 6> qm = Eigen::Matrix<double, 6, 6>::Zero();
  qm.topLeftCorner<3, 3>() = q * dt * dt * dt / 3.0 * Eigen::Matrix3d::Identity();
  qm.topRightCorner<3, 3>() = q * dt * dt / 2.0 * Eigen::Matrix3d::Identity();
  qm.bottomLeftCorner<3, 3>() = qm.topRightCorner<3, 3>();
  qm.bottomRightCorner<3, 3>() = q * dt * Eigen::Matrix3d::Identity();
  x_ = f * x_;
  p_ = f * p_ * f.transpose() + qm;
  time_ = t;
}

double EyeFilter::mahalanobis2(const Eigen::Vector3d& z, const Eigen::Matrix3d& r) const {
  const Eigen::Matrix3d s = p_.topLeftCorner<3, 3>() + r;
  const Eigen::Vector3d y = z - x_.head<3>();
  return y.dot(s.ldlt().solve(y));
}

void EyeFilter::update(const Eigen::Vector3d& z, const Eigen::Matrix3d& r) {
  if (!initialized_) {
    reset(time_, z, r);
    return;
  }
  const Eigen::Matrix3d s = p_.topLeftCorner<3, 3>() + r;
  const Eigen::Matrix<double, 6, 3> pht = p_.leftCols<3>();
  // K = P H^T S^-1, with S symmetric positive definite.
  const Eigen::Matrix<double, 6, 3> k = s.ldlt().solve(pht.transpose()).transpose();
  x_ += k * (z - x_.head<3>());
  // Joseph form keeps P symmetric positive definite.
  Eigen::Matrix<double, 6, 6> ikh = Eigen::Matrix<double, 6, 6>::Identity();
  ikh.leftCols<3>() -= k;
  p_ = ikh * p_ * ikh.transpose() + k * r * k.transpose();
}

Eigen::Vector3d EyeFilter::predictPosition(Timestamp t) const {
  const double dt = std::clamp(toSeconds(t - time_), 0.0, options_.max_prediction);
  return x_.head<3>() + dt * x_.tail<3>();
}

}  // namespace air::tracking
