#pragma once
// The CPU reference of the distortion correction (design.md §5): exact and deterministic, used
// by tests and `air eval`, and fast enough to run live at 1080p on two cores. Conventions are
// those of correction_renderer.hpp. Passes run in parallel (cv::parallel_for_) over bands of
// rows; the result does not depend on the thread count.
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "projection/correction_renderer.hpp"
#include "projection/predistortion_map.hpp"
#include "projection/triangle_rasterizer.hpp"

namespace air {

class CpuCorrectionRenderer final : public CorrectionRenderer {
 public:
  /// Wall-clock milliseconds of each stage of the last render().
  struct Timings {
    double pass1_ms = 0;         ///< content from the eye
    double pass2_raster_ms = 0;  ///< surface from the projector: visibility
    double pass2_shade_ms = 0;   ///< surface points through pass 1
    double predistort_ms = 0;    ///< lens pre-distortion (and building its map when new)
    double total_ms = 0;
  };

  cv::Mat render(const CorrectionInputs& inputs) override;
  std::string name() const override { return "cpu"; }

  /// Pass 1 alone: the content as the eye sees it through the virtual screen (W1 x H1 BGR).
  cv::Mat renderPass1(const ContentScene& content, const OffAxisView& view, double ambient);

  /// The last render's stages: pass 1's image, the ideal projector image (the camera it was
  /// rendered with: idealCamera()), and the times. The next render() overwrites the images.
  const cv::Mat& pass1() const { return pass1_; }
  const cv::Mat& ideal() const { return ideal_; }
  const PinholeCamera& idealCamera() const { return ideal_camera_; }
  const Timings& timings() const { return timings_; }

 private:
  void renderPass1Into(const ContentScene& content, const OffAxisView& view, double ambient,
                       cv::Mat& out);
  void renderIdeal(const CorrectionInputs& in);

  TriangleRasterizer raster1_;
  TriangleRasterizer raster2_;
  VisibilityBuffer vis1_;
  VisibilityBuffer vis2_;
  std::unique_ptr<PredistortionMap> map_;
  PinholeCamera ideal_camera_;
  cv::Mat pass1_;
  cv::Mat ideal_;
  cv::Mat output_;
  Timings timings_;
  // Pass 1 scratch: every content mesh flattened.
  std::vector<Eigen::Vector4d> clip_;
  std::vector<Eigen::Vector3i> triangles_;
  std::vector<std::int32_t> triangle_mesh_;
  std::vector<std::int32_t> vertex_offset_;
  std::vector<Eigen::Matrix3d> inverse_;
};

}  // namespace air
