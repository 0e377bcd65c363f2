// HoleFiller on exact synthetic surfaces seen through a distorted Kinect v2 lens: planes must be
// filled exactly (1/z is affine in the undistorted image coordinates), curved surfaces closely,
// holes between two surfaces from the side the policy names, and big holes not at all.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "depth/hole_filler.hpp"
#include "depth_test_util.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

const PinholeCamera kCamera = test::kinectV2Camera();

std::shared_ptr<const DepthRays> rays() {
  static const auto r = std::make_shared<const DepthRays>(kCamera);
  return r;
}

// A plane seen at a slant: turned 40 degrees about the vertical and 15 about the horizontal,
// 1.2 m from the camera centre; it covers the whole image (1.3-11 m).
cv::Mat slantedPlane() {
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(0.70, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.26, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ());
  return test::planeDepth(kCamera, n, 1.2);
}

cv::Mat holesMask(cv::Size size) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  cv::circle(mask, cv::Point(120, 110), 9, cv::Scalar(1), cv::FILLED);  // a disc near a corner
  cv::ellipse(mask, cv::Point(300, 250), cv::Size(70, 6), 35.0, 0.0, 360.0, cv::Scalar(1),
              cv::FILLED);                                                   // a long band
  cv::rectangle(mask, cv::Rect(0, 380, 40, 12), cv::Scalar(1), cv::FILLED);  // at the border
  return mask;
}

TEST(HoleFiller, FillsHolesInAPlaneExactlyWhateverTheSlopeAndTheDistortion) {
  const cv::Mat truth = slantedPlane();
  ASSERT_EQ(cv::countNonZero(truth > 0.0f), truth.rows * truth.cols);
  const cv::Mat mask = holesMask(truth.size());
  cv::Mat cut = truth.clone();
  cut.setTo(0.0f, mask);
  HoleFiller filler(rays());
  const HoleFillResult r = filler.fill(cut);
  EXPECT_EQ(r.holes, 3);
  EXPECT_EQ(r.holes_filled, 3);
  EXPECT_EQ(r.pixels_filled, cv::countNonZero(mask));
  EXPECT_EQ(cv::countNonZero(r.filled != mask), 0);
  double worst = 0.0;
  for (int v = 0; v < truth.rows; ++v)
    for (int u = 0; u < truth.cols; ++u)
      if (mask.at<std::uint8_t>(v, u))
        worst = std::max(
            worst, static_cast<double>(std::abs(r.depth.at<float>(v, u) - truth.at<float>(v, u))));
  // Exact up to float rounding of the depths (1e-7 relative, 2-3 m) and the ray table: 5 um.
  EXPECT_LT(worst, 5e-6);
}

TEST(HoleFiller, FillsACurvedSurfaceAsCloselyAsAMembraneCan) {
  // A vertical cylinder of radius 0.4 m, axis 1.6 m ahead, and a tall hole 24 px wide in its
  // front. Its 1/z depends on x only, so the harmonic fill of a tall hole is, away from the top
  // and bottom, the straight line (chord) of 1/z between the left and right borders: the error
  // left is the cylinder's sag below that chord, computed here row by row.
  const double axis_z = 1.6;
  const double radius = 0.4;
  auto depthOfRay = [&](const Eigen::Vector3d& ray) {
    // t * ray meets x^2 + (z - axis_z)^2 = r^2 (ray z is 1, so t is the depth); nearer root.
    const double a = ray.x() * ray.x() + 1.0;
    const double b = -2.0 * axis_z;
    const double c = axis_z * axis_z - radius * radius;
    const double disc = b * b - 4 * a * c;
    return disc < 0 ? 0.0 : (-b - std::sqrt(disc)) / (2 * a);
  };
  const cv::Mat truth = test::surfaceDepth(kCamera, depthOfRay);
  const cv::Rect hole(200, 120, 24, 150);
  cv::Mat mask(truth.size(), CV_8UC1, cv::Scalar(0));
  mask(hole).setTo(1);
  cv::Mat cut = truth.clone();
  cut.setTo(0.0f, mask);
  const HoleFillResult r = HoleFiller(rays()).fill(cut);
  EXPECT_EQ(cv::countNonZero(r.filled != mask), 0);
  double sum = 0.0, sag_sum = 0.0;
  int n = 0;
  const DepthRays& rt = *rays();
  for (int v = hole.y; v < hole.y + hole.height; ++v) {
    const int ul = hole.x - 1, ur = hole.x + hole.width;
    const double wl = 1.0 / static_cast<double>(truth.at<float>(v, ul));
    const double wr = 1.0 / static_cast<double>(truth.at<float>(v, ur));
    for (int u = hole.x; u < hole.x + hole.width; ++u) {
      const double s = static_cast<double>(rt.x(u, v) - rt.x(ul, v)) /
                       static_cast<double>(rt.x(ur, v) - rt.x(ul, v));
      const double chord = 1.0 / (wl + s * (wr - wl));
      const auto t = static_cast<double>(truth.at<float>(v, u));
      const auto f = static_cast<double>(r.depth.at<float>(v, u));
      sag_sum += (chord - t) * (chord - t);
      sum += (f - t) * (f - t);
      ++n;
    }
  }
  const double rms = std::sqrt(sum / n), sag = std::sqrt(sag_sum / n);
  // Near the top and bottom the membrane also sees the curved border rows and does a little
  // better than the chord; 0.1 mm for the distortion (1/z of a cylinder is not exactly a function
  // of the distorted pixel column).
  EXPECT_LT(rms, sag + 1e-4) << "membrane " << rms << ", chord " << sag;
  EXPECT_GT(sag, 1e-3);  // the test means something: the surface does curve across the hole
}

