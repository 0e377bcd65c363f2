// The evaluation metric against images whose corners are known exactly: a checkerboard drawn
// through a homography (8x supersampled, then area-averaged, so edges are anti-aliased like a
// camera's), shifted, warped, partly hidden.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "eval/corner_dislocation.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

constexpr int kCols = 9, kRows = 6;  // inner corners: a board of 10 x 7 squares

/// Board coordinates (squares) -> image pixels.
cv::Point2f mapPoint(const cv::Matx33d& h, double x, double y) {
  const cv::Vec3d p = h * cv::Vec3d(x, y, 1.0);
  return {static_cast<float>(p[0] / p[2]), static_cast<float>(p[1] / p[2])};
}

/// A 1280x720 image of the board under homography `h` (board squares -> pixels), with a white
/// margin of one square, on a grey background; and its inner corners, row-major.
cv::Mat drawBoard(const cv::Matx33d& h, std::vector<cv::Point2f>* corners) {
  constexpr int kSuper = 8;
  const cv::Size size(1280, 720);
  cv::Mat big(size.height * kSuper, size.width * kSuper, CV_8UC1, cv::Scalar(90));
  const cv::Matx33d s(kSuper, 0, 0.5 * (kSuper - 1), 0, kSuper, 0.5 * (kSuper - 1), 0, 0, 1);
  const cv::Matx33d hs = s * h;
  auto quad = [&](double x0, double y0, double x1, double y1, int value) {
    std::vector<cv::Point> pts;
    for (const auto& q :
         {cv::Point2d(x0, y0), cv::Point2d(x1, y0), cv::Point2d(x1, y1), cv::Point2d(x0, y1)}) {
      const cv::Point2f p = mapPoint(hs, q.x, q.y);
      pts.emplace_back(cvRound(p.x * 16), cvRound(p.y * 16));  // 4 fractional bits
    }
    cv::fillConvexPoly(big, pts, cv::Scalar(value), cv::LINE_8, 4);
  };
  quad(-1, -1, kCols + 2, kRows + 2, 235);  // margin
  for (int r = 0; r <= kRows; ++r)
    for (int c = 0; c <= kCols; ++c)
      if ((r + c) % 2 == 0) quad(c, r, c + 1, r + 1, 20);
  cv::Mat image;
  cv::resize(big, image, size, 0, 0, cv::INTER_AREA);
  corners->clear();
  for (int r = 1; r <= kRows; ++r)
    for (int c = 1; c <= kCols; ++c) corners->push_back(mapPoint(h, c, r));
  return image;
}

cv::Matx33d frontal(double square_px, double x0, double y0) {
  return {square_px, 0, x0, 0, square_px, y0, 0, 0, 1};
}

TEST(CornerDislocation, IdenticalBoardHasSubPixelDislocation) {
  std::vector<cv::Point2f> base;
  const cv::Mat image = drawBoard(frontal(70.0, 260.3, 110.7), &base);
  const CornerMeasurement m = measureCorners(image, base);
  EXPECT_TRUE(m.whole_board);
  const Dislocation d = cornerDislocation(base, m);
  EXPECT_FALSE(d.failed);
  EXPECT_EQ(d.corners_found, kCols * kRows);
  // OpenCV's subpixel corners on an anti-aliased board: a few hundredths of a pixel.
  EXPECT_LT(d.mean_px, 0.05);
}

TEST(CornerDislocation, ShiftedBoardReportsTheShift) {
  std::vector<cv::Point2f> base, moved;
  drawBoard(frontal(70.0, 260.3, 110.7), &base);
  const cv::Mat image = drawBoard(frontal(70.0, 263.3, 114.7), &moved);  // 3, 4 px: 5 px
  const Dislocation d = cornerDislocation(base, measureCorners(image, base));
  EXPECT_EQ(d.corners_found, kCols * kRows);
  EXPECT_NEAR(d.mean_px, 5.0, 0.05);  // the detector's own error, as above
}

