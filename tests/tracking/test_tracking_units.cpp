// Unit tests of pipeline/tracking on exact synthetic depth (synthetic_rear.hpp): background model,
// segmentation, head and eye, Kalman filter, face detector, options and input errors. The truth
// is the synthetic scene's; the integration tests (test_head_tracking_sim.cpp) use the virtual rig.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <tuple>

#include "geometry/errors.hpp"
#include "synthetic_rear.hpp"
#include "tracking/background_model.hpp"
#include "tracking/eye_filter.hpp"
#include "tracking/face_detector.hpp"
#include "tracking/head_estimator.hpp"
#include "tracking/head_tracker.hpp"
#include "tracking/person_segmenter.hpp"

namespace air::tracking {
namespace {

using test::SynthBox;
using test::SyntheticRear;
using test::SynthPerson;

RgbdIntrinsics rearIntrinsics(const SyntheticRear& s) {
  RgbdIntrinsics in;
  in.depth = s.camera;
  in.color = s.camera;
  return in;
}

RgbdFrame frameAt(const cv::Mat& depth, double t, std::uint64_t seq) {
  RgbdFrame f;
  f.sequence = seq;
  f.depth_time = fromSeconds(t);
  f.color_time = f.depth_time;
  f.depth = depth;
  return f;
}

template <class F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

// ------------------------------------------------------------------ background model

TEST(BackgroundModel, LearnsTheFarthestSurfaceWhilePeoplePass) {
  SyntheticRear s;
  s.wall_z = -3.5;
  BackgroundModel model;
  // A box passes in front of the wall during learning: 10 of 30 frames show it.
  for (int i = 0; i < 30; ++i) {
    s.boxes.clear();
    if (i % 3 == 0) s.boxes.push_back({Eigen::Vector3d(0.0, -0.2, -2.0), {0.6, 0.6, 0.3}});
    model.learn(s.render(100 + i));
  }
  ASSERT_TRUE(model.learned());
  s.boxes.clear();
  s.noise_scale = 0.0;
  const cv::Mat wall = s.render(0);
  // Mean of ~20 samples of σ(z) noise: within 3σ/sqrt(20) of the wall; the box (1.5 m nearer)
  // left nothing behind.
  double worst = 0.0;
  for (int v = 0; v < wall.rows; v += 7)
    for (int u = 0; u < wall.cols; u += 7) {
      const float z = wall.at<float>(v, u);
      if (z <= 0.0f) continue;
      const double err = std::abs(static_cast<double>(model.depth().at<float>(v, u) - z)) /
                         model.options().noise.sigma(z);
      worst = std::max(worst, err);
    }
  EXPECT_LT(worst, 3.0 * std::sqrt(30.0 / 20.0) * 1.5);
}

TEST(BackgroundModel, ForegroundIsNearerThanTheMargin) {
  cv::Mat bg(4, 4, CV_32FC1, cv::Scalar(3.0f));
  bg.at<float>(3, 3) = 0.0f;  // never measured
  BackgroundModel model;
  for (int i = 0; i < model.options().learning_frames; ++i) model.learn(bg);
  const double m = model.margin(3.0);
  EXPECT_NEAR(m, 0.05 + 3.0 * (0.0012 + 0.0019 * 2.6 * 2.6), 1e-12);  // the documented formula
  cv::Mat now = bg.clone();
  now.at<float>(0, 0) = static_cast<float>(3.0 - 1.1 * m);  // nearer than the margin
  now.at<float>(0, 1) = static_cast<float>(3.0 - 0.9 * m);  // within it: background
  now.at<float>(0, 2) = 0.0f;                               // no measurement
  now.at<float>(3, 3) = 2.0f;                               // something where nothing was
  cv::Mat mask;
  model.foreground(now, mask);
  EXPECT_EQ(mask.at<std::uint8_t>(0, 0), 255);
  EXPECT_EQ(mask.at<std::uint8_t>(0, 1), 0);
  EXPECT_EQ(mask.at<std::uint8_t>(0, 2), 0);
  EXPECT_EQ(mask.at<std::uint8_t>(3, 3), 255);
  EXPECT_EQ(mask.at<std::uint8_t>(1, 1), 0);
}

TEST(BackgroundModel, AFartherSurfaceReplacesTheModelAndStaticThingsAreAbsorbedPeopleNot) {
  BackgroundOptions o;
  o.absorb_frames = 40;
  o.update_interleave = 2;
  BackgroundModel model(o);
  const cv::Mat person(2, 2, CV_32FC1, cv::Scalar(1.5f));  // someone stood here while learning
  for (int i = 0; i < o.learning_frames; ++i) model.learn(person);
  EXPECT_FLOAT_EQ(model.depth().at<float>(0, 0), 1.5f);
  // They leave: the wall behind them (3 m) replaces the model within one interleave cycle.
  const cv::Mat wall(2, 2, CV_32FC1, cv::Scalar(3.0f));
  for (int i = 0; i < o.update_interleave; ++i) model.update(wall, cv::Mat());
  EXPECT_FLOAT_EQ(model.depth().at<float>(0, 0), 3.0f);
  EXPECT_FLOAT_EQ(model.depth().at<float>(1, 1), 3.0f);
  // A chair put down at 2 m (row 0) and a person standing still at 2 m (row 1, marked).
  const cv::Mat near(2, 2, CV_32FC1, cv::Scalar(2.0f));
  cv::Mat people = cv::Mat::zeros(2, 2, CV_8UC1);
  people.row(1).setTo(255);
  for (int i = 0; i < o.absorb_frames - 4; ++i) model.update(near, people);
  EXPECT_FLOAT_EQ(model.depth().at<float>(0, 0), 3.0f) << "absorbed too early";
  for (int i = 0; i < 8; ++i) model.update(near, people);
  EXPECT_FLOAT_EQ(model.depth().at<float>(0, 0), 2.0f) << "the chair is background after 40 frames";
  EXPECT_FLOAT_EQ(model.depth().at<float>(1, 0), 3.0f) << "a tracked person is never absorbed";
}

TEST(BackgroundModel, BadDepthImagesNameTheFrame) {
  BackgroundModel model;
  EXPECT_NE(messageOf([&] { model.learn(cv::Mat()); }).find("rear depth frame"), std::string::npos);
  EXPECT_NE(messageOf([&] { model.learn(cv::Mat(4, 4, CV_16UC1)); }).find("CV_32FC1"),
            std::string::npos);
  model.learn(cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.0f)));
  EXPECT_NE(messageOf([&] { model.learn(cv::Mat(5, 4, CV_32FC1, cv::Scalar(1.0f))); }).find("4x5"),
            std::string::npos);
  BackgroundOptions bad;
  bad.adapt_rate = 0.0;
  EXPECT_NE(messageOf([&] { BackgroundModel m(bad); }).find("background.adapt_rate"),
            std::string::npos);
}

