#pragma once
// Rotation about an arbitrary axis: the paper's matrix R(theta) for a unit axis (x, y, z), and
// its generalisation to a line (an axis through a point), which the full motor model needs.
#include <Eigen/Geometry>

namespace air {

/// The paper's rotation matrix R(theta) about the unit axis (x, y, z), written out term by term
/// as in the paper (Rodrigues' formula). `unit_axis` must have unit length.
Eigen::Matrix3d rotationAboutAxis(const Eigen::Vector3d& unit_axis, double theta);

/// Rigid motion rotating by `theta` about the line through `point` with unit direction `unit_axis`:
/// p -> R (p - point) + point.
Eigen::Isometry3d rotationAboutLine(const Eigen::Vector3d& unit_axis, const Eigen::Vector3d& point,
                                    double theta);

/// Signed angle of the rotation about `unit_axis` that takes the component of `from` orthogonal
/// to the axis onto that of `to` (Paden-Kahan subproblem 1). Result in (-pi, pi].
double angleAboutAxis(const Eigen::Vector3d& unit_axis, const Eigen::Vector3d& from,
                      const Eigen::Vector3d& to);

}  // namespace air
