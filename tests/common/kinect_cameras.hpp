#pragma once
// The camera models the tests share (tests/depth, tests/sim).
#include "geometry/pinhole_camera.hpp"

namespace air::test {

/// A Kinect v2 depth camera with its typical factory distortion (as the virtual rig's).
inline PinholeCamera kinectV2DepthCamera() {
  PinholeCamera c;
  c.width = 512;
  c.height = 424;
  c.fx = c.fy = 365.5;
  c.cx = 255.5;
  c.cy = 211.5;
  c.dist = {0.09, -0.27, 0.0, 0.0, 0.09};
  return c;
}

}  // namespace air::test