// ------------------------------------------------------------------ segmentation

struct Segmented {
  std::vector<PersonBlob> blobs;
  cv::Mat labels;
};

Segmented segmentScene(const SyntheticRear& scene, std::uint64_t seed) {
  SyntheticRear empty = scene;
  empty.people.clear();
  empty.boxes.clear();
  BackgroundOptions options;
  options.learning_frames = 5;  // enough for a mean within the margin; keeps the tests quick
  BackgroundModel model(options);
  for (int i = 0; i < options.learning_frames; ++i) model.learn(empty.render(seed + 1 + i));
  const cv::Mat depth = scene.render(seed);
  cv::Mat mask;
  model.foreground(depth, mask);
  const PersonSegmenter segmenter(scene.camera, scene.world_from_rear, scene.up);
  Segmented out;
  out.blobs = segmenter.segment(depth, mask, &out.labels);
  return out;
}

TEST(PersonSegmenter, PeopleOverlappingInTheImageAtDifferentDepthsAreSeparateBlobs) {
  SyntheticRear s;
  // One person 1.8 m away, another 1.0 m behind and 0.3 m to the side: their images overlap.
  s.people.push_back({Eigen::Vector3d(0.0, 1.1, -1.85)});
  s.people.push_back({Eigen::Vector3d(0.3, 1.1, -2.85), 1.85});
  const Segmented seg = segmentScene(s, 5);
  ASSERT_EQ(seg.blobs.size(), 2u);
  // Each blob's points lie on one person: within body radius + noise of its axis.
  for (const PersonBlob& b : seg.blobs) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : b.points) mean += p.cast<double>();
    mean /= static_cast<double>(b.points.size());
    const int who = std::abs(mean.z() + 1.85) < std::abs(mean.z() + 2.85) ? 0 : 1;
    const Eigen::Vector3d axis = s.people[static_cast<std::size_t>(who)].floor;
    int off = 0;
    for (const auto& p : b.points) {
      Eigen::Vector3d d = p.cast<double>() - axis;
      d.y() = 0.0;
      if (d.norm() > 0.2 + 0.05) ++off;  // body radius + a generous 5 cm of noise
    }
    EXPECT_LT(off, static_cast<int>(b.points.size()) / 100) << "person " << who;
    // The top of the blob is the top of that person's head (seen from below: within 3 cm).
    EXPECT_NEAR(b.top_height, s.people[static_cast<std::size_t>(who)].height - 1.1, 0.03);
  }
  EXPECT_EQ(cv::countNonZero(seg.labels),
            static_cast<int>(seg.blobs[0].points.size() + seg.blobs[1].points.size()));
}

TEST(PersonSegmenter, SpeckleAndSmallObjectsAreNotPeople) {
  SyntheticRear s;
  s.boxes.push_back({Eigen::Vector3d(0.5, 0.5, -2.0), {0.1, 0.1, 0.1}});   // 10 cm: too small
  s.boxes.push_back({Eigen::Vector3d(-0.6, 0.9, -2.0), {0.6, 0.1, 0.4}});  // flat: too low
  const Segmented seg = segmentScene(s, 9);
  EXPECT_TRUE(seg.blobs.empty());
  // Isolated foreground pixels vanish in the opening.
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(2.0f));
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) mask.at<std::uint8_t>(rng() % 480, rng() % 640) = 255;
  const PersonSegmenter segmenter(s.camera, s.world_from_rear, s.up);
  EXPECT_TRUE(segmenter.segment(depth, mask).empty());
}

