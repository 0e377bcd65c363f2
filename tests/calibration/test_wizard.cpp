#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/calibration_steps.hpp"
#include "calibration/projector_calibration.hpp"
#include "calibration/wizard.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

// A step whose solve sets one residual, or refuses.
class FakeStep final : public WizardStep {
 public:
  explicit FakeStep(bool refuse) : refuse_(refuse) {}
  std::string id() const override { return "fake"; }
  std::string title() const override { return "Fake"; }
  std::string instructions() const override { return "do nothing"; }
  CaptureVerdict capture(const CaptureInput& in) override {
    CaptureVerdict v;
    v.accepted = in.rig != nullptr;
    ++captures_;
    return v;
  }
  StepProgress progress() const override { return {captures_, 1, 0}; }
  StepReport solve(RigCalibration* rig) override {
    if (refuse_) throw InvalidInput("fake: refused");
    rig->residuals["fake"] = 1.5;
    StepReport r;
    r.step = id();
    r.passed = true;
    return r;
  }
  void reset() override { captures_ = 0; }
  int captures_ = 0;

 private:
  bool refuse_;
};

TEST(Wizard, AppliesAStepOnlyWhenAccepted) {
  CalibrationWizard w{RigCalibration{}};
  w.add(std::make_unique<FakeStep>(false));
  EXPECT_THROW(w.accept(), InvalidInput);  // nothing solved yet
  EXPECT_TRUE(w.capture({}).accepted);     // the wizard hands the step the rig so far
  w.solve();
  EXPECT_EQ(w.rig().residuals.count("fake"), 0u);  // solved, not yet accepted
  w.accept();
  EXPECT_DOUBLE_EQ(w.rig().residuals.at("fake"), 1.5);
  EXPECT_TRUE(w.finished());
  EXPECT_EQ(w.reports().size(), 1u);
}

TEST(Wizard, ARefusalLeavesTheRigUntouchedAndRedoClearsCaptures) {
  CalibrationWizard w{RigCalibration{}};
  auto step = std::make_unique<FakeStep>(true);
  FakeStep* raw = step.get();
  w.add(std::move(step));
  w.capture({});
  EXPECT_THROW(w.solve(), InvalidInput);
  EXPECT_THROW(w.accept(), InvalidInput);
  EXPECT_TRUE(w.rig().residuals.empty());
  EXPECT_EQ(raw->captures_, 1);
  w.redo();
  EXPECT_EQ(raw->captures_, 0);
  EXPECT_FALSE(w.finished());
}

// The farthest a 9x6 board's corners found in `image` are from `drawn` (px); infinite when the
// board is not found.
double worstCornerError(const cv::Mat& image, const std::vector<cv::Point2f>& drawn) {
  BoardSpec spec;
  spec.cols = 9;
  spec.rows = 6;
  const BoardDetection d = detectBoard(image, spec);
  EXPECT_TRUE(d.found) << d.reason;
  if (!d.found || d.corners.size() != drawn.size()) return 1e9;
  double worst = 0.0;
  for (size_t i = 0; i < drawn.size(); ++i)
    worst = std::max(worst, double(cv::norm(d.corners[i] - drawn[i])));
  return worst;
}

// The projected pattern's stated corners are where OpenCV finds them on the pattern itself.
TEST(Wizard, ProjectorChessboardCornersAreWhereTheyAreDrawn) {
  std::vector<cv::Point2f> corners;
  const cv::Mat img = projectorChessboard({1280, 800}, 9, 6, &corners);
  ASSERT_EQ(corners.size(), 54u);
  cv::Mat blurred;
  cv::GaussianBlur(img, blurred, {0, 0}, 1.0);  // a little focus blur, as a camera sees it
  EXPECT_LT(worstCornerError(blurred, corners),
            0.1);  // symmetric blur keeps the corner; detector subpixel accuracy ~0.05 px
}

// The sharpness check measures blur, not contrast: the same board at a third of its contrast (a
// projected board on a far wall) measures as sharp, within the change its 8-bit rounding makes,
// and a blurred one measures much less.
TEST(Wizard, BoardSharpnessIsBlurNotContrast) {
  std::vector<cv::Point2f> corners;
  const cv::Mat img = projectorChessboard({1280, 800}, 9, 6, &corners);
  BoardSpec spec;
  spec.cols = 9;
  spec.rows = 6;
  auto sharpness = [&](double blur_px, double contrast) {
    cv::Mat grey;
    img.convertTo(grey, CV_8U, contrast, 128.0 * (1.0 - contrast));
    cv::GaussianBlur(grey, grey, {0, 0}, blur_px);
    const BoardDetection d = detectBoard(grey, spec);
    EXPECT_TRUE(d.found) << d.reason;
    return d.sharpness;
  };
  const double sharp = sharpness(1.0, 1.0);
  EXPECT_NEAR(sharpness(1.0, 0.33) / sharp, 1.0, 0.25);
  EXPECT_LT(sharpness(3.0, 1.0), 0.3 * sharp);
}

