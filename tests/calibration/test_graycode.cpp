// Gray-code projector calibration on synthetic captures with known ground truth: the decoder
// against the true projector pixel of every camera pixel, the projector corners against the true
// ones, and the calibration against the true lenses and camera_from_projector.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/structured_light.hpp>
#include <random>

#include "calibration/graycode_calibration.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "graycode_synth.hpp"
#include "synthetic_views.hpp"

namespace air {
namespace {

// A modest camera keeps the test quick (rendering dominates); the projector is full size, as the
// pattern count and the lens shift are what matter there.
const cv::Size kCamera(1280, 1024);
const cv::Size kProjector(1280, 800);

GrayCodeCalibrationOptions optionsFor(const testing::GrayCodeScene& scene) {
  GrayCodeCalibrationOptions o;
  o.board = scene.board;
  o.projector = scene.projector.size();
  return o;
}

std::vector<GrayCodePose> render(const testing::GrayCodeScene& scene,
                                 const std::vector<Eigen::Isometry3d>& poses) {
  const testing::GrayCodeRenderer renderer(scene);
  std::vector<GrayCodePose> out;
  for (size_t i = 0; i < poses.size(); ++i)
    out.push_back(
        renderer.render(poses[i], "pose_" + std::to_string(i), 100u + static_cast<unsigned>(i))
            .pose);
  return out;
}

/// RMS distance from each found corner to the nearest true one (pixels). Nearest, not by id:
/// the detector may number a board from either end, which the calibration does not mind.
double rmsToNearest(const std::vector<cv::Point2f>& found, const std::vector<cv::Point2f>& truth) {
  double sum = 0.0;
  for (const cv::Point2f& f : found) {
    double best = 1e300;
    for (const cv::Point2f& t : truth)
      best = std::min(best, static_cast<double>((f - t).dot(f - t)));
    sum += best;
  }
  return std::sqrt(sum / static_cast<double>(found.size()));
}

TEST(GrayCodePatterns, FollowOpenCvOrderThenWhiteAndBlack) {
  const std::vector<cv::Mat> p = graycodePatterns(kProjector);
  const GrayCodeLayout l = GrayCodeLayout::of(kProjector);
  // 1280 columns need 11 bits, 800 rows 10; a pattern and its inverse per bit, then white, black.
  EXPECT_EQ(l.column_bits, 11);
  EXPECT_EQ(l.row_bits, 10);
  ASSERT_EQ(p.size(), 44u);
  EXPECT_EQ(l.total_images, 44);
  EXPECT_EQ(GrayCodeLayout::of({1024, 768}).pattern_images, 40);  // OpenCV's documented figure
  for (const cv::Mat& m : p) {
    ASSERT_EQ(m.type(), CV_8UC1);
    ASSERT_EQ(m.size(), kProjector);
  }
  EXPECT_EQ(cv::countNonZero(p[static_cast<size_t>(l.white_index)] != 255), 0);
  EXPECT_EQ(cv::countNonZero(p[static_cast<size_t>(l.black_index)]), 0);
  // Each pattern is followed by its inverse.
  for (int i = 0; i < l.pattern_images; i += 2)
    EXPECT_EQ(cv::countNonZero(p[static_cast<size_t>(i)] == p[static_cast<size_t>(i) + 1]), 0) << i;
  // Second implementation: decode the patterns themselves, as a camera seeing the projector's
  // own image pixel for pixel would; every projector pixel must decode to itself, and adjacent
  // columns must differ in exactly one pattern (the Gray-code property).
  const cv::Ptr<cv::structured_light::GrayCodePattern> code =
      cv::structured_light::GrayCodePattern::create(kProjector.width, kProjector.height);
  int wrong = 0;
  for (int y = 0; y < kProjector.height; y += 7)
    for (int x = 0; x < kProjector.width; x += 3) {
      cv::Point q;
      if (code->getProjPixel(p, x, y, q) || q != cv::Point(x, y)) ++wrong;
    }
  EXPECT_EQ(wrong, 0);
  for (int x = 0; x + 1 < kProjector.width; ++x) {
    int changes = 0;
    for (int i = 0; i < 2 * l.column_bits; i += 2)
      changes += p[static_cast<size_t>(i)].at<uchar>(0, x) !=
                 p[static_cast<size_t>(i)].at<uchar>(0, x + 1);
    ASSERT_EQ(changes, 1) << "columns " << x << " and " << x + 1;
  }
}

TEST(GrayCodeDecoding, AgreesWithTheTrueProjectorPixels) {
  const testing::GrayCodeScene scene = testing::airLikeGrayCodeScene(kCamera, kProjector);
  const testing::GrayCodeRenderer renderer(scene);
  const Eigen::Isometry3d pose = testing::graycodeBoardPoses(scene, 2)[1];
  const testing::GrayCodeSyntheticPose s = renderer.render(pose, "pose", 5);
  const GrayCodeDecoder decoder(kProjector);
  const cv::Mat decoded = decoder.decodePixels(s.pose.images);  // every pixel

  int truth_pixels = 0;  // on the board and lit by the projector
  int decoded_on = 0;
  int exact = 0;
  int within_one = 0;
  int decoded_off = 0;  // decoded more than 2 px away from the board
  // Where the board is, grown by 2 px: pixels beyond see only the unlit background.
  cv::Mat near_board = cv::Mat::zeros(decoded.size(), CV_8UC1);
  for (int y = 0; y < decoded.rows; ++y)
    for (int x = 0; x < decoded.cols; ++x)
      if (!std::isnan(s.projector_xy.at<cv::Vec2f>(y, x)[0])) near_board.at<uchar>(y, x) = 255;
  cv::dilate(near_board, near_board, cv::Mat(), cv::Point(-1, -1), 2);
  for (int y = 0; y < decoded.rows; ++y)
    for (int x = 0; x < decoded.cols; ++x) {
      const cv::Vec2f t = s.projector_xy.at<cv::Vec2f>(y, x);
      const cv::Vec2i d = decoded.at<cv::Vec2i>(y, x);
      const bool has_truth = !std::isnan(t[0]);
      truth_pixels += has_truth;
      if (d[0] < 0) continue;
      if (!has_truth) {
        decoded_off += near_board.at<uchar>(y, x) == 0;
        continue;
      }
      ++decoded_on;
      // Projector pixel j covers [j - 0.5, j + 0.5): the decoded pixel is the rounded truth.
      const int ex = std::abs(d[0] - static_cast<int>(std::lround(t[0])));
      const int ey = std::abs(d[1] - static_cast<int>(std::lround(t[1])));
      exact += ex == 0 && ey == 0;
      within_one += ex <= 1 && ey <= 1;
    }
  ASSERT_GT(truth_pixels, 50000);
  // Pixels are lost only where a stripe edge crosses the pixel centre, so a pattern and its
  // inverse differ by less than the white threshold: a few per cent of the board.
  EXPECT_GT(decoded_on, 0.85 * truth_pixels);
  // Off the board the background is unlit: white - black is noise, far below the shadow threshold
  // (15 grey levels against a noise of 1), so nothing there decodes. (Pixels on the board's rim,
  // partly on it with their centre just off, may.)
  EXPECT_EQ(decoded_off, 0);
  // Exact except where noise flips the bit of a stripe edge passing near the pixel centre: such
  // a flip moves the decoded pixel by one, never more (Gray code: neighbours differ in one bit).
  EXPECT_GT(exact, 0.97 * decoded_on);
  EXPECT_GT(within_one, 0.999 * decoded_on);
}

TEST(GrayCodeDecoding, LocalHomographiesMapTrueCornersToTrueProjectorPixels) {
  // The Moreno-Taubin step alone, without the board detector: the true camera pixel of each
  // corner, mapped through the homography of its decoded window, must land on the true projector
  // pixel. Decoded pixels are the truth rounded (half-pixel quantisation, uniform), ~1500 per
  // window: the fit averages that to ~0.01 px; distortion across a 41 px window adds less.
  const testing::GrayCodeScene scene = testing::airLikeGrayCodeScene(kCamera, kProjector);
  const std::vector<Eigen::Isometry3d> all = testing::graycodeBoardPoses(scene, 6);
  const std::vector<Eigen::Isometry3d> board{all[0], all[2], all[5]};  // flat, 40 deg, 28+28 deg
  const std::vector<GrayCodePose> poses = render(scene, board);
  const GrayCodeDecoder decoder(kProjector);
  for (size_t i = 0; i < poses.size(); ++i) {
    const cv::Mat decoded = decoder.decodePixels(poses[i].images);
    const std::vector<cv::Point2f> truth = testing::projectBoardIntoProjector(scene, board[i]);
    double sum = 0.0;
    int n = 0;
    for (size_t k = 0; k < truth.size(); ++k) {
      const cv::Point3f o = scene.board.objectPoints()[k];
      const Eigen::Vector2d c = scene.camera.project(board[i] * Eigen::Vector3d(o.x, o.y, o.z));
      const GrayCodeLocalMap m =
          decoder.mapToProjector(decoded, {static_cast<float>(c.x()), static_cast<float>(c.y())});
      ASSERT_EQ(m.failure, GrayCodeLocalMap::Failure::None) << "pose " << i << " corner " << k;
      const cv::Point2f e = m.projector - truth[k];
      sum += static_cast<double>(e.dot(e));
      ++n;
    }
    const double rms = std::sqrt(sum / n);
    std::printf("pose %zu: true corners mapped with %.4f px RMS error\n", i, rms);
    EXPECT_LT(rms, 0.05) << "pose " << i;
  }
}

/// Six poses rendered once per test process: rendering is most of these tests' time.
class GrayCodeCalibrationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new testing::GrayCodeScene(testing::airLikeGrayCodeScene(kCamera, kProjector));
    truth_ = new std::vector<Eigen::Isometry3d>(testing::graycodeBoardPoses(*scene_, 6));
    poses_ = new std::vector<GrayCodePose>(render(*scene_, *truth_));
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete truth_;
    delete poses_;
  }

