// ChArUco intrinsics: OpenCV's own print of the board (CharucoBoard::draw) seen through a known
// camera with lens distortion, at known poses (rendered by ray casting onto the board plane,
// 2x2 supersampled, with noise). detectBoard must find the corners where the camera projects them,
// and calibrateIntrinsics must recover the camera, agreeing with OpenCV's calibrateCameraCharuco.
#include <gtest/gtest.h>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "calibration/chessboard.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {
namespace {

PinholeCamera trueCamera() {
  PinholeCamera c;
  c.width = 960;
  c.height = 720;
  c.fx = 800.0;
  c.fy = 800.8;
  c.cx = 483.2;
  c.cy = 356.9;
  c.dist = {-0.18, 0.06, 0.0005, -0.0003, 0.0};
  return c;
}

BoardSpec charuco() {
  BoardSpec b;
  b.kind = BoardSpec::Kind::Charuco;
  b.cols = 7;  // squares
  b.rows = 5;
  b.square = 0.04;
  b.marker = 0.03;
  b.dictionary = cv::aruco::DICT_4X4_50;
  return b;
}

/// Images of a printed board through `cam`: each pixel's 2x2 sub-pixel rays meet the board
/// plane, sample the print bilinearly, and are averaged; off the board a grey wall.
class BoardRenderer {
 public:
  BoardRenderer(const PinholeCamera& cam, const BoardSpec& board)
      : cam_(cam), board_(board), print_(drawCharucoBoard(board, kPixelsPerSquare, kMargin)) {
    rays_.create(2 * cam.height, 2 * cam.width, CV_32FC2);
    cv::parallel_for_(cv::Range(0, rays_.rows), [&](const cv::Range& r) {
      for (int y = r.start; y < r.end; ++y)
        for (int x = 0; x < rays_.cols; ++x) {
          const Eigen::Vector3d ray =
              cam_.rayThrough({(x + 0.5) / 2.0 - 0.5, (y + 0.5) / 2.0 - 0.5});
          rays_.at<cv::Vec2f>(y, x) =
              cv::Vec2f(static_cast<float>(ray.x()), static_cast<float>(ray.y()));
        }
    });
  }

  cv::Mat render(const Eigen::Isometry3d& camera_from_board, unsigned seed) const {
    const Eigen::Matrix3d r = camera_from_board.linear();
    const Eigen::Vector3d t = camera_from_board.translation();
    const Eigen::Vector3d n = r.col(2);
    const double d = n.dot(t);
    cv::Mat map(rays_.size(), CV_32FC2);
    const double scale = kPixelsPerSquare / board_.square;
    cv::parallel_for_(cv::Range(0, rays_.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y)
        for (int x = 0; x < rays_.cols; ++x) {
          const cv::Vec2f& q = rays_.at<cv::Vec2f>(y, x);
          const Eigen::Vector3d ray(q[0], q[1], 1.0);
          const Eigen::Vector3d p = r.transpose() * (ray * (d / n.dot(ray)) - t);  // board frame
          // Print pixel centres at integer coordinates: the board's origin is the print's
          // corner at (kMargin - 0.5, kMargin - 0.5).
          map.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(kMargin - 0.5 + p.x() * scale),
                                              static_cast<float>(kMargin - 0.5 + p.y() * scale));
        }
    });
    cv::Mat fine;
    cv::remap(print_, fine, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar(110));
    cv::Mat image;
    cv::resize(fine, image, cam_.size(), 0, 0, cv::INTER_AREA);
    cv::Mat noise(image.size(), CV_32F);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);  // one grey level
    image.convertTo(image, CV_32F);
    image += noise;
    image.convertTo(image, CV_8U);
    return image;
  }

 private:
  static constexpr int kPixelsPerSquare = 160;
  static constexpr int kMargin = 80;
  PinholeCamera cam_;
  BoardSpec board_;
  cv::Mat print_;
  cv::Mat rays_;  // normalized (x, y) of each sub-pixel's ray, z = 1
};