// ------------------------------------------------------------------ head and eye

struct HeadRun {
  std::optional<HeadMeasurement> m;
  Eigen::Vector3d truth_eye;
  Eigen::Vector3d truth_centre;
};

/// The synthetic heads have their eyes on the head's axis: the estimator's options to match
/// (its default puts them 9 cm in front, as a real person's are).
HeadOptions eyeOnTheAxis() {
  HeadOptions o;
  o.eye_forward = 0.0;
  return o;
}

HeadRun headOf(const SynthPerson& person, std::uint64_t seed, HeadOptions options = eyeOnTheAxis(),
               double noise_scale = 1.0, int fattening_px = 0) {
  SyntheticRear s;
  s.noise_scale = noise_scale;
  s.fattening_px = fattening_px;
  s.people.push_back(person);
  const Segmented seg = segmentScene(s, seed);
  HeadRun run;
  run.truth_eye = person.eye(s.up, options.eye_below_top);
  run.truth_centre = person.headCentre(s.up);
  if (seg.blobs.empty()) return run;
  const HeadEstimator est(s.camera.size(), s.up, s.world_from_rear.translation(), options);
  run.m = est.estimate(seg.blobs.front());
  return run;
}

TEST(HeadEstimator, EyeOfOnePersonAt1To3Metres) {
  // Kinect 360 noise (σ 2 mm at 1 m, 14 mm at 3 m) on exact geometry; one frame, no filter.
  // Over 12 seeds the worst eye errors were 1.7, 3.1 and 6.8 mm at 1, 2 and 3 m (radius 1.0,
  // 1.8, 3.9 mm): the bounds are about 3x those.
  for (double range : {1.0, 2.0, 3.0}) {
    SCOPED_TRACE("range " + std::to_string(range));
    const SynthPerson p{Eigen::Vector3d(0.1, 1.1, -0.05 - range)};
    const HeadRun run = headOf(p, 40 + static_cast<std::uint64_t>(range * 10));
    ASSERT_TRUE(run.m.has_value());
    const double bound = 0.002 + 0.002 * range * range;  // 4 mm at 1 m, 20 mm at 3 m
    EXPECT_LT((run.m->eye - run.truth_eye).norm(), bound);
    EXPECT_NEAR(run.m->radius, p.head_radius, 0.5 * bound);
    EXPECT_GT(run.m->points, 100);
  }
}

TEST(HeadEstimator, IsUnbiasedAt3MetresWithKinect360Noise) {
  // Point-to-sphere fits, or point selections that look at the noisy depths, come out ~1 cm
  // small and near at 3 m (σ 14 mm); the ray-residual fit with ray-based selection does not.
  // Mean over 16 seeds: its noise is ~4 mm / sqrt(16) = 1 mm, so 3 mm is a 3σ bound.
  const SynthPerson p{Eigen::Vector3d(-0.2, 1.1, -3.05)};
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double radius_sum = 0.0;
  int n = 0;
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    const HeadRun run = headOf(p, 1000 + seed * 31);
    if (!run.m) continue;
    sum += run.m->eye - run.truth_eye;
    radius_sum += run.m->radius - p.head_radius;
    ++n;
  }
  ASSERT_GE(n, 14);
  EXPECT_LT((sum / n).norm(), 0.003);
  EXPECT_LT(std::abs(radius_sum / n), 0.003);
}

TEST(HeadEstimator, EyeOffsetsAreAppliedAlongUpAndTowardsTheCamera) {
  const SynthPerson p{Eigen::Vector3d(0.3, 1.1, -1.8)};
  HeadOptions a = eyeOnTheAxis();
  HeadOptions b;
  b.eye_below_top = 0.08;
  b.eye_forward = 0.07;
  const HeadRun ra = headOf(p, 77, a);
  const HeadRun rb = headOf(p, 77, b);  // same noise: same fit
  ASSERT_TRUE(ra.m && rb.m);
  SyntheticRear s;
  Eigen::Vector3d forward = s.world_from_rear.translation() - ra.m->centre;
  forward -= forward.dot(s.up) * s.up;
  const Eigen::Vector3d expected = ra.m->eye + s.up * (0.11 - 0.08) + 0.07 * forward.normalized();
  EXPECT_LT((rb.m->eye - expected).norm(), 1e-9);
  EXPECT_LT((ra.m->top - ra.m->eye - s.up * 0.11).norm(), 1e-9);
}