TEST(Wizard, IntrinsicsStepRefusesWithReasons) {
  auto step = makeIntrinsicsStep(WhichCamera::FrontColor, BoardSpec{}, 3);
  RgbdFrame blank;
  blank.color = cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  CaptureInput in;
  in.front = &blank;
  const CaptureVerdict v = step->capture(in);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("board not found"), std::string::npos) << v.reason;
  EXPECT_EQ(step->progress().rejected, 1);
  // A board image, accepted once, then refused as too close to the first capture.
  std::vector<cv::Point2f> unused;
  cv::Mat board = projectorChessboard({640, 480}, 9, 6, &unused);
  cv::GaussianBlur(board, board, {0, 0}, 0.8);
  RgbdFrame f;
  f.color = board;
  in.front = &f;
  EXPECT_TRUE(step->capture(in).accepted);
  const CaptureVerdict again = step->capture(in);
  EXPECT_FALSE(again.accepted);
  EXPECT_NE(again.reason.find("too close"), std::string::npos) << again.reason;
}

}  // namespace
}  // namespace air

namespace air {
namespace {

// The pose-change measure of the capture checks, on a 9x6 board seen by a known camera (not the
// nominal one poseChange assumes, so the turn it measures is only approximately the true one).
std::vector<cv::Point2f> seen(const std::vector<cv::Point3f>& object, double turn_about_x_deg,
                              const cv::Vec3d& centre) {
  const cv::Matx33d k(1050, 0, 960, 0, 1050, 540, 0, 0, 1);
  cv::Vec3d rvec(turn_about_x_deg * M_PI / 180.0, 0, 0);
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  // The board's own centre stays at `centre`: t = centre - R * board centre.
  const cv::Vec3d board_centre(4 * 0.03, 2.5 * 0.03, 0);
  const cv::Vec3d t = centre - r * board_centre;
  std::vector<cv::Point2f> px;
  cv::projectPoints(object, rvec, t, k, cv::noArray(), px);
  return px;
}

TEST(PoseChange, ATurnAboutTheBoardsCentreIsNewThoughItsCornersHardlyMove) {
  BoardSpec board;
  board.cols = 9;
  board.rows = 6;
  board.square = 0.03;
  const std::vector<cv::Point3f> object = board.objectPoints();
  const cv::Size image(1920, 1080);
  const CaptureQuality q;
  const auto up = seen(object, 25, {0, 0, 0.85});
  const auto down = seen(object, -25, {0, 0, 0.85});
  const PoseChange turned = poseChange(object, up, down, image);
  // The corners move less than the shift check asks for (the case it used to refuse) ...
  EXPECT_LT(turned.shift, q.min_pose_change);
  // ... yet the board turned by 50 degrees; the nominal focal length (0.6 x 1920 = 1152 against
  // the true 1050) changes the measured angle by a few degrees at most.
  EXPECT_NEAR(turned.turn_deg, 50.0, 5.0);
  EXPECT_TRUE(turned.distinct(q));
  // The same pose again, with detection noise of 0.2 px: not new.
  auto noisy = up;
  for (size_t i = 0; i < noisy.size(); ++i) noisy[i] += cv::Point2f(i % 2 ? 0.2f : -0.2f, 0.1f);
  const PoseChange same = poseChange(object, up, noisy, image);
  EXPECT_LT(same.turn_deg, 1.0);
  EXPECT_FALSE(same.distinct(q));
  // A board moved sideways by a quarter of the image without turning: new by its shift.
  const PoseChange moved = poseChange(object, up, seen(object, 25, {0.2, 0, 0.85}), image);
  EXPECT_LT(moved.turn_deg, 2.0);
  EXPECT_TRUE(moved.distinct(q));
}

}  // namespace
}  // namespace air