/// Poses 0.3-0.45 m away, spread over the image and tilted up to ~35 degrees.
std::vector<Eigen::Isometry3d> poses() {
  const double half_w = 0.5 * 7 * 0.04;
  const double half_h = 0.5 * 5 * 0.04;
  struct P {
    double rx, ry, rz, x, y, z;
  };
  const P specs[] = {{0, 0, 0, 0, 0, 0.40},
                     {25, 0, 5, 0, -0.05, 0.38},
                     {-25, 0, -5, 0, 0.05, 0.38},
                     {0, 30, 0, -0.06, 0, 0.40},
                     {0, -30, 0, 0.06, 0, 0.40},
                     {20, 20, 10, -0.08, -0.06, 0.42},
                     {-20, -20, -10, 0.08, 0.06, 0.42},
                     {15, -25, 20, 0.09, -0.07, 0.45},
                     {-15, 25, -20, -0.09, 0.07, 0.45},
                     {35, 0, 0, 0, 0, 0.36},
                     {0, 35, 15, 0.0, 0.0, 0.36},
                     {-10, 10, 30, 0.05, -0.03, 0.33}};
  std::vector<Eigen::Isometry3d> out;
  for (const P& p : specs) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = rotationFromEulerDegrees({p.rx, p.ry, p.rz});
    // (x, y, z) is where the board's centre goes.
    pose.translation() =
        Eigen::Vector3d(p.x, p.y, p.z) - pose.linear() * Eigen::Vector3d(half_w, half_h, 0);
    out.push_back(pose);
  }
  return out;
}

struct Rendered {
  std::vector<BoardView> views;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<std::vector<int>> ids;
  double worst_corner_px = 0.0;  // detected against the true projection
  Eigen::Vector2d mean_error = Eigen::Vector2d::Zero();
  int corners_found = 0;
  int views_without_board = 0;
};

const Rendered& rendered() {
  static const Rendered r = [] {
    Rendered out;
    const PinholeCamera cam = trueCamera();
    const BoardSpec board = charuco();
    const BoardRenderer renderer(cam, board);
    const std::vector<cv::Point3f> object = board.objectPoints();
    const std::vector<Eigen::Isometry3d> all = poses();
    for (size_t k = 0; k < all.size(); ++k) {
      const cv::Mat image = renderer.render(all[k], static_cast<unsigned>(k) + 1u);
      const BoardDetection d = detectBoard(image, board);
      if (!d.found) {
        ++out.views_without_board;
        continue;
      }
      BoardView v;
      v.name = "view" + std::to_string(k);
      v.image_points = d.corners;
      for (size_t i = 0; i < d.ids.size(); ++i) {
        const cv::Point3f& o = object[static_cast<size_t>(d.ids[i])];
        v.object_points.push_back(o);
        const Eigen::Vector2d truth = cam.project(all[k] * Eigen::Vector3d(o.x, o.y, o.z));
        out.worst_corner_px = std::max(
            out.worst_corner_px, (truth - Eigen::Vector2d(d.corners[i].x, d.corners[i].y)).norm());
        out.mean_error += Eigen::Vector2d(d.corners[i].x, d.corners[i].y) - truth;
        ++out.corners_found;
      }
      out.views.push_back(v);
      out.corners.push_back(d.corners);
      out.ids.push_back(d.ids);
    }
    out.mean_error /= std::max(1, out.corners_found);
    return out;
  }();
  return r;
}

TEST(Charuco, CornersAreFoundWhereTheCameraProjectsThem) {
  const Rendered& r = rendered();
  EXPECT_EQ(r.views_without_board, 0);
  ASSERT_EQ(r.views.size(), 12u);
  size_t corners = 0;
  for (const BoardView& v : r.views) corners += v.image_points.size();
  // 24 inner corners per view; a steep view may miss a few near its far edge.
  EXPECT_GE(corners, 12u * 20u);
  std::printf("ChArUco corners: worst %.3f px, mean offset (%+.4f, %+.4f) px\n", r.worst_corner_px,
              r.mean_error.x(), r.mean_error.y());
  // The ids index OpenCV's chessboardCorners: a wrong numbering or a mirrored board would put
  // corners whole squares (> 30 px) off. cornerSubPix on a render with one grey level of noise:
  // a few hundredths of a pixel, the worst of ~280 under 0.2 px (measured 0.12).
  EXPECT_LT(r.worst_corner_px, 0.2);
  // OpenCV 4.6 alone returns them shifted by (+0.5, +0.5) px (opencv/opencv#25539), which would
  // move the principal point by as much; detectBoard's own refinement removes the shift.
  EXPECT_LT(r.mean_error.norm(), 0.05);
}