// A head is taller than it is long and narrower across: fitted as a sphere its top (centre +
// radius) falls short; fitted as the adult-mean ellipsoid it does not, and a head that is not the
// mean (the model mismatch a real person brings) costs about what the difference in shape says.
// Means over 8 seeds at 2 m (Kinect 360 noise; one fit's eye noise ~3 mm, so ~1 mm on the mean).
TEST(HeadEstimator, TheHeadIsAnEllipsoidNotASphere) {
  const auto meanTopError = [](const SynthPerson& p, const HeadOptions& o) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
      const HeadRun run = headOf(p, 500 + seed * 13, o);
      if (!run.m) continue;
      const SyntheticRear s;
      sum += run.m->top - (p.floor + s.up * p.height);
      ++n;
    }
    EXPECT_GE(n, 7);
    return Eigen::Vector3d(sum / std::max(n, 1));
  };
  const SyntheticRear s;
  SynthPerson mean_head{Eigen::Vector3d(0.2, 1.1, -2.05)};
  HeadOptions sphere = eyeOnTheAxis();
  sphere.head_breadth_ratio = sphere.head_height_ratio = 1.0;
  sphere.fit_breadth = false;
  const Eigen::Vector3d as_sphere = meanTopError(mean_head, sphere);
  const Eigen::Vector3d as_ellipsoid = meanTopError(mean_head, eyeOnTheAxis());
  std::printf(
      "[ figures  ] top of an adult-mean head at 2 m: as a sphere %.1f mm low, as the "
      "ellipsoid %.1f mm off\n",
      -as_sphere.dot(s.up) * 1e3, as_ellipsoid.norm() * 1e3);
  // The sphere's top: at most the half-length above the centre, 1.15 - 1 = 15 mm short at least.
  EXPECT_LT(as_sphere.dot(s.up), -0.010);
  EXPECT_LT(as_ellipsoid.norm(), 0.004);
  // A taller, narrower head than the mean (1.21 and 0.75): its top is 6 mm above where the mean
  // height puts it on the same half-length (the breadth is fitted); allow that plus the mean's
  // 4 mm. With the breadth held at the mean's the fit comes out small and 14 mm low.
  SynthPerson other = mean_head;
  other.head_height_ratio = 1.21;
  other.head_breadth_ratio = 0.75;
  const Eigen::Vector3d mismatch = meanTopError(other, eyeOnTheAxis());
  std::printf("[ figures  ] a 1.21/0.75 head fitted as the 1.15/0.8 mean: top %.1f mm off\n",
              mismatch.norm() * 1e3);
  EXPECT_LT(mismatch.norm(), 0.010);
  HeadOptions held = eyeOnTheAxis();
  held.fit_breadth = false;
  EXPECT_GT(meanTopError(other, held).norm(), 0.010);
  // A sphere head is fitted well as a sphere (the plain body of the first wave).
  SynthPerson ball = mean_head;
  ball.head_breadth_ratio = ball.head_height_ratio = 1.0;
  EXPECT_LT(meanTopError(ball, sphere).norm(), 0.004);
}

// Depth noise correlated over the image (a structured-light camera's block matcher) averages
// away far less over a head than white noise: the estimator measures the area over which its
// residuals are correlated and inflates the eye's covariance by it, so the filter does not trust
// one frame's fit as if its thousand points were independent. A 9 x 9 box-averaged field has
// correlation (9 - lag) / 9 along a row, a separable area of (1 + 2 * 36/9)^2 = 81 px; the
// estimate stops where the measured correlation first falls to zero, so it reads lower.
TEST(HeadEstimator, CorrelatedDepthNoiseInflatesTheEyesCovariance) {
  const SynthPerson p{Eigen::Vector3d(0.0, 1.1, -1.55)};
  const auto run = [&](int correlation_px) {
    SyntheticRear s;
    s.correlation_px = correlation_px;
    s.people.push_back(p);
    const Segmented seg = segmentScene(s, 61);
    EXPECT_FALSE(seg.blobs.empty());
    const HeadEstimator est(s.camera.size(), s.up, s.world_from_rear.translation(), eyeOnTheAxis());
    return seg.blobs.empty() ? std::optional<HeadMeasurement>() : est.estimate(seg.blobs.front());
  };
  const std::optional<HeadMeasurement> white = run(1);
  const std::optional<HeadMeasurement> correlated = run(9);
  ASSERT_TRUE(white && correlated);
  std::printf("[ figures  ] residuals correlated over %.1f px (white) and %.1f px (9 x 9 field)\n",
              white->noise_correlation_area, correlated->noise_correlation_area);
  EXPECT_LT(white->noise_correlation_area, 2.5);  // white: 1 plus the estimate's own noise
  EXPECT_GT(correlated->noise_correlation_area, 20.0);
  EXPECT_LT(correlated->noise_correlation_area, 120.0);
  // The covariance follows (the default inflation, 4, is the floor).
  EXPECT_GT(correlated->eye_covariance.trace(), 4.0 * white->eye_covariance.trace());
}