namespace air {
namespace {

// A projected chessboard on a surface shaded from 15 % to 100 % across (fall-off, albedo,
// vignetting), with ambient light, blurred in linear light and 8-bit gamma-encoded as a camera
// does: normalised by the white and black projections, its corners are where they were drawn (the
// detector's own accuracy, 0.05 px); where the projector does not reach (a strip left unlit)
// the normalised image is mid-grey and the lit share says so.
TEST(Wizard, NormalisedProjectionDividesOutTheShading) {
  std::vector<cv::Point2f> corners;
  const cv::Mat pattern = projectorChessboard({1280, 800}, 9, 6, &corners);
  cv::Mat p;
  cv::cvtColor(pattern, p, cv::COLOR_BGR2GRAY);
  p.convertTo(p, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(p, p, {0, 0}, 2.0);
  cv::Mat shade(p.size(), CV_32F);
  for (int y = 0; y < shade.rows; ++y)
    for (int x = 0; x < shade.cols; ++x)
      shade.at<float>(y, x) = x < 20 ? 0.0f : 0.15f + 0.85f * static_cast<float>(x) / 1280.0f;
  const float ambient = 0.08f;
  auto encode = [](const cv::Mat& linear) {
    cv::Mat e;
    cv::pow(cv::min(linear, 1.0), 1.0 / 2.2, e);
    cv::Mat out;
    e.convertTo(out, CV_8U, 255.0);
    return out;
  };
  const cv::Mat image = encode(shade.mul(p) * 0.8 + ambient);
  const cv::Mat white = encode(shade * 0.8 + ambient);
  const cv::Mat black = encode(cv::Mat(p.size(), CV_32F, cv::Scalar(ambient)));
  double lit = 0.0;
  const cv::Mat n = normalisedProjection(image, white, black, 2.2, 0.05, &lit);
  EXPECT_NEAR(lit, 1.0 - 20.0 / 1280.0, 1e-3);
  EXPECT_EQ(n.at<std::uint8_t>(400, 5), 128);
  EXPECT_LT(worstCornerError(n, corners), 0.05);
  // Images of different sizes are refused, naming what is wrong.
  EXPECT_THROW(normalisedProjection(image, white, cv::Mat(10, 10, CV_8UC1)), InvalidInput);
}

}  // namespace
}  // namespace air

namespace air {
namespace {

// The projector step takes a white and a black reference at each pose before its patterns; a
// white that does not differ from the black (the projector off, or its light off the camera's
// view) is refused with the reason, and the step asks for the white again.
TEST(Wizard, ProjectorStepTakesAWhiteAndABlackReferenceFirst) {
  auto step = makeProjectorStep({1280, 800}, {PanTilt{0.0, 0.0}});
  EXPECT_EQ(step->progress().needed, 4);
  cv::Mat shown = step->patternToShow();
  ASSERT_FALSE(shown.empty());
  EXPECT_EQ(cv::countNonZero(shown.reshape(1) != 255), 0);  // all white first
  RgbdFrame f;
  f.color = cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(90));
  f.depth = cv::Mat(424, 512, CV_32FC1, cv::Scalar(2.0f));
  const RigCalibration rig;
  CaptureInput in;
  in.front = &f;
  in.rig = &rig;
  EXPECT_TRUE(step->capture(in).accepted);
  shown = step->patternToShow();
  EXPECT_EQ(cv::countNonZero(shown.reshape(1)), 0);  // then all black
  const CaptureVerdict same = step->capture(in);     // the "black" is as bright as the white
  EXPECT_FALSE(same.accepted);
  EXPECT_NE(same.reason.find("is the projector on"), std::string::npos) << same.reason;
  EXPECT_EQ(step->progress().accepted, 0);
  EXPECT_EQ(cv::countNonZero(step->patternToShow().reshape(1) != 255), 0);  // the white again
  // A white brighter than the black where the projector lights the wall: both accepted.
  RgbdFrame lit = f;
  lit.color = f.color.clone();
  lit.color(cv::Rect(100, 100, 400, 300)).setTo(cv::Scalar::all(230));
  in.front = &lit;
  EXPECT_TRUE(step->capture(in).accepted);
  in.front = &f;
  const CaptureVerdict black = step->capture(in);
  EXPECT_TRUE(black.accepted) << black.reason;
  EXPECT_EQ(step->progress().accepted, 2);
  // A pattern frame of another size than the references (the stream changed): refused, and the
  // step goes back to this pose's white.
  RgbdFrame other = f;
  other.color = cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90));
  in.front = &other;
  const CaptureVerdict changed = step->capture(in);
  EXPECT_FALSE(changed.accepted);
  EXPECT_NE(changed.reason.find("taking the references again"), std::string::npos)
      << changed.reason;
  EXPECT_EQ(step->progress().accepted, 0);
}

}  // namespace
}  // namespace air
