// SCRATCH (to be removed)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"
int main() {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  air::sim::VirtualRig rig(air::sim::loadScene("calibration"), 1);
  for (int i = 0; i < 6; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto f = rig.front().grab();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("front grab %.3f s\n", s);
  }
  return 0;
}