// A structured-light camera fattens a head's silhouette (its block matcher's window straddling
// the edge matches the nearer surface): the pixels just outside the head read the head's depth.
// The estimator leaves out the points within silhouette_margin_px of the blob's edge. On this
// plain synthetic head the fattened rim costs little even when taken (its rays miss the fitted
// head and the incidence cut drops them: 0.6-0.8 mm over these seeds); on the virtual rig's people
// it does cost (HeadTrackingSim.TheSilhouetteMarginWithstandsTheFattenedEdges). Here: the margin
// leaves a fattened and a clean head unbiased and measured. Means over 8 seeds at 2.5 m with the
// Kinect 360's 2 px (one fit's eye noise ~5 mm there, so ~2 mm on the mean).
TEST(HeadEstimator, LeavesTheFattenedSilhouetteOut) {
  const SynthPerson p{Eigen::Vector3d(0.1, 1.1, -2.55)};
  struct Bias {
    Eigen::Vector3d eye = Eigen::Vector3d::Zero();
    double radius = 0.0;
  };
  const auto meanBias = [&](int fattening_px, int margin_px) {
    HeadOptions o = eyeOnTheAxis();
    o.silhouette_margin_px = margin_px;
    Bias b;
    int n = 0;
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
      const HeadRun run = headOf(p, 700 + seed * 17, o, 1.0, fattening_px);
      if (!run.m) continue;
      b.eye += run.m->eye - run.truth_eye;
      b.radius += run.m->radius - p.head_radius;
      ++n;
    }
    EXPECT_GE(n, 7);
    b.eye /= std::max(n, 1);
    b.radius /= std::max(n, 1);
    return b;
  };
  const Bias taken = meanBias(2, 0);
  const Bias left_out = meanBias(2, 2);
  const Bias clean = meanBias(0, 2);
  std::printf(
      "[ figures  ] a 2 px fattened head at 2.5 m: eye %.1f mm off (radius %+.1f mm) with its "
      "silhouette, %.1f mm (%+.1f) without; unfattened without it %.1f mm (%+.1f)\n",
      taken.eye.norm() * 1e3, taken.radius * 1e3, left_out.eye.norm() * 1e3, left_out.radius * 1e3,
      clean.eye.norm() * 1e3, clean.radius * 1e3);
  EXPECT_LT(left_out.eye.norm(), 0.004);
  EXPECT_LT(std::abs(left_out.radius), 0.002);
  EXPECT_LT(clean.eye.norm(), 0.004);  // and the margin costs a head without fattening nothing
  // Options name the field.
  HeadOptions bad;
  bad.silhouette_margin_px = -1;
  EXPECT_NE(bad.invalidReason().find("head.silhouette_margin_px"), std::string::npos);
}

// One frame tells a head's size poorly under depth noise correlated over the image, and the
// eye's height moves with the size (the top is 1.15 radii above the centre). A shape learned
// over frames (HeadShape, what the tracker gives) as the fit's prior steadies it. 12 seeds at
// 2.5 m in a 9 x 9 correlated field; the shape given is the truth within its 2 mm.
TEST(HeadEstimator, ALearnedHeadShapeSteadiesTheEye) {
  SynthPerson p{Eigen::Vector3d(-0.1, 1.1, -2.55)};
  p.head_radius = 0.094;
  p.head_breadth_ratio = 0.77;
  HeadShape shape;
  shape.radius = p.head_radius + 0.001;
  shape.radius_sigma = 0.002;
  shape.breadth_ratio = p.head_breadth_ratio;
  shape.breadth_sigma = 0.02;
  std::vector<double> alone, shaped;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    SyntheticRear s;
    s.correlation_px = 9;
    s.people.push_back(p);
    const Segmented seg = segmentScene(s, 900 + seed * 7);
    ASSERT_FALSE(seg.blobs.empty());
    const HeadEstimator est(s.camera.size(), s.up, s.world_from_rear.translation(), eyeOnTheAxis());
    const std::optional<HeadMeasurement> free = est.estimate(seg.blobs.front());
    if (!free) continue;  // a frame whose fit is not a head's (counted below)
    int asked = 0;
    const std::optional<HeadMeasurement> with = est.estimate(
        seg.blobs.front(), [&](const HeadMeasurement& frame) -> std::optional<HeadShape> {
          ++asked;
          EXPECT_LT((frame.eye - free->eye).norm(), 1e-12);  // asked with the frame's own fit
          return shape;
        });
    const std::optional<HeadMeasurement> none = est.estimate(
        seg.blobs.front(), [](const HeadMeasurement&) { return std::optional<HeadShape>(); });
    ASSERT_TRUE(with && none);
    EXPECT_EQ(asked, 1);
    EXPECT_FALSE(free->shape_prior);
    EXPECT_TRUE(with->shape_prior);
    // The frame's own shape is kept beside the shaped fit (what a tracker learns from) ...
    EXPECT_EQ(with->frame_radius, free->radius);
    EXPECT_EQ(with->frame_breadth_ratio, free->breadth_ratio);
    // ... and no shape is the frame's fit alone.
    EXPECT_FALSE(none->shape_prior);
    EXPECT_EQ(none->eye, free->eye);
    alone.push_back((free->eye - p.eye(s.up)).norm());
    shaped.push_back((with->eye - p.eye(s.up)).norm());
  }
  ASSERT_GE(alone.size(), 10u);
  const auto rms = [](const std::vector<double>& e) {
    double sq = 0.0;
    for (double x : e) sq += x * x;
    return std::sqrt(sq / static_cast<double>(e.size()));
  };
  std::printf(
      "[ figures  ] eye RMS at 2.5 m, correlated noise: %.1f mm alone, %.1f mm with the "
      "learned shape (%zu of 12 frames a head)\n",
      rms(alone) * 1e3, rms(shaped) * 1e3, alone.size());
  EXPECT_LT(rms(shaped), 0.6 * rms(alone));
}