  /// The camera as AIR's intrinsics step would give it: 15 views of a larger board spread over
  /// the whole image, corners with 0.05 px noise (what detectBoard reaches on sharp images).
  static PinholeCamera separatelyCalibratedCamera() {
    BoardSpec big = scene_->board;
    big.square = 0.06;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<BoardView> views;
    for (int i = 0; views.size() < 15 && i < 2000; ++i) {
      const Eigen::Isometry3d pose =
          poseFromRotationVector({0.6 * u(rng), 0.6 * u(rng), 0.3 * u(rng)},
                                 {-0.45 + 0.25 * u(rng), -0.3 + 0.2 * u(rng), 0.9 + 0.3 * u(rng)});
      BoardView v;
      v.name = "view" + std::to_string(views.size());
      if (testing::synthesizeCorners(scene_->camera, pose, big, 0.05, rng, &v.image_points,
                                     &v.object_points))
        views.push_back(v);
    }
    return calibrateIntrinsics(views, scene_->camera.size(), {}).camera;
  }

  static testing::GrayCodeScene* scene_;
  static std::vector<Eigen::Isometry3d>* truth_;
  static std::vector<GrayCodePose>* poses_;
};
testing::GrayCodeScene* GrayCodeCalibrationTest::scene_ = nullptr;
std::vector<Eigen::Isometry3d>* GrayCodeCalibrationTest::truth_ = nullptr;
std::vector<GrayCodePose>* GrayCodeCalibrationTest::poses_ = nullptr;

