#pragma once
// The CPU reference renderer's rasteriser: z-buffered triangles into a visibility buffer
// (nearest triangle and its 1/w per pixel), which the passes then shade exactly (perspective-
// correct attributes come from the triangle's homogeneous coordinates, not from the raster).
// Exact and deterministic: vertices snap to 1/256 pixel and edge functions are 64-bit integers
// with the top-left fill rule, so triangles sharing an edge cover each pixel centre once; equal
// depths keep the earlier triangle; bands of rows run in parallel and the result does not depend
// on the thread count.
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace air {

/// Per pixel: the nearest triangle and its 1/w there (w: clip w, the distance along the view
/// axis for the projection matrices of pass 1 and pass 2).
struct VisibilityBuffer {
  cv::Mat inv_w;     ///< CV_32F, 0 where nothing was drawn
  cv::Mat triangle;  ///< CV_32S, the input triangle's index, -1 where nothing was drawn
};

class TriangleRasterizer {
 public:
  /// Rasterises `triangles` (indices into `clip`) into `out` (width x height). `clip` holds each
  /// vertex in OpenGL clip coordinates (visible where -w <= x, y, z <= w); NDC (x, y) lands on
  /// pixel ((x + 1) W / 2 - 0.5, (1 - y) H / 2 - 0.5), row 0 at the top. Pixels are covered
  /// where their centre is; triangles are clipped against the near and far planes (and a guard
  /// band), never culled by their winding.
  void rasterize(const std::vector<Eigen::Vector4d>& clip,
                 const std::vector<Eigen::Vector3i>& triangles, int width, int height,
                 VisibilityBuffer& out);

 private:
  struct ScreenVertex {
    std::int32_t x = 0;  // snapped pixel * 256: coverage
    std::int32_t y = 0;
    double px = 0.0;  // exact pixel position: depth interpolation
    double py = 0.0;
    double inv_w = 0.0;
  };
  struct Extra {  // a triangle made by clipping
    ScreenVertex v[3];
    std::int32_t source = 0;
  };
  std::vector<ScreenVertex> screen_;
  std::vector<std::uint8_t> codes_;
  std::vector<std::vector<std::int32_t>> bins_;       // [chunk * bands + band]
  std::vector<std::vector<std::int32_t>> clip_list_;  // [chunk]
  std::vector<Extra> extra_;
  std::vector<std::vector<std::int32_t>> extra_bins_;  // [band]
};

}  // namespace air