// An uncorrected projection: the whole board lies most of a square off its base. It is the
// board (its grid says which corner is which), so the large dislocation is measured, not failed.
TEST(CornerDislocation, AWholeBoardFarOffItsBaseIsMeasured) {
  std::vector<cv::Point2f> base, moved;
  drawBoard(frontal(70.0, 260.0, 110.0), &base);
  const cv::Mat image = drawBoard(frontal(72.0, 320.0, 100.0), &moved);  // scaled and shifted
  const CornerMeasurement m = measureCorners(image, base);
  EXPECT_TRUE(m.whole_board);
  const Dislocation d = cornerDislocation(base, m);
  EXPECT_FALSE(d.failed);
  double truth = 0.0;
  for (std::size_t i = 0; i < base.size(); ++i) truth += cv::norm(moved[i] - base[i]);
  truth /= static_cast<double>(base.size());
  EXPECT_GT(truth, 50.0);  // far beyond the corner-by-corner search radius (12 px)
  // The detector's own error on each of the two drawn boards (a few hundredths, as above).
  EXPECT_NEAR(d.mean_px, truth, 0.1);
}

TEST(CornerDislocation, PerspectiveWarpIsMeasuredCornerByCorner) {
  std::vector<cv::Point2f> base, warped;
  drawBoard(frontal(70.0, 260.0, 110.0), &base);
  // Up to ~6 px from the base: within the search radius (12 px) everywhere.
  const cv::Matx33d h(70.6, 0.5, 258.0, -0.3, 70.2, 111.5, 2.0e-5, 1.0e-5, 1.0);
  const cv::Mat image = drawBoard(h, &warped);
  CornerSearchOptions options;
  options.try_whole_board = false;  // the corner-by-corner path alone
  const CornerMeasurement m = measureCorners(image, base, options);
  const Dislocation d = cornerDislocation(base, m);
  ASSERT_EQ(d.corners_found, kCols * kRows);
  double truth = 0.0;
  for (std::size_t i = 0; i < base.size(); ++i) truth += cv::norm(warped[i] - base[i]);
  truth /= static_cast<double>(base.size());
  EXPECT_GT(truth, 1.0);
  EXPECT_NEAR(d.mean_px, truth, 0.05);
  for (std::size_t i = 0; i < base.size(); ++i)
    EXPECT_LT(cv::norm(m.points[i] - warped[i]), 0.2)
        << "corner " << i;  // sheared squares: ~0.1 px
}

TEST(CornerDislocation, HiddenCornersAreMissingNotSmall) {
  std::vector<cv::Point2f> base;
  cv::Mat image = drawBoard(frontal(70.0, 260.3, 110.7), &base);
  // An obstacle's shadow over the right of the board, its edge mid-square (corners at x = 750
  // and 820): those corners are gone, the others untouched.
  cv::rectangle(image, cv::Rect(800, 0, 480, 720), cv::Scalar(0), cv::FILLED);
  const CornerMeasurement m = measureCorners(image, base);
  EXPECT_FALSE(m.whole_board);
  int visible = 0;
  for (const cv::Point2f& p : base) visible += p.x < 800.0f ? 1 : 0;
  const Dislocation d = cornerDislocation(base, m);
  EXPECT_EQ(d.corners_found, visible);
  // The corner-by-corner path (cornerSubPix) reads this board ~0.1 px off its drawn corners,
  // whatever its window, where the whole-board detector reads it within 0.05 px (measured).
  EXPECT_LT(d.mean_px, 0.15);
  EXPECT_TRUE(d.failed);  // fewer than 90 % found
}

TEST(CornerDislocation, BlankImageFailsWithNoCorners) {
  std::vector<cv::Point2f> base;
  drawBoard(frontal(70.0, 260.3, 110.7), &base);
  const cv::Mat blank(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  const Dislocation d = cornerDislocation(base, measureCorners(blank, base));
  EXPECT_EQ(d.corners_found, 0);
  EXPECT_TRUE(d.failed);
}

TEST(CornerDislocation, BadInputIsRefusedByName) {
  std::vector<cv::Point2f> base(10);
  EXPECT_THROW(measureCorners(cv::Mat(), base), InvalidInput);
  EXPECT_THROW(measureCorners(cv::Mat(720, 1280, CV_8UC1, cv::Scalar(0)), base), InvalidInput);
  CornerSearchOptions bad;
  bad.search_radius_px = 0.5;
  EXPECT_THROW(measureCorners(cv::Mat(720, 1280, CV_8UC1, cv::Scalar(0)), base, bad), InvalidInput);
}

}  // namespace
}  // namespace air