double rotationErrorDeg(const GrayCodeCalibration& g, const testing::GrayCodeScene& scene) {
  return radToDeg(
      rotationAngleBetween(g.camera_from_projector.linear(), scene.camera_from_projector.linear()));
}

double translationError(const GrayCodeCalibration& g, const testing::GrayCodeScene& scene) {
  return (g.camera_from_projector.translation() - scene.camera_from_projector.translation()).norm();
}

TEST_F(GrayCodeCalibrationTest, RecoversProjectorAndCameraFromProjector) {
  GrayCodeCalibrationOptions options = optionsFor(*scene_);
  options.camera = separatelyCalibratedCamera();  // AIR calibrates the camera first
  GrayCodeCalibrator calibrator(options);
  for (size_t i = 0; i < poses_->size(); ++i) {
    const GrayCodePoseReport& r = calibrator.addPose((*poses_)[i]);
    EXPECT_TRUE(r.used) << r.name << ": " << r.reason;
    EXPECT_EQ(r.corners_found, 54) << r.name;
    EXPECT_EQ(r.corners_used, 54) << r.name << ": " << r.rejection;
    // Windows straddle white and black squares, both decodable: most window pixels decode.
    EXPECT_GT(r.decoded_fraction, 0.8) << r.name;
    // The projector corners inherit the camera corners' error (detectBoard: 0.02-0.13 px RMS on
    // these renders, worst at 40 degrees of tilt) times the projector/camera scale (~1.7).
    const GrayCodePoseCorners& c = calibrator.corners().back();
    EXPECT_LT(rmsToNearest(c.projector, testing::projectBoardIntoProjector(*scene_, (*truth_)[i])),
              0.25)
        << r.name;
  }
  const GrayCodeCalibration g = calibrator.calibrate();
  const PinholeCamera& p = g.projector;
  const PinholeCamera& tp = scene_->projector;
  std::printf(
      "projector fx %+.3f%% fy %+.3f%% cx %+.2f cy %+.2f px; rotation %.4f deg, "
      "translation %.3f mm; rms camera %.3f projector %.3f stereo %.3f px\n",
      100 * (p.fx / tp.fx - 1), 100 * (p.fy / tp.fy - 1), p.cx - tp.cx, p.cy - tp.cy,
      rotationErrorDeg(g, *scene_), 1000 * translationError(g, *scene_), g.camera_rms,
      g.projector_rms, g.stereo_rms);
  // The targets. Each holds with margin: ~0.1 px projector corners over 6 poses x 54
  // corners give focal errors of ~0.1 % and principal-point errors of ~1 px (pure 0.1 px noise
  // on a similar six-pose set gave 0.06 %, 0.5 px in cx and 1.2 px in cy, RMS over 20 trials);
  // camera_from_projector inherits the board poses' errors, ~0.05 deg and < 1 mm. Measured here
  // (corners refined by cornerSubPix, see chessboard.cpp): fx +0.01 %, fy -0.01 %, cx +0.3 px,
  // cy +0.8 px, 0.03 deg, 0.3 mm, projector RMS 0.14 px.
  EXPECT_NEAR(p.fx, tp.fx, 0.005 * tp.fx);
  EXPECT_NEAR(p.fy, tp.fy, 0.005 * tp.fy);
  EXPECT_NEAR(p.cx, tp.cx, 2.0);
  EXPECT_NEAR(p.cy, tp.cy, 2.0);
  EXPECT_LT(rotationErrorDeg(g, *scene_), 0.1);
  EXPECT_LT(translationError(g, *scene_), 0.002);  // metres, the board's unit
  EXPECT_LE(g.projector_rms, 0.3);
  // The given camera is kept; its board fits reproject to the corner error (~0.1 px).
  EXPECT_TRUE(g.camera_fixed);
  EXPECT_EQ(g.camera.fx, options.camera->fx);
  EXPECT_EQ(g.camera.dist, options.camera->dist);
  EXPECT_LT(g.camera_rms, 0.2);
  EXPECT_LT(g.stereo_rms, 0.3);
  EXPECT_GT(g.seconds, 0.0);
  ASSERT_EQ(g.poses.size(), 6u);
  for (const GrayCodePoseReport& r : g.poses) {
    EXPECT_GT(r.projector_rms, 0.0) << r.name;
    EXPECT_GT(r.camera_rms, 0.0) << r.name;
  }
}

