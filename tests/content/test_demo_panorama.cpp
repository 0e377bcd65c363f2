// The shipped demo panorama is what the committed generator makes, and it loads as a panorama.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "content/panorama_content.hpp"
#include "content_test_util.hpp"

namespace air {
namespace {

const std::string kShipped = std::string(AIR_RESOURCE_DIR_FOR_TESTS) + "/content/demo_panorama.jpg";

TEST(DemoPanorama, ShippedImageIsTheGeneratorsOutput) {
  const test::TempDir dir("demo_panorama");
  const std::string out = dir.file("regenerated.png");  // lossless: only the JPEG's loss differs
  const std::string cmd = std::string("\"") + AIR_MAKE_DEMO_PANORAMA + "\" \"" + out + "\"";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const cv::Mat made = cv::imread(out, cv::IMREAD_COLOR);
  const cv::Mat shipped = cv::imread(kShipped, cv::IMREAD_COLOR);
  ASSERT_FALSE(shipped.empty()) << kShipped;
  ASSERT_EQ(made.size(), shipped.size());
  EXPECT_EQ(shipped.size(), cv::Size(2048, 1024));  // equirectangular 2:1
  // JPEG at quality 90 leaves ~1 grey level of mean error and PSNR ~40 dB on this picture; a
  // changed generator (a moved sun, other buildings) gives tens of levels where it changed.
  cv::Mat diff;
  cv::absdiff(made, shipped, diff);
  const cv::Scalar mean = cv::mean(diff);
  EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3.0, 2.0);
  EXPECT_GT(cv::PSNR(made, shipped), 34.0);
  // Small enough to ship.
  EXPECT_LT(std::filesystem::file_size(kShipped), 400U * 1024U);
}

TEST(DemoPanorama, LoadsAndShowsTheFrontLabelAhead) {
  const PanoramaContent pano = PanoramaContent::load(kShipped);
  EXPECT_EQ(pano.image().size(), cv::Size(2048, 1024));
  // The horizon ahead (image centre, just below the middle row) carries the white "0 FRONT"
  // label on the darker ground: the brightest pixel of that patch is near white.
  const cv::Mat patch = pano.image()(cv::Rect(1024 - 40, 512 + 10, 80, 40));
  cv::Mat grey;
  cv::cvtColor(patch, grey, cv::COLOR_BGR2GRAY);
  double lo = 0, hi = 0;
  cv::minMaxLoc(grey, &lo, &hi);
  EXPECT_GT(hi, 200.0);
  EXPECT_LT(lo, 120.0);
}

}  // namespace
}  // namespace air
