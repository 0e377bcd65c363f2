#pragma once
// Places pass 1's virtual screen (design.md §5) so that the eye sees the whole projected
// footprint through it.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/virtual_screen.hpp"

namespace air {

struct ScreenFitOptions {
  /// Added on each side, as a fraction of the fitted width and height (default 5 %): content
  /// near the footprint's edge keeps its bilinear neighbours and small head motion is absorbed.
  double margin = 0.05;
  /// Width / height of the rectangle; > 0 grows the shorter side to it (use W1 / H1 for square
  /// pass-1 pixels), 0 (default) keeps the tight fit.
  double aspect = 0.0;

  /// Empty when valid; otherwise the offending field.
  std::string invalidReason() const;
};

/// A rectangle facing the eye (its normal points at the eye along the mean direction to the
/// footprint) at the footprint's mean distance, its up as close as possible to `up_hint`, that
/// covers every footprint point as seen from the eye, plus the margin.
///
/// Why facing the eye rather than lying on the surface's dominant plane: the pass-1 image then
/// samples the view of the footprint uniformly in angle, whatever the surface, and the frustum
/// never degenerates when the eye sees the surface at a grazing angle or the surface has no
/// dominant plane (a curtain, a corner). The content's appearance does not depend on where the
/// screen is, only its sampling does.
///
/// Throws InvalidInput when there are no points, when a point is not in front of the eye (more
/// than 90° off the mean direction), or when `up_hint` is zero.
VirtualScreen fitVirtualScreen(const Eigen::Vector3d& eye,
                               const std::vector<Eigen::Vector3d>& footprint,
                               const Eigen::Vector3d& up_hint,
                               const ScreenFitOptions& options = {});

}  // namespace air