TEST(HeadEstimator, ABoxIsNotAHeadNorIsAHeadCutByTheImageBorder) {
  SyntheticRear s;
  s.boxes.push_back({Eigen::Vector3d(0.0, 0.2, -2.0), {0.4, 1.8, 0.4}});  // a person-sized box
  const Segmented seg = segmentScene(s, 21);
  ASSERT_FALSE(seg.blobs.empty());
  const HeadEstimator est(s.camera.size(), s.up, s.world_from_rear.translation());
  EXPECT_FALSE(est.estimate(seg.blobs.front()).has_value());
  // A person so near that the head leaves the top of the image (the camera sees up to ~44 deg).
  const SynthPerson tall{Eigen::Vector3d(0.0, 1.1, -0.75), 1.9};
  const HeadRun cut = headOf(tall, 22);
  EXPECT_FALSE(cut.m.has_value());
}

// ------------------------------------------------------------------ Kalman filter

TEST(EyeFilter, FollowsConstantVelocityWithoutLagAndPredicts) {
  EyeFilter f;
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d v(1.0, 0.0, -0.5);  // 1.1 m/s
  const double sigma = 0.005;
  const Eigen::Matrix3d r = sigma * sigma * Eigen::Matrix3d::Identity();
  std::vector<double> err_filtered, err_measured;
  for (int i = 0; i <= 60; ++i) {
    const double t = i / 30.0;
    const Eigen::Vector3d truth = Eigen::Vector3d(0.0, -0.6, -2.0) + v * t;
    const Eigen::Vector3d z = truth + sigma * Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (i == 0) {
      f.reset(fromSeconds(t), z, r);
    } else {
      f.predict(fromSeconds(t));
      f.update(z, r);
    }
    if (t >= 1.0) {
      err_filtered.push_back((f.position() - truth).norm());
      err_measured.push_back((z - truth).norm());
    }
  }
  double ef = 0.0, em = 0.0;
  for (double e : err_filtered) ef += e * e;
  for (double e : err_measured) em += e * e;
  ef = std::sqrt(ef / static_cast<double>(err_filtered.size()));
  em = std::sqrt(em / static_cast<double>(err_measured.size()));
  // No lag at constant velocity: the error is what the filter believes its own uncertainty is
  // (within the sampling spread of 30 frames: a factor 1.5), and below the measurement noise.
  const double believed = std::sqrt(f.positionCovariance().trace());
  EXPECT_LT(ef, em);
  EXPECT_LT(ef, 1.5 * believed);
  EXPECT_GT(ef, believed / 1.5);
  EXPECT_LT((f.velocity() - v).norm(), 0.15);  // velocity sigma believed: ~4 cm/s per axis
  // 50 ms ahead, about as good as now: the velocity error adds ~0.05 x 4 cm/s per axis.
  const Eigen::Vector3d ahead = f.predictPosition(f.time() + fromSeconds(0.05));
  const Eigen::Vector3d truth_ahead = Eigen::Vector3d(0.0, -0.6, -2.0) + v * (2.0 + 0.05);
  EXPECT_LT((ahead - truth_ahead).norm(), 3.0 * believed);
  // Predictions stop at max_prediction (0.5 s): a person does not walk on for ever.
  EXPECT_LT((f.predictPosition(f.time() + fromSeconds(3.0)) -
             f.predictPosition(f.time() + fromSeconds(0.5)))
                .norm(),
            1e-12);
}

TEST(EyeFilter, UncertaintyGrowsWithTheProcessNoiseWhileUnseen) {
  EyeFilterOptions o;
  o.acceleration_psd = 2.0;
  EyeFilter f(o);
  f.reset(0, Eigen::Vector3d::Zero(), 1e-6 * Eigen::Matrix3d::Identity());
  const double p0 = f.positionCovariance()(0, 0);
  f.predict(fromSeconds(0.5));
  // P_pos(dt) = P_pos + dt² P_vel + q dt³ / 3 (P_vel = initial_velocity_sigma², no cross term).
  const double dt = 0.5;
  EXPECT_NEAR(f.positionCovariance()(0, 0), p0 + dt * dt * 1.0 + 2.0 * dt * dt * dt / 3.0, 1e-12);
}

// ------------------------------------------------------------------ face detector

TEST(FaceDetector, LoadsDebiansCascadeAndFindsNoFaceInFacelessImages) {
  ASSERT_TRUE(std::filesystem::exists(kDefaultFaceCascade))
      << "opencv-data is a listed dependency (packaging/debian-packages.txt)";
  const FaceDetector faces;
  EXPECT_EQ(faces.file(), kDefaultFaceCascade);
  const cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(128));
  EXPECT_TRUE(faces.detect(grey, cv::Rect(0, 0, 640, 480)).empty());
  cv::Mat noise(480, 640, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
  EXPECT_TRUE(faces.detect(noise, cv::Rect(100, 100, 200, 200), 40).empty());
  EXPECT_TRUE(faces.detect(noise, cv::Rect(700, 500, 50, 50)).empty()) << "roi outside the image";
}

