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
/// margin of one square, on a grey background; and its inner corners, row-major. `rows` inner
/// rows (a taller board than the evaluation's where asked).
cv::Mat drawBoard(const cv::Matx33d& h, std::vector<cv::Point2f>* corners, int rows = kRows) {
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
  quad(-1, -1, kCols + 2, rows + 2, 235);  // margin
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c <= kCols; ++c)
      if ((r + c) % 2 == 0) quad(c, r, c + 1, r + 1, 20);
  cv::Mat image;
  cv::resize(big, image, size, 0, 0, cv::INTER_AREA);
  corners->clear();
  for (int r = 1; r <= rows; ++r)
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

// The search does not start at the answer: a board shifted by 5, 10 and 20 px (3-4-5 triangles)
// is measured as 5, 10 and 20 px, by the whole-board detector and corner by corner (each
// corner the strongest X-junction in its window: 0.4 squares, 28 px here).
TEST(CornerDislocation, ShiftedBoardReportsTheShift) {
  std::vector<cv::Point2f> base, moved;
  drawBoard(frontal(70.0, 260.3, 110.7), &base);
  for (const double shift : {5.0, 10.0, 20.0}) {
    SCOPED_TRACE("shift " + std::to_string(shift));
    const cv::Mat image =
        drawBoard(frontal(70.0, 260.3 + 0.6 * shift, 110.7 + 0.8 * shift), &moved);
    const CornerMeasurement whole = measureCorners(image, base);
    EXPECT_TRUE(whole.whole_board);
    CornerSearchOptions by_corner;
    by_corner.try_whole_board = false;
    const CornerMeasurement each = measureCorners(image, base, by_corner);
    for (const CornerMeasurement* m : {&whole, &each}) {
      const Dislocation d = cornerDislocation(base, *m);
      EXPECT_EQ(d.corners_found, kCols * kRows);
      EXPECT_FALSE(d.failed);
      // The detectors' own errors: a few hundredths whole, ~0.1 px corner by corner (below).
      EXPECT_NEAR(d.mean_px, shift, 0.15);
      EXPECT_NEAR(d.max_px, shift, 0.3);
    }
  }
  // Beyond the window, corner by corner finds nothing there (it takes no neighbour instead).
  const cv::Mat far = drawBoard(frontal(70.0, 260.3 + 24.0, 110.7 + 32.0), &moved);  // 40 px
  CornerSearchOptions by_corner;
  by_corner.try_whole_board = false;
  EXPECT_EQ(measureCorners(far, base, by_corner).foundCount(), 0);
}

// The figure is over the lit corners (those the projector can light where the eye sees them): a
// lit corner not found is a miss that counts, a corner in shadow is reported apart and left out
// of the figure even when something is found there. 95% coverage of the lit corners is the line.
TEST(CornerDislocation, LitCornersMakeTheFigureAndShadowedOnesAreApart) {
  std::vector<cv::Point2f> base;
  drawBoard(frontal(70.0, 260.3, 110.7), &base);
  const std::size_t n = base.size();  // 54
  CornerMeasurement m;
  m.points = base;
  m.found.assign(n, true);
  for (std::size_t i = 0; i < n; ++i) m.points[i].x += static_cast<float>(0.01 * (i + 1));
  std::vector<bool> lit(n, true);
  for (std::size_t i : {0u, 1u, 2u, 3u}) lit[i] = false;  // 4 in shadow, 2 of them "found"
  m.found[2] = m.found[3] = false;
  Dislocation d = cornerDislocation(base, m, lit);
  EXPECT_EQ(d.corners_total, 54);
  EXPECT_EQ(d.corners_lit, 50);
  EXPECT_EQ(d.corners_shadow, 4);
  EXPECT_EQ(d.shadow_found, 2);
  EXPECT_NEAR(d.shadowFraction(), 4.0 / 54.0, 1e-12);
  EXPECT_EQ(d.corners_found, 50);
  EXPECT_DOUBLE_EQ(d.coverage, 1.0);
  EXPECT_FALSE(d.failed);
  // Errors 0.05 ... 0.54 px over corners 4..53: mean 0.295, p95 the 48th of 50 (0.52), max 0.54
  // (within the float coordinates' resolution at 900 px, 6e-5).
  EXPECT_NEAR(d.mean_px, 0.295, 1e-4);
  EXPECT_NEAR(d.p95_px, 0.52, 1e-4);
  EXPECT_NEAR(d.max_px, 0.54, 1e-4);
  // Two lit corners lost: 48 of 50 is 96%, still a result; three: 94%, failed.
  m.found[10] = m.found[11] = false;
  d = cornerDislocation(base, m, lit);
  EXPECT_EQ(d.corners_found, 48);
  EXPECT_NEAR(d.coverage, 0.96, 1e-12);
  EXPECT_FALSE(d.failed);
  m.found[12] = false;
  d = cornerDislocation(base, m, lit);
  EXPECT_NEAR(d.coverage, 0.94, 1e-12);
  EXPECT_TRUE(d.failed);
  // Nothing lit: failed; flags that do not match the base are refused.
  EXPECT_TRUE(cornerDislocation(base, m, std::vector<bool>(n, false)).failed);
  EXPECT_THROW(cornerDislocation(base, m, std::vector<bool>(3, true)), InvalidInput);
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
  EXPECT_GT(truth, 50.0);  // far beyond the corner-by-corner window (28 px)
  // The detector's own error on each of the two drawn boards (a few hundredths, as above).
  EXPECT_NEAR(d.mean_px, truth, 0.1);
}