TEST_F(GrayCodeCalibrationTest, CalibratesTheCameraFromTheSamePosesWhenNotGiven) {
  const GrayCodeCalibration g = calibrateGrayCode(*poses_, optionsFor(*scene_));
  const PinholeCamera& tp = scene_->projector;
  // The projector's calibration does not depend on the camera's: the same targets hold.
  EXPECT_NEAR(g.projector.fx, tp.fx, 0.005 * tp.fx);
  EXPECT_NEAR(g.projector.fy, tp.fy, 0.005 * tp.fy);
  EXPECT_NEAR(g.projector.cx, tp.cx, 2.0);
  EXPECT_NEAR(g.projector.cy, tp.cy, 2.0);
  EXPECT_LE(g.projector_rms, 0.3);
  EXPECT_FALSE(g.camera_fixed);
  const PinholeCamera& tc = scene_->camera;
  EXPECT_NEAR(g.camera.fx, tc.fx, 0.005 * tc.fx);
  EXPECT_LT(g.camera_rms, 0.2);
  // The boards fill only the projector's part of the wider camera view (~37 of 60 degrees), so
  // the camera's principal point is weakly held (measured 2.5-4 px off), and through it the
  // rotation (4 px at fx 1108 is 0.2 deg): the wider tolerances say so. Calibrate the camera
  // separately (as the test above) for the 0.1 deg target.
  EXPECT_NEAR(g.camera.cx, tc.cx, 6.0);
  EXPECT_NEAR(g.camera.cy, tc.cy, 6.0);
  EXPECT_LT(rotationErrorDeg(g, *scene_), 0.3);
  EXPECT_LT(translationError(g, *scene_), 0.002);
}

// Refusals, on a small camera (they need no accuracy, only the right reason).
const cv::Size kSmallCamera(640, 512);