TEST(FaceDetector, AMissingOrBrokenCascadeNamesTheFile) {
  const std::string missing = "/nonexistent/haarcascade_frontalface_default.xml";
  try {
    FaceDetector f(missing);
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_EQ(e.file(), missing);
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("opencv-data"), std::string::npos);
  }
  const std::string broken =
      (std::filesystem::temp_directory_path() / "air_test_not_a_cascade.xml").string();
  std::ofstream(broken) << "<?xml version=\"1.0\"?><opencv_storage></opencv_storage>\n";
  EXPECT_THROW(FaceDetector f(broken), FileError);
  std::filesystem::remove(broken);
  // The tracker reports the same when face detection is on.
  SyntheticRear s;
  HeadTrackerOptions o;
  o.face.enabled = true;
  o.face.cascade_file = missing;
  EXPECT_NE(messageOf([&] {
              HeadTracker t(rearIntrinsics(s), s.world_from_rear, s.up, o);
            }).find(missing),
            std::string::npos);
}

// ------------------------------------------------------------------ tracker inputs and options

TEST(HeadTracker, InvalidOptionsNameTheirField) {
  SyntheticRear s;
  const auto reason = [&](const std::function<void(HeadTrackerOptions&)>& change) {
    HeadTrackerOptions o;
    change(o);
    return messageOf([&] { HeadTracker t(rearIntrinsics(s), s.world_from_rear, s.up, o); });
  };
  EXPECT_NE(
      reason([](auto& o) { o.filter.acceleration_psd = 0.0; }).find("filter.acceleration_psd"),
      std::string::npos);
  EXPECT_NE(reason([](auto& o) { o.head.min_radius = 0.2; }).find("head.min_radius"),
            std::string::npos);
  EXPECT_NE(reason([](auto& o) { o.tracks.confirm_hits = 0; }).find("tracks.confirm_hits"),
            std::string::npos);
  EXPECT_NE(reason([](auto& o) { o.viewer.fade_out_time = 0.0; }).find("viewer.fade_out_time"),
            std::string::npos);
  EXPECT_NE(reason([](auto& o) { o.segmentation.min_pixels = 0; }).find("segmentation.min_pixels"),
            std::string::npos);
  EXPECT_NE(reason([](auto& o) { o.face.weight = 2.0; }).find("face.weight"), std::string::npos);
  EXPECT_NE(reason([](auto& o) { o.max_people = 0; }).find("max_people"), std::string::npos);
  // A rig without a rear depth camera, or with a bad world_up.
  RgbdIntrinsics none;
  EXPECT_NE(messageOf([&] { HeadTracker t(none, s.world_from_rear, s.up); }).find("rear.depth"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              HeadTracker t(rearIntrinsics(s), s.world_from_rear, Eigen::Vector3d(0, -2, 0));
            }).find("world_up"),
            std::string::npos);
}

TEST(HeadTracker, BadFramesAndIdsAreNamed) {
  SyntheticRear s;
  HeadTracker tracker(rearIntrinsics(s), s.world_from_rear, s.up);
  RgbdFrame f = frameAt(cv::Mat(), 0.0, 0);
  EXPECT_NE(messageOf([&] { tracker.process(f); }).find("rear depth frame: the frame has no depth"),
            std::string::npos);
  f.depth = cv::Mat(480, 640, CV_16UC1, cv::Scalar(0));
  EXPECT_NE(messageOf([&] { tracker.process(f); }).find("CV_32FC1"), std::string::npos);
  f.depth = cv::Mat(240, 320, CV_32FC1, cv::Scalar(0));
  EXPECT_NE(messageOf([&] { tracker.process(f); }).find("320x240, the rear depth camera 640x480"),
            std::string::npos);
  tracker.process(frameAt(cv::Mat(480, 640, CV_32FC1, cv::Scalar(3.0f)), 1.0, 5));
  EXPECT_NE(messageOf([&] {
              tracker.process(frameAt(cv::Mat(480, 640, CV_32FC1, cv::Scalar(3.0f)), 0.5, 6));
            }).find("before the previous frame"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              tracker.setPrimary(42);
            }).find("no confirmed head track with id 42 (confirmed tracks: none)"),
            std::string::npos);
}

