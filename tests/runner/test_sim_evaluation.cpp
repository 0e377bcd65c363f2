// The paper's evaluation (`air eval`) as a library, with the scene's true rig: the figures
// per scene and method, and the fairness of the shipped evaluation scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "runner/eval_report.hpp"
#include "runner/sim_evaluation.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"

namespace air::sim {
namespace {

class SimEvaluation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0); }
};

// Every scene from every eye (behind the projector, 0.6 m to the side, seated), with correction
// on filled depth and without: the must-show on the true rig (the calibrated rig's rows
// are checked through the CLI, after `air calibrate all`).
TEST_F(SimEvaluation, FilledCorrectionMeetsTheTargetsAndNoCorrectionIsFarWorse) {
  EvalOptions o;
  o.methods = {EvalMethod::None, EvalMethod::Raw, EvalMethod::Filled};
  const std::vector<EvalRecord> records = runEvaluation(o);
  ASSERT_EQ(records.size(), 6u * 3u * 3u);
  // by[scene][eye][method]
  std::map<std::string, std::map<std::string, std::map<EvalMethod, const EvalRecord*>>> all;
  for (const EvalRecord& r : records) {
    EXPECT_EQ(r.rig, "true");
    EXPECT_EQ(r.observer_view.cols, 1920);
    EXPECT_EQ(r.observer_view.rows, 1080);
    all[r.scene][r.eye][r.method] = &r;
  }
  ASSERT_EQ(all.size(), 6u);
  for (const auto& [scene, eyes] : all) {
    ASSERT_EQ(eyes.size(), 3u) << scene;
    for (const auto& [eye, m] : eyes) {
      SCOPED_TRACE(scene + ", " + eye + " eye");
      const EvalRecord& filled = *m.at(EvalMethod::Filled);
      // Each eye has its own base: the same screen's corners seen from elsewhere.
      if (eye != "behind") {
        const std::vector<cv::Point2f>& behind = eyes.at("behind").at(EvalMethod::Filled)->base;
        EXPECT_GT(cv::norm(filled.base.front() - behind.front()), 5.0);
      }
      // A fair scene from the paper's eye: the projector can light (nearly) every corner where
      // the eye sees it. Beside an obstacle's silhouette there is always a strip the eye sees
      // and the projector cannot light, and the projection is smaller on what is nearer; the
      // scenes keep both off the corners from behind the projector, all but four at most. From
      // the side more lie in shadow (up to 8 of 54 on the tilted box): reported apart.
      if (eye == "behind") {
        EXPECT_GE(filled.reachableCount(), 50);
      }
      EXPECT_EQ(filled.dislocation.corners_lit, filled.reachableCount());
      ASSERT_FALSE(filled.dislocation.failed)
          << filled.dislocation.corners_found << " of " << filled.dislocation.corners_lit
          << " lit corners found";
      EXPECT_GE(filled.dislocation.coverage, 0.95);
      EXPECT_LE(filled.dislocation.mean_px, scene == "eval_flat_wall" ? 0.5 : 1.0);
      if (scene == "eval_flat_wall") continue;
      // No correction: at least 10x worse, or the board is broken beyond finding (failed).
      const Dislocation& none = m.at(EvalMethod::None)->dislocation;
      if (!none.failed) {
        EXPECT_GE(none.mean_px, 10.0 * filled.dislocation.mean_px);
      }
    }
  }
  // From here on the paper's eye, behind the projector.
  std::map<std::string, std::map<EvalMethod, const EvalRecord*>> by;
  for (const auto& [scene, eyes] : all) by[scene] = eyes.at("behind");
  // The paper's finding: on raw depth the tilted rigid box and the curved obstacle are the worst.
  // Both have slopes almost parallel to the depth camera (the box's turned face, the pillar's two
  // flanks), where a Kinect v2 returns nothing; raw depth loses them, so there the correction
  // breaks the board. The corners lost (of those any correction could draw) rank the scenes, the
  // mean dislocation breaks ties.
  auto badness = [&](const std::string& scene) {
    const EvalRecord& r = *by.at(scene).at(EvalMethod::Raw);
    const double lost =
        1.0 - static_cast<double>(r.dislocation.corners_found) / std::max(1, r.reachableCount());
    return lost + 1e-3 * r.dislocation.mean_px;
  };
  for (const char* worst : {"eval_tilted_box", "eval_curved"}) {
    for (const char* other : {"eval_flat_wall", "eval_complex_1", "eval_complex_2", "eval_sheet"})
      EXPECT_GT(badness(worst), badness(other)) << worst << " against " << other;
    // Lost to the holes, not a little worse: raw depth breaks the board (fewer than 90% found)
    // where hole filling restores it (checked above).
    EXPECT_TRUE(by.at(worst).at(EvalMethod::Raw)->dislocation.failed) << worst;
  }
}