TEST(Charuco, RecoversTheKnownIntrinsics) {
  const Rendered& r = rendered();
  const PinholeCamera truth = trueCamera();
  const IntrinsicsResult c = calibrateIntrinsics(r.views, truth.size(), {});
  EXPECT_TRUE(c.rejected.empty());
  std::printf("ChArUco: fx %+.3f%% fy %+.3f%% cx %+.2f cy %+.2f px, k1 %+.4f, RMS %.3f px\n",
              100 * (c.camera.fx / truth.fx - 1), 100 * (c.camera.fy / truth.fy - 1),
              c.camera.cx - truth.cx, c.camera.cy - truth.cy, c.camera.dist[0] - truth.dist[0],
              c.rms);
  // ~280 corners at ~0.05 px over 12 views tilted up to 35 degrees. Measured with the
  // 5-coefficient model: fx +0.007 %, fy +0.009 %, cx +0.29 px, cy -0.02 px, k1 +0.002, RMS
  // 0.056 px; with the thin-prism terms (the default since session 13; this lens has none) cx
  // +0.97 px, the prism terms taking some of the principal point's place on these partial views
  // (Intrinsics.AThinPrismLensIsFittedNotAbsorbed: the principal point is not the measure of a
  // 12-coefficient fit), within the limit of 1 px; the other limits leave 3-7x. Its 12 views are
  // too few to release the print (IntrinsicsOptions::release_min_views).
  EXPECT_NEAR(c.camera.fx, truth.fx, 0.0005 * truth.fx);
  EXPECT_NEAR(c.camera.fy, truth.fy, 0.0005 * truth.fy);
  EXPECT_FALSE(c.board.released());
  EXPECT_NEAR(c.camera.cx, truth.cx, 1.0);
  EXPECT_NEAR(c.camera.cy, truth.cy, 1.0);
  EXPECT_NEAR(c.camera.dist[0], truth.dist[0], 0.01);
  EXPECT_LT(c.rms, 0.15);
}

TEST(Charuco, AgreesWithOpenCvsCalibrateCameraCharuco) {
  const Rendered& r = rendered();
  const PinholeCamera truth = trueCamera();
  // OpenCV's is the flat-board 5-coefficient model: compared with the board's shape and the
  // thin-prism terms left out.
  IntrinsicsOptions flat;
  flat.estimate_board_shape = false;
  flat.thin_prism = false;
  flat.release_points = false;
  const IntrinsicsResult c = calibrateIntrinsics(r.views, truth.size(), flat);
  const BoardSpec b = charuco();
  const auto board = cv::aruco::CharucoBoard::create(
      b.cols, b.rows, static_cast<float>(b.square), static_cast<float>(b.marker),
      cv::aruco::getPredefinedDictionary(b.dictionary));
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat d;
  const double rms = cv::aruco::calibrateCameraCharuco(
      r.corners, r.ids, board, truth.size(), k, d, cv::noArray(), cv::noArray(), 0,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  // The same corners against the same board points: the same optimum.
  EXPECT_NEAR(rms, c.rms, 1e-6);
  EXPECT_NEAR(k.at<double>(0, 0), c.camera.fx, 1e-6 * c.camera.fx);
  EXPECT_NEAR(k.at<double>(1, 2), c.camera.cy, 1e-4);
  // With the shape estimated (the default) the rendered board, which is flat, comes out flat
  // (partial views of it too), and the camera within the flat solution's own noise of it.
  const IntrinsicsResult shaped = calibrateIntrinsics(r.views, truth.size(), {});
  ASSERT_EQ(shaped.board_shape.size(), 4u);
  EXPECT_LT(shaped.board_flatness_max, 0.0001);  // 0.1 mm: a tenth of a printed board's bow
  EXPECT_NEAR(shaped.camera.fx, c.camera.fx, 1e-3 * c.camera.fx);
  EXPECT_NEAR(shaped.camera.cy, c.camera.cy, 0.5);
}

TEST(Charuco, DictionaryNamesAndBoardChecks) {
  int id = -1;
  EXPECT_TRUE(BoardSpec::parseDictionary("DICT_5X5_100", &id));
  EXPECT_EQ(id, cv::aruco::DICT_5X5_100);
  EXPECT_TRUE(BoardSpec::parseDictionary("apriltag_36h11", &id));
  EXPECT_EQ(id, cv::aruco::DICT_APRILTAG_36h11);
  EXPECT_FALSE(BoardSpec::parseDictionary("DICT_9X9_50", &id));
  EXPECT_NE(BoardSpec::dictionaryNames().find("DICT_4X4_50"), std::string::npos);
  BoardSpec b = charuco();
  EXPECT_EQ(b.invalidReason(), "");
  EXPECT_EQ(b.objectPoints().size(), 24u);
  b.marker = b.square;
  EXPECT_NE(b.invalidReason().find("marker"), std::string::npos);
  b = charuco();
  b.cols = 12;
  b.rows = 10;  // 60 markers, DICT_4X4_50 holds 50
  EXPECT_NE(b.invalidReason().find("50"), std::string::npos) << b.invalidReason();
  // A grey image holds no board: the reason says so.
  const BoardDetection none = detectBoard(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), charuco());
  EXPECT_FALSE(none.found);
  EXPECT_NE(none.reason.find("ChArUco"), std::string::npos) << none.reason;
}

}  // namespace
}  // namespace air