// Each track learns its person's head shape from the frames' own fits and, from
// shape_min_frames on, fits the head with it as the prior. A head smaller and narrower than the
// mean (0.092 m, 0.76), walking from 1.5 to 3 m in 1.5 s with a 9 x 9 correlated field.
TEST(HeadTracker, LearnsEachPersonsHeadShape) {
  const auto walk = [](bool learn) {
    SyntheticRear s;
    s.correlation_px = 9;
    HeadTrackerOptions options;
    options.background.learning_frames = 5;
    options.head = eyeOnTheAxis();
    options.tracks.learn_head_shape = learn;
    HeadTracker tracker(rearIntrinsics(s), s.world_from_rear, s.up, options);
    for (int i = 0; i < 5; ++i) tracker.learnBackground(frameAt(s.render(300 + i), 0.0, 0));
    SynthPerson p{Eigen::Vector3d(0.1, 1.1, -1.55)};
    p.head_radius = 0.092;
    p.head_breadth_ratio = 0.76;
    int shaped = 0, measured = 0;
    HeadTrack last;
    for (int k = 0; k < 45; ++k) {
      const double t = k / 30.0;
      p.floor.z() = -1.55 - t;
      s.people = {p};
      const auto& res = tracker.process(frameAt(s.render(k), t, static_cast<std::uint64_t>(k)));
      for (const HeadMeasurement& m : res.measurements) {
        ++measured;
        if (m.shape_prior) ++shaped;
      }
      if (!res.tracks.empty()) last = res.tracks.front();
    }
    return std::make_tuple(shaped, measured, last);
  };
  const auto [shaped, measured, track] = walk(true);
  std::printf(
      "[ figures  ] learned head: radius %.1f mm (truth 92.0), breadth %.3f (0.760) from "
      "%d frames\n",
      track.head_radius * 1e3, track.head_breadth_ratio, track.shape_frames);
  EXPECT_GE(measured, 40);                      // a head in nearly every frame ...
  EXPECT_GE(track.shape_frames, measured - 3);  // ... and nearly every frame's size learned
  // Every measurement after the first shape_min_frames (5) is fitted with the shape.
  EXPECT_GE(shaped, measured - 5);
  EXPECT_NEAR(track.head_radius, 0.092, 0.004);
  EXPECT_NEAR(track.head_breadth_ratio, 0.76, 0.04);
  const auto [shaped_off, measured_off, track_off] = walk(false);
  EXPECT_EQ(shaped_off, 0);
  EXPECT_GE(measured_off, 40);
  EXPECT_NEAR(track_off.head_radius, 0.092, 0.004);  // still learned and reported
  HeadTrackerOptions bad;
  bad.tracks.shape_memory_frames = 2;
  EXPECT_NE(bad.invalidReason().find("tracks.shape_memory_frames"), std::string::npos);
}

TEST(HeadTracker, TracksASyntheticWalkerAndFadesWhenTheyVanish) {
  // The whole stage on exact geometry with Kinect 360 noise: a person walking at 1 m/s from
  // 1.5 m to 2.5 m, then gone.
  SyntheticRear s;
  HeadTrackerOptions options;
  options.background.learning_frames = 5;
  options.head = eyeOnTheAxis();
  HeadTracker tracker(rearIntrinsics(s), s.world_from_rear, s.up, options);
  for (int i = 0; i < 5; ++i) tracker.learnBackground(frameAt(s.render(500 + i), 0.0, 0));
  std::vector<double> errors;
  int k = 0;
  for (; k < 30; ++k) {
    const double t = k / 30.0;
    s.people = {SynthPerson{Eigen::Vector3d(0.1, 1.1, -1.55 - t)}};
    const auto& res = tracker.process(frameAt(s.render(k), t, static_cast<std::uint64_t>(k)));
    if (k >= 10) {
      ASSERT_EQ(res.primary_id, 1);
      errors.push_back((res.tracks.front().eye - s.people.front().eye(s.up)).norm());
      EXPECT_TRUE(res.viewer.live);
    }
  }
  double sq = 0.0;
  for (double e : errors) sq += e * e;
  EXPECT_LT(std::sqrt(sq / errors.size()), 0.01);  // the 1 cm
  // Gone: after a few coasting frames the eye is held exactly where it was last good, and the
  // content fades out within fade_out_time.
  s.people.clear();
  Eigen::Vector3d last_live_eye = tracker.last().viewer.eye;
  double lost_at = -1.0;
  for (; k < 75; ++k) {
    const double t = k / 30.0;
    const auto& res = tracker.process(frameAt(s.render(k), t, static_cast<std::uint64_t>(k)));
    if (res.viewer.live) {
      last_live_eye = res.viewer.eye;
    } else {
      if (lost_at < 0.0) lost_at = t;
      EXPECT_LT((res.viewer.eye - last_live_eye).norm(), 1e-12);
      // Linear fade from where it was (1) over 1 s, evaluated at display time (+50 ms).
      EXPECT_NEAR(res.viewer.fade, std::max(0.0, 1.0 - (t + 0.05 - lost_at)), 1e-6);
    }
  }
  EXPECT_GT(lost_at, 1.0);
  EXPECT_LT(lost_at, 1.0 + 0.15);  // three missed frames drop the confidence below 0.5
  const ViewerState v = tracker.last().viewer;
  EXPECT_FALSE(v.live);
  EXPECT_TRUE(v.valid);
  EXPECT_EQ(v.primary_id, -1);
  EXPECT_DOUBLE_EQ(v.fade, 0.0);
}

}  // namespace
}  // namespace air::tracking