// A checker pattern a row taller than the board (on a real scene an obstacle's lit edge adds a
// row of false junctions; the real-geometry scene's seated eye read 51 px, one square, that
// way), the board's own last row partly hidden: the whole-board detector takes the unhidden 9x6
// part, a whole square off the board. Which part is the board is ambiguous by a square, so the
// whole-board result is not taken; corner by corner measures each corner where it is.
TEST(CornerDislocation, APatternLargerThanTheBoardIsNotTakenWhole) {
  std::vector<cv::Point2f> base, taller;
  drawBoard(frontal(60.0, 260.3, 170.7), &base);
  cv::Mat image = drawBoard(frontal(60.0, 260.3, 110.7), &taller, kRows + 1);
  for (std::size_t i = 0; i < base.size(); ++i)  // the base is the taller board's lower 6 rows
    ASSERT_LT(cv::norm(taller[i + kCols] - base[i]), 1e-3);
  // Hide three corners of the last row (x 320, 380, 440 at y 530.7).
  cv::rectangle(image, cv::Rect(300, 510, 160, 40), cv::Scalar(90), cv::FILLED);
  const CornerMeasurement m = measureCorners(image, base);
  EXPECT_FALSE(m.whole_board);  // it found the upper 9x6, 60 px off, before this was checked
  const Dislocation d = cornerDislocation(base, m);
  EXPECT_EQ(d.corners_found, kCols * kRows - 3);
  EXPECT_LT(d.mean_px, 0.3);  // corner by corner's own error, ~0.1 px (below)
  // The board as drawn, no larger pattern about it, is still taken whole.
  const cv::Mat board = drawBoard(frontal(60.0, 260.3, 170.7), &taller);
  EXPECT_TRUE(measureCorners(board, base).whole_board);
}

// A shadow band across the board just beyond the square the evaluation checks is lit (0.25
// squares about each corner): a ledge's shadow on the real-geometry scenes, 0.28 squares below a
// row of corners. The detector reads only within 0.2 squares, so the row is still measured
// where it is (it was lost when the detector's arms and window reached to the band).
TEST(CornerDislocation, AShadowJustBeyondTheLitSquareSpoilsNoCorner) {
  std::vector<cv::Point2f> base;
  const double square = 43.0;  // the evaluation views' squares
  cv::Mat image = drawBoard(frontal(square, 400.3, 200.7), &base);
  const int row = 3;  // the band below the fourth row of corners
  const float y0 = base[static_cast<std::size_t>(row * kCols)].y;
  cv::rectangle(image, cv::Point2f(0.0f, y0 + 0.28f * float(square)),
                cv::Point2f(1279.0f, y0 + 0.5f * float(square)), cv::Scalar(90), cv::FILLED);
  CornerSearchOptions by_corner;
  by_corner.try_whole_board = false;
  const CornerMeasurement m = measureCorners(image, base, by_corner);
  for (int c = 0; c < kCols; ++c) {
    const auto i = static_cast<std::size_t>(row * kCols + c);
    ASSERT_TRUE(m.found[i]) << "corner " << c << " of the row above the band";
    EXPECT_LT(cv::norm(m.points[i] - base[i]), 0.5) << "corner " << c;
  }
}

// A false junction, stronger than the board's own, in a corner's window (the ragged, high
// contrast edge of an obstacle's shadow): the corner is measured where it is, the candidate
// nearest where it belongs, not the strongest.
TEST(CornerDislocation, AStrongerFalseJunctionInTheWindowIsNotTaken) {
  std::vector<cv::Point2f> base;
  const double square = 70.0;  // window 28 px each way, the detector's reach 12
  cv::Mat image = drawBoard(frontal(square, 260.3, 110.7), &base);
  const std::size_t i = 2 * kCols + 4;  // a corner inside the board
  // Black and white quadrants (contrast 255, the board's is 215) 0.39 squares to its right:
  // inside the search window (0.4), beyond what the detector reads about the corner (0.2).
  const cv::Point c(cvRound(double(base[i].x) + 0.39 * square), cvRound(base[i].y));
  const int q = 12;  // as large as the strength's arm (0.15 squares)
  cv::rectangle(image, cv::Rect(c.x - q, c.y - q, q, q), cv::Scalar(0), cv::FILLED);
  cv::rectangle(image, cv::Rect(c.x, c.y, q, q), cv::Scalar(0), cv::FILLED);
  cv::rectangle(image, cv::Rect(c.x, c.y - q, q, q), cv::Scalar(255), cv::FILLED);
  cv::rectangle(image, cv::Rect(c.x - q, c.y, q, q), cv::Scalar(255), cv::FILLED);
  CornerSearchOptions by_corner;
  by_corner.try_whole_board = false;
  const CornerMeasurement m = measureCorners(image, base, by_corner);
  ASSERT_TRUE(m.found[i]);
  EXPECT_LT(cv::norm(m.points[i] - base[i]), 0.5)
      << m.points[i] << " for " << base[i] << ", false junction at " << c;
}

TEST(CornerDislocation, PerspectiveWarpIsMeasuredCornerByCorner) {
  std::vector<cv::Point2f> base, warped;
  drawBoard(frontal(70.0, 260.0, 110.0), &base);
  // Up to ~6 px from the base: within the window (28 px) everywhere.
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
  EXPECT_TRUE(d.failed);  // under 95 % of the (all lit) corners found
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
  bad.window_squares = 0.7;  // would take neighbours
  EXPECT_THROW(measureCorners(cv::Mat(720, 1280, CV_8UC1, cv::Scalar(0)), base, bad), InvalidInput);
}

}  // namespace
}  // namespace air