TEST(HoleFiller, LeavesHolesThatAreTooLargeEmpty) {
  const cv::Mat truth = slantedPlane();
  cv::Mat cut = truth.clone();
  cv::circle(cut, cv::Point(250, 200), 30, cv::Scalar(0.0), cv::FILLED);      // 30 px from data
  cv::rectangle(cut, cv::Rect(20, 20, 150, 6), cv::Scalar(0.0), cv::FILLED);  // thin: filled
  HoleFillerOptions options;
  options.max_hole_radius_px = 12.0;
  const HoleFillResult r = HoleFiller(rays(), options).fill(cut);
  EXPECT_EQ(r.holes, 2);
  EXPECT_EQ(r.holes_too_large, 1);
  EXPECT_EQ(r.holes_filled, 1);
  EXPECT_EQ(r.filled.at<std::uint8_t>(200, 250), 0);
  EXPECT_EQ(r.depth.at<float>(200, 250), 0.0f);
  EXPECT_EQ(r.pixels_filled, 150 * 6);
  // By area too.
  options.max_hole_area = 500;
  const HoleFillResult small = HoleFiller(rays(), options).fill(cut);
  EXPECT_EQ(small.holes_too_large, 2);
  EXPECT_EQ(small.pixels_filled, 0);
}

// A box face at 1.0 m in front of a wall at 2.0 m, and a hole straddling the box's edge.
struct EdgeScene {
  cv::Mat truth;
  cv::Mat cut;
  cv::Mat hole;
};

EdgeScene edgeScene() {
  EdgeScene s;
  s.truth = cv::Mat(kCamera.height, kCamera.width, CV_32FC1, cv::Scalar(2.0f));
  s.truth(cv::Rect(0, 0, 256, kCamera.height)).setTo(1.0f);
  s.hole = cv::Mat(s.truth.size(), CV_8UC1, cv::Scalar(0));
  cv::rectangle(s.hole, cv::Rect(246, 150, 20, 40), cv::Scalar(1), cv::FILLED);
  s.cut = s.truth.clone();
  s.cut.setTo(0.0f, s.hole);
  return s;
}

TEST(HoleFiller, AHoleAtAnEdgeIsFilledFromTheSideThePolicyNamesAndNeverBridged) {
  const EdgeScene s = edgeScene();
  for (DiscontinuityFill policy : {DiscontinuityFill::Background, DiscontinuityFill::Foreground,
                                   DiscontinuityFill::LeaveEmpty}) {
    HoleFillerOptions options;
    options.at_discontinuity = policy;
    const HoleFillResult r = HoleFiller(rays(), options).fill(s.cut);
    EXPECT_EQ(r.holes_at_discontinuity, 1) << toString(policy);
    int filled = 0;
    for (int v = 0; v < s.truth.rows; ++v)
      for (int u = 0; u < s.truth.cols; ++u) {
        if (!s.hole.at<std::uint8_t>(v, u) || !r.filled.at<std::uint8_t>(v, u)) continue;
        ++filled;
        const float z = r.depth.at<float>(v, u);
        // Exactly one of the two surfaces (both are planes facing the camera).
        const float expected = policy == DiscontinuityFill::Background ? 2.0f : 1.0f;
        EXPECT_NEAR(z, expected, 1e-5f) << toString(policy) << " at " << u << "," << v;
      }
    if (policy == DiscontinuityFill::LeaveEmpty) {
      EXPECT_EQ(filled, 0);
    } else {
      EXPECT_EQ(filled, cv::countNonZero(s.hole)) << toString(policy);
    }
  }
}