TEST(GrayCodeRefusals, FewerThanThreeUsablePoses) {
  const testing::GrayCodeScene scene = testing::airLikeGrayCodeScene(kSmallCamera, kProjector);
  const std::vector<GrayCodePose> poses = render(scene, testing::graycodeBoardPoses(scene, 2));
  try {
    calibrateGrayCode(poses, optionsFor(scene));
    FAIL() << "two poses were accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("only 2 of 2 board poses usable, at least 3"),
              std::string::npos)
        << e.what();
  }
}

TEST(GrayCodeRefusals, BoardNeverFound) {
  const testing::GrayCodeScene scene = testing::airLikeGrayCodeScene(kSmallCamera, kProjector);
  std::vector<Eigen::Isometry3d> away = testing::graycodeBoardPoses(scene, 3);
  for (Eigen::Isometry3d& t : away) t.translation().x() += 3.0;  // far beside the camera's view
  const std::vector<GrayCodePose> poses = render(scene, away);
  GrayCodeCalibrator calibrator(optionsFor(scene));
  for (const GrayCodePose& p : poses) {
    const GrayCodePoseReport& r = calibrator.addPose(p);
    EXPECT_FALSE(r.used);
    EXPECT_NE(r.reason.find("board not found"), std::string::npos) << r.reason;
  }
  try {
    calibrator.calibrate();
    FAIL() << "calibrated without a board";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("9x6 chessboard was never found"), std::string::npos) << what;
    EXPECT_NE(what.find("pose_2: board not found"), std::string::npos) << what;
  }
}

TEST(GrayCodeRefusals, PatternsNotDecodedWithTheProjectorOff) {
  testing::GrayCodeScene scene = testing::airLikeGrayCodeScene(kSmallCamera, kProjector);
  scene.projector_power = 0.0;  // only ambient light: white and black images alike
  scene.ambient = 0.5;          // bright enough to find the board
  const std::vector<GrayCodePose> poses = render(scene, testing::graycodeBoardPoses(scene, 3));
  GrayCodeCalibrator calibrator(optionsFor(scene));
  for (const GrayCodePose& p : poses) {
    const GrayCodePoseReport& r = calibrator.addPose(p);
    EXPECT_EQ(r.corners_found, 54) << r.reason;  // the board is seen...
    EXPECT_FALSE(r.used);                        // ...but nothing is decoded
    // White - black is noise alone (sigma 1 grey level): its median is 0 or 1.
    EXPECT_LE(r.contrast, 1.0);
    EXPECT_NE(r.reason.find("patterns not decoded: white and black images differ"),
              std::string::npos)
        << r.reason;
  }
  try {
    calibrator.calibrate();
    FAIL() << "calibrated with the projector off";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("patterns were not decoded in any of the 3 poses"), std::string::npos)
        << what;
    EXPECT_NE(what.find("is the projector on"), std::string::npos) << what;
  }
}

TEST(GrayCodeRefusals, WrongNumberOfImages) {
  const testing::GrayCodeScene scene = testing::airLikeGrayCodeScene(kSmallCamera, kProjector);
  std::vector<GrayCodePose> poses = render(scene, testing::graycodeBoardPoses(scene, 1));
  poses[0].images.pop_back();
  GrayCodeCalibrator calibrator(optionsFor(scene));
  try {
    calibrator.addPose(poses[0]);
    FAIL() << "43 images were accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("pose_0: 43 images, 44 expected for a 1280x800 projector"),
              std::string::npos)
        << e.what();
  }
}

TEST(GrayCodeRefusals, CornersWithTooFewDecodedPixelsAreCounted) {
  const testing::GrayCodeScene scene = testing::airLikeGrayCodeScene(kSmallCamera, kProjector);
  const std::vector<GrayCodePose> poses = render(scene, testing::graycodeBoardPoses(scene, 1));
  GrayCodeCalibrationOptions options = optionsFor(scene);
  // More than a 41x41 window (1681 pixels) can ever hold: every corner is rejected.
  options.decode.min_decoded_pixels = 1700;
  GrayCodeCalibrator calibrator(options);
  const GrayCodePoseReport& r = calibrator.addPose(poses[0]);
  EXPECT_FALSE(r.used);
  EXPECT_EQ(r.corners_rejected, 54);
  EXPECT_NE(r.rejection.find("54 of 54 corners rejected: 54 with too few decoded pixels"),
            std::string::npos)
      << r.rejection;
  EXPECT_NE(r.rejection.find("1700 needed"), std::string::npos) << r.rejection;
}

}  // namespace
}  // namespace air