// A thin pole between the projector and the wall: the wall right behind it, as the projector
// sees it, is in its shadow; the eye, standing to the side, sees that strip of wall past the pole.
// A corner there is unreachable; one beside it, and one outside the projector's image, are told
// apart correctly.
TEST_F(SimEvaluation, ACornerInTheProjectorsShadowIsUnreachable) {
  SceneDescription scene = loadScene("eval_flat_wall");
  Shape pole;
  pole.kind = Shape::Kind::Box;
  pole.name = "pole";
  pole.size = Eigen::Vector3d(0.02, 2.0, 0.02);
  pole.world_from_object.translation() = Eigen::Vector3d(0.0, -0.3, 1.5);
  pole.material = scene.shapes.front().material;
  scene.shapes.push_back(pole);
  VirtualRig rig(scene, 1);
  // An eye well to the side of the projector (the evaluation's own eye is nearly behind it).
  const Eigen::Isometry3d world_from_eye =
      lookAt(Eigen::Vector3d(0.35, -0.25, -1.4), Eigen::Vector3d(0.0, -0.1, 2.0));
  const PinholeCamera eye = PinholeCamera::fromFov(1920, 1080, 60.0);
  const Eigen::Isometry3d eye_from_world = world_from_eye.inverse();
  // Where the wall is (its plane, from the scene), and the projector at the platform's pose.
  const Eigen::Isometry3d world_from_projector =
      rig.trueWorldFromFront() * rig.truth().front_from_projector;
  const Eigen::Vector3d c = world_from_projector.translation();
  const double wall_z = scene.shapes.front().world_from_object.translation().z();
  auto onWall = [&](const Eigen::Vector3d& through) {  // the wall point behind `through`
    const Eigen::Vector3d d = through - c;
    return Eigen::Vector3d(c + d * ((wall_z - c.z()) / d.z()));
  };
  auto pixel = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector2d px = eye.project(eye_from_world * w);
    return cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y()));
  };
  const Eigen::Vector3d shadowed = onWall(Eigen::Vector3d(0.0, -0.1, 1.5));  // behind the pole
  const Eigen::Vector3d lit = onWall(Eigen::Vector3d(0.1, -0.1, 1.5));
  // On the wall (4 m wide) but beside the projector's image (1.3 m wide there).
  const Eigen::Vector3d outside(1.5, -0.1, wall_z);
  const std::vector<bool> r = reachableCorners(rig, world_from_eye, eye,
                                               {pixel(shadowed), pixel(lit), pixel(outside)}, 0.0);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_FALSE(r[0]);
  EXPECT_TRUE(r[1]);
  EXPECT_FALSE(r[2]);
  // The detector looks around a corner: a ring that reaches into the shadow makes the lit corner
  // unreachable too (the strip is ~3 cm wide, the lit point 13 cm from its centre: a ring of 5 cm
  // stays clear of it, one of 16 cm reaches in; the pixel scale is the mean over the oblique wall).
  const double px_per_m =
      std::abs(static_cast<double>((pixel(lit) - pixel(shadowed)).x) / (lit - shadowed).x());
  EXPECT_TRUE(reachableCorners(rig, world_from_eye, eye, {pixel(lit)}, 0.05 * px_per_m)[0]);
  EXPECT_FALSE(reachableCorners(rig, world_from_eye, eye, {pixel(lit)}, 0.16 * px_per_m)[0]);
}