TEST(HoleFiller, ASlopesDropoutsAreFilledFromTheSlopesOwnSurvivingPixels) {
  // A slope seen at grazing incidence keeps a fraction of its pixels (a Kinect v2 ~20 % at 18
  // degrees), scattered: the dropouts join into one hole that also touches the wall behind the
  // slope's edges. Away from the edges the fill must follow the slope, not the wall.
  // The slope: 1.2 m deep at column 150 to 1.9 m at column 230, 28 degrees off grazing; the
  // wall 2.2 m.
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(-1.257, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
  const cv::Mat slope = test::planeDepth(kCamera, n, 0.7);
  cv::Mat truth(kCamera.height, kCamera.width, CV_32FC1, cv::Scalar(2.2f));
  const cv::Rect face(150, 80, 80, 260);
  slope(face).copyTo(truth(face));
  cv::RNG rng(21);
  cv::Mat cut = truth.clone();
  cv::Mat dropped(truth.size(), CV_8UC1, cv::Scalar(0));
  for (int v = face.y; v < face.y + face.height; ++v)
    for (int u = face.x; u < face.x + face.width; ++u)
      if (rng.uniform(0.0, 1.0) < 0.8) {
        cut.at<float>(v, u) = 0.0f;
        dropped.at<std::uint8_t>(v, u) = 1;
      }
  ASSERT_GT(truth.at<float>(200, face.x), 1.1f);
  ASSERT_LT(truth.at<float>(200, face.x + face.width - 1), 2.0f);  // before the wall
  HoleFillerOptions options;
  options.at_discontinuity = DiscontinuityFill::Foreground;
  const HoleFillResult r = HoleFiller(rays(), options).fill(cut);
  EXPECT_GE(r.holes_at_discontinuity, 1);
  // Away from the face's border (4 px), where only slope pixels are around.
  cv::Mat inner(truth.size(), CV_8UC1, cv::Scalar(0));
  inner(cv::Rect(face.x + 4, face.y + 4, face.width - 8, face.height - 8)).setTo(1);
  inner &= dropped;
  EXPECT_EQ(cv::countNonZero(inner & ~r.filled), 0);
  // Noise-free samples of a plane: local plane fits are exact up to float rounding, 10 um.
  EXPECT_LT(test::rmsOver(r.depth, truth, inner), 1e-5);
}

// The same slope, its lower half reaching further, to within a few cm of the wall's depth: the
// border of the one hole its dropouts make now spans 1.2 to 2.2 m with no gap anywhere (the
// tilted box's face in eval_tilted_box). The dropouts between the upper half's last pixels and
// the wall, 0.3 m behind them there, are still the slope's, not a ramp to the wall.
TEST(HoleFiller, ASlopeRecedingTowardsTheWallIsNotBridgedToIt) {
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(-1.257, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ());
  const cv::Mat slope = test::planeDepth(kCamera, n, 0.7);
  cv::Mat truth(kCamera.height, kCamera.width, CV_32FC1, cv::Scalar(2.2f));
  const cv::Rect upper(150, 80, 80, 130), lower(150, 210, 106, 130);
  slope(upper).copyTo(truth(upper));
  slope(lower).copyTo(truth(lower));
  ASSERT_LT(truth.at<float>(150, upper.x + upper.width - 1), 1.95f);  // 0.25 m before the wall
  ASSERT_GT(truth.at<float>(300, lower.x + lower.width - 1), 2.13f);  // the wall's depth, nearly
  cv::RNG rng(21);
  cv::Mat cut = truth.clone();
  cv::Mat dropped(truth.size(), CV_8UC1, cv::Scalar(0));
  for (const cv::Rect& face : {upper, lower})
    for (int v = face.y; v < face.y + face.height; ++v)
      for (int u = face.x; u < face.x + face.width; ++u) {
        // 80 % dropouts, and all of the last 6 columns (beside the silhouette).
        if (rng.uniform(0.0, 1.0) < 0.8 || u >= face.x + face.width - 6) {
          cut.at<float>(v, u) = 0.0f;
          dropped.at<std::uint8_t>(v, u) = 1;
        }
      }
  HoleFillerOptions options;
  options.at_discontinuity = DiscontinuityFill::Foreground;
  const HoleFillResult r = HoleFiller(rays(), options).fill(cut);
  // The band beside the upper half's silhouette, away from its top and bottom (8 px).
  cv::Mat band(truth.size(), CV_8UC1, cv::Scalar(0));
  band(cv::Rect(upper.x + upper.width - 6, upper.y + 8, 6, upper.height - 16)).setTo(1);
  EXPECT_EQ(cv::countNonZero(band & ~r.filled), 0);
  double worst = 0.0;
  for (int v = 0; v < truth.rows; ++v)
    for (int u = 0; u < truth.cols; ++u)
      if (band.at<std::uint8_t>(v, u))
        worst = std::max(
            worst, static_cast<double>(std::abs(r.depth.at<float>(v, u) - truth.at<float>(v, u))));
  // The slope's plane extrapolated over 6 px from its own pixels: exact but for rounding. A
  // bridge to the wall would be up to 0.25 m off.
  EXPECT_LT(worst, 1e-3);
}

TEST(HoleFiller, IsDeterministicWhateverTheThreads) {
  const EdgeScene s = edgeScene();
  cv::Mat cut = slantedPlane();
  cut.setTo(0.0f, holesMask(cut.size()));
  cut(cv::Rect(0, 0, 256, cut.rows)) -= 0.4f;  // and an edge through the band
  HoleFiller filler(rays());
  const HoleFillResult a = filler.fill(cut);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const HoleFillResult b = filler.fill(cut);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);
  EXPECT_GT(a.pixels_filled, 0);
}

