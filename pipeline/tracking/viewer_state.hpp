#pragma once
// What the renderer acts on (design.md §5): the eye to render from, predicted to display time,
// how sure the tracker is, and how much of the content to show. When the primary user's track
// loses confidence the last good eye is HELD (the view does not jump or drift) and the content
// fades out over a set time; when a user is (re-)acquired it fades back in.
#include <Eigen/Core>

#include "ports/clock.hpp"

namespace air::tracking {

struct ViewerState {
  Timestamp time = 0;   ///< the display time this state is for
  bool valid = false;   ///< an eye exists (live or held); false before anyone was tracked
  bool live = false;    ///< following the primary user now; false: holding the last good eye
  int primary_id = -1;  ///< the primary user's track, -1 when none
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();  ///< world, metres
  double confidence = 0.0;  ///< the primary track's confidence in [0, 1], 0 when none
  double fade = 0.0;        ///< content opacity in [0, 1]: multiply the projected image by it
};

}  // namespace air::tracking