// The report gives the figure over the lit corners: mean (p95, max; coverage) for a result,
// "failed (found/lit lit)" for a coverage under 95 %, whose mean is not shown, and the corners in
// shadow apart with their share of the board; the CSV has every field.
TEST(EvalReport, ShowsTheFigureOverTheLitCornersAndTheShadowApart) {
  EvalRecord ok;
  ok.rig = "true";
  ok.method = EvalMethod::Filled;
  ok.scene = "eval_flat_wall";
  ok.dislocation.mean_px = 0.291;
  ok.dislocation.p95_px = 0.512;
  ok.dislocation.max_px = 0.574;
  ok.dislocation.corners_total = ok.dislocation.corners_lit = ok.dislocation.corners_found = 54;
  ok.dislocation.coverage = 1.0;
  ok.dislocation.failed = false;
  EvalRecord lost = ok;
  lost.scene = "eval_curved";
  lost.dislocation.mean_px = 0.296;
  lost.dislocation.corners_lit = 48;
  lost.dislocation.corners_found = 42;
  lost.dislocation.coverage = 42.0 / 48.0;
  lost.dislocation.corners_shadow = 6;
  lost.dislocation.failed = true;
  const std::string md = evalMarkdown({ok, lost});
  EXPECT_NE(md.find("| eval_flat_wall | 0.29 (0.51, 0.57; 100%) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| eval_curved | failed (42/48 lit) |"), std::string::npos) << md;
  EXPECT_EQ(md.find("0.30"), std::string::npos) << "a failed scene's mean is no result";
  EXPECT_NE(md.find("- eval_curved: 6 of 54 (11% of the board)"), std::string::npos) << md;
  const std::string csv = evalCsv({ok, lost});
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "rig,method,scene,eye,mean_px,p95_px,max_px,corners_found,corners_lit,coverage,"
            "corners_shadow,shadow_found,corners_total,failed,eye_error_m");
  EXPECT_NE(csv.find("true,filled,eval_curved,behind,0.2960,0.5120,0.5740,42,48,0.8750,6,0,54,1,"),
            std::string::npos)
      << csv;
}

// Over seeds: median and worst of the means, the worst p95 and max, the lowest coverage; a row
// where one seed failed says so instead of a figure.
TEST(EvalReport, SummarisesSeedsWithMedianAndWorstAndNamesTheFailures) {
  const auto record = [](const char* scene, double mean, double p95, double coverage) {
    EvalRecord r;
    r.rig = "calibrated";
    r.method = EvalMethod::Filled;
    r.scene = scene;
    r.dislocation.mean_px = mean;
    r.dislocation.p95_px = p95;
    r.dislocation.max_px = p95 + 0.1;
    r.dislocation.coverage = coverage;
    r.dislocation.failed = coverage < 0.95;
    return r;
  };
  std::vector<SeedRun> runs(3);
  const double means[] = {0.30, 0.20, 0.50};
  for (std::size_t k = 0; k < 3; ++k) {
    runs[k].seed = k + 1;
    runs[k].records = {record("eval_flat_wall", means[k], 2.0 * means[k], 1.0),
                       record("eval_curved", 0.4, 0.9, k == 1 ? 0.875 : 0.98)};
  }
  const std::string md = evalSeedsMarkdown(runs);
  EXPECT_NE(md.find("over seeds 1, 2, 3"), std::string::npos) << md;
  EXPECT_NE(md.find("| eval_flat_wall | calibrated | filled | 0.30 / 0.50 | 1.00 | 1.10 | 100% |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| eval_curved | calibrated | filled | failed on 1 of 3 | - | - | 88% |"),
            std::string::npos)
      << md;
  const std::string csv = evalSeedsCsv(runs);
  EXPECT_NE(csv.find("eval_flat_wall,calibrated,filled,3,0,0.3000,0.5000,1.0000,1.1000,1.0000"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("eval_curved,calibrated,filled,3,1,"), std::string::npos) << csv;
}

TEST_F(SimEvaluation, BadOptionsAreRefused) {
  EvalOptions o;
  o.methods.clear();
  EXPECT_THROW(runEvaluation(o), InvalidInput);
  EXPECT_THROW(evalMethodFromString("sideways"), InvalidInput);
  EvalOptions s;
  s.scenes = {"no_such_scene"};
  s.methods = {EvalMethod::Filled};
  try {
    runEvaluation(s);
    FAIL() << "an unknown scene accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_scene"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace air::sim