// The hole filler's windows look for a depth gap without sorting (DepthDiscontinuity::findGap,
// by buckets). Against the plain way on windows of every kind: one surface sampled densely (a
// slope), two and three surfaces, ties, values on bucket edges, ranges too wide for the buckets
// (then it sorts), near and far.
TEST(DepthDiscontinuity, FindGapAgreesWithSortingAndScanningOnEveryKindOfWindow) {
  const DepthDiscontinuity edges;
  std::mt19937 random(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  int with_gap = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const float base = 0.4f + 6.0f * unit(random);
    const auto step = static_cast<float>(edges.threshold(base));
    std::vector<float> depths;
    const int surfaces = 1 + trial % 3;
    const int n = 2 + static_cast<int>(unit(random) * 30.0f);
    for (int k = 0; k < n; ++k) {
      const int surface = static_cast<int>(unit(random) * static_cast<float>(surfaces));
      // Surfaces 0.5-3 thresholds apart; within one, spacing up to about one threshold (a
      // slope), on a grid of half thresholds one time in four (bucket edges, ties).
      float z = base + static_cast<float>(surface) * step * (0.5f + 2.5f * unit(random));
      z += trial % 4 == 0 ? 0.5f * step * std::floor(unit(random) * 6.0f)
                          : step * 3.0f * unit(random);
      if (trial % 50 == 0) z = base + 80.0f * step * unit(random);  // past 64 buckets
      depths.push_back(z);
    }
    const float lo = *std::min_element(depths.begin(), depths.end());
    const float hi = *std::max_element(depths.begin(), depths.end());
    std::vector<float> sorted = depths;
    std::sort(sorted.begin(), sorted.end());
    for (const bool first : {true, false}) {
      bool expected = false;
      float below = 0.0f;
      float above = 0.0f;
      for (std::size_t i = 0; i + 1 < sorted.size(); ++i)
        if (edges.separates(sorted[i], sorted[i + 1])) {
          expected = true;
          below = sorted[i];
          above = sorted[i + 1];
          if (first) break;
        }
      std::vector<float> work = depths;
      float got_below = -1.0f;
      float got_above = -1.0f;
      const bool found =
          edges.findGap(work.data(), work.size(), lo, hi, first, got_below, got_above);
      ASSERT_EQ(found, expected) << "trial " << trial << (first ? " first" : " last");
      if (!expected) continue;
      with_gap += first;
      ASSERT_EQ(got_below, below) << "trial " << trial << (first ? " first" : " last");
      ASSERT_EQ(got_above, above) << "trial " << trial << (first ? " first" : " last");
    }
  }
  // Both kinds of window were met often.
  EXPECT_GT(with_gap, 4000);
  EXPECT_LT(with_gap, 16000);
}

TEST(HoleFiller, RefusesInputOfTheWrongKindByName) {
  HoleFiller filler(rays());
  try {
    filler.fill(cv::Mat(100, 100, CV_32FC1, cv::Scalar(1.0f)));
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("hole filler input"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("512x424"), std::string::npos) << e.what();
  }
  EXPECT_THROW(filler.fill(cv::Mat()), InvalidInput);
  EXPECT_THROW(filler.fill(cv::Mat(kCamera.height, kCamera.width, CV_64FC1)), InvalidInput);
  HoleFillerOptions bad;
  bad.max_hole_radius_px = 0.0;
  EXPECT_THROW(HoleFiller(rays(), bad), InvalidInput);
}

}  // namespace
}  // namespace air
