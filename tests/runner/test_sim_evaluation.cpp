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

// The figure's definition on the virtual rig (issue 15: tests pin the figure, not the scene
// outcomes, which eval.md reports): from every eye (behind the projector, 0.6 m right and left,
// seated), each eye has its own base, the lit corners are the ray-cast reachable ones, a failed
// row is one under 95% coverage; and on the flat wall, the figure's floor where nothing but
// calibration and depth noise acts, the filled correction is within 0.5 px from every eye and
// `none` more than 10x worse. A synthetic obstacle scene and a real-geometry one run too, for
// the definition's sake, whatever their figures.
TEST_F(SimEvaluation, EveryEyeHasItsOwnBaseAndTheFlatWallMeetsItsFloor) {
  EvalOptions o;
  o.scenes = {"eval_flat_wall", "eval_tilted_box", "eval_real_boxes"};
  o.methods = {EvalMethod::None, EvalMethod::Raw, EvalMethod::Filled};
  const std::vector<EvalRecord> records = runEvaluation(o);
  ASSERT_EQ(records.size(), 3u * 4u * 3u);
  // all[scene][eye][method]
  std::map<std::string, std::map<std::string, std::map<EvalMethod, const EvalRecord*>>> all;
  for (const EvalRecord& r : records) {
    EXPECT_EQ(r.rig, "true");
    EXPECT_EQ(r.observer_view.cols, 1920);
    EXPECT_EQ(r.observer_view.rows, 1080);
    all[r.scene][r.eye][r.method] = &r;
  }
  ASSERT_EQ(all.size(), 3u);
  for (const auto& [scene, eyes] : all) {
    ASSERT_EQ(eyes.size(), 4u) << scene;
    for (const auto& [eye, m] : eyes) {
      SCOPED_TRACE(scene + ", " + eye + " eye");
      for (const auto& [method, r] : m) {
        const Dislocation& d = r->dislocation;
        EXPECT_EQ(d.corners_total, 54);
        EXPECT_EQ(d.corners_lit, r->reachableCount());
        EXPECT_EQ(d.corners_lit + d.corners_shadow, d.corners_total);
        EXPECT_LE(d.corners_found, d.corners_lit);
        EXPECT_EQ(d.failed, d.coverage < 0.95);
        // Every eye sees the same base board on the same surfaces: the base is the method's
        // own only through the eye.
        EXPECT_EQ(r->base, m.at(EvalMethod::Filled)->base);
      }
      if (eye != "behind") {  // the same screen seen from elsewhere (the eye aims at the board)
        const std::vector<cv::Point2f>& behind = eyes.at("behind").at(EvalMethod::Filled)->base;
        const std::vector<cv::Point2f>& own = m.at(EvalMethod::Filled)->base;
        double most = 0.0;
        for (std::size_t i = 0; i < own.size(); ++i)
          most = std::max(most, cv::norm(own[i] - behind[i]));
        EXPECT_GT(most, 5.0);
      }
      if (scene != "eval_flat_wall") continue;
      const Dislocation& filled = m.at(EvalMethod::Filled)->dislocation;
      EXPECT_EQ(filled.corners_lit, 54);
      ASSERT_FALSE(filled.failed) << filled.corners_found << " of 54 found";
      EXPECT_LE(filled.mean_px, 0.5);
      const Dislocation& none = m.at(EvalMethod::None)->dislocation;
      EXPECT_TRUE(none.failed || none.mean_px >= 10.0 * filled.mean_px) << none.mean_px;
    }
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

// A shadow band thinner than the detector's window, between the corner and the edge of the
// window (a ledge's shadow on the real-geometry scenes): every point the detector reads is cast,
// not a ring of them, so the band makes the corner unreachable; without the rod it is lit.
TEST_F(SimEvaluation, AThinShadowBandInsideTheDetectorsWindowIsFound) {
  SceneDescription scene = loadScene("eval_flat_wall");
  const Eigen::Isometry3d world_from_eye =
      lookAt(Eigen::Vector3d(0.35, -0.25, -1.4), Eigen::Vector3d(0.0, -0.1, 2.0));
  const PinholeCamera eye = PinholeCamera::fromFov(1920, 1080, 60.0);
  const double wall_z = scene.shapes.front().world_from_object.translation().z();
  // A horizontal rod 5 mm thick, 5 cm in front of the wall: its shadow a band ~5 mm tall.
  Shape rod;
  rod.kind = Shape::Kind::Box;
  rod.name = "rod";
  rod.size = Eigen::Vector3d(0.6, 0.005, 0.005);
  rod.world_from_object.translation() = Eigen::Vector3d(0.0, -0.1, wall_z - 0.05);
  rod.material = scene.shapes.front().material;
  VirtualRig bare(scene, 1);
  scene.shapes.push_back(rod);
  VirtualRig rig(scene, 1);
  const Eigen::Isometry3d world_from_projector =
      rig.trueWorldFromFront() * rig.truth().front_from_projector;
  const Eigen::Vector3d c = world_from_projector.translation();
  const auto onWall = [&](const Eigen::Vector3d& through) {
    const Eigen::Vector3d d = through - c;
    return Eigen::Vector3d(c + d * ((wall_z - c.z()) / d.z()));
  };
  const Eigen::Isometry3d eye_from_world = world_from_eye.inverse();
  const auto pixel = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector2d px = eye.project(eye_from_world * w);
    return cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y()));
  };
  const Eigen::Vector3d band = onWall(rod.world_from_object.translation());
  const Eigen::Vector3d corner = band - Eigen::Vector3d(0.0, 0.03, 0.0);  // 3 cm above it
  const double below_px = static_cast<double>(pixel(band).y - pixel(corner).y);
  ASSERT_GT(below_px, 5.0);
  // The band lies at 0.6 of the window's half-side below the corner: between a ring of eight
  // points (at 0.71 and 1.0 of it below) and the centre.
  const double half_side = below_px / 0.6;
  EXPECT_TRUE(reachableCorners(bare, world_from_eye, eye, {pixel(corner)}, half_side)[0]);
  EXPECT_TRUE(reachableCorners(rig, world_from_eye, eye, {pixel(corner)}, 0.4 * half_side)[0]);
  EXPECT_FALSE(reachableCorners(rig, world_from_eye, eye, {pixel(corner)}, half_side)[0]);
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

// The targets and the ranking are reported in eval.md, not asserted on scenes: the rows that
// miss a target are named with the reason, and the raw rows are ranked by the lit corners lost.
TEST(EvalReport, NamesTheRowsThatMissATargetAndRanksRawDepth) {
  const auto record = [](const std::string& scene, EvalMethod method, double mean, double p95,
                         int found, int lit) {
    EvalRecord r;
    r.rig = "true";
    r.method = method;
    r.scene = scene;
    r.dislocation.mean_px = mean;
    r.dislocation.p95_px = p95;
    r.dislocation.max_px = p95 + 0.1;
    r.dislocation.corners_total = 54;
    r.dislocation.corners_lit = lit;
    r.dislocation.corners_found = found;
    r.dislocation.coverage = static_cast<double>(found) / lit;
    r.dislocation.failed = r.dislocation.coverage < 0.95;
    return r;
  };
  const std::vector<EvalRecord> rows = {
      record("eval_flat_wall", EvalMethod::Filled, 0.3, 0.5, 54, 54),
      record("eval_flat_wall", EvalMethod::None, 20.0, 30.0, 54, 54),
      record("eval_flat_wall", EvalMethod::Raw, 0.3, 0.5, 54, 54),
      record("eval_curved", EvalMethod::Filled, 0.6, 2.5, 54, 54),      // p95 over 2 px
      record("eval_curved", EvalMethod::None, 4.0, 6.0, 54, 54),        // only 6.7x worse
      record("eval_curved", EvalMethod::Raw, 0.9, 3.0, 40, 54),         // 26% lost
      record("eval_tilted_box", EvalMethod::Filled, 0.4, 0.9, 50, 54),  // coverage 93%
      record("eval_tilted_box", EvalMethod::Raw, 0.5, 1.0, 52, 54),     // 4% lost
  };
  const std::string md = evalMarkdown(rows);
  EXPECT_NE(md.find("Met by 1 of 3 rows; missed by:"), std::string::npos) << md;
  EXPECT_NE(md.find("- true filled, eval_curved: p95 2.50, none only 6.7x worse"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- true filled, eval_tilted_box: coverage 92.5% (50/54)"), std::string::npos)
      << md;
  EXPECT_NE(md.find("- true, behind eye: eval_curved (26% lost), eval_tilted_box (4% lost, 0.50 "
                    "px), eval_flat_wall (0% lost, 0.30 px)"),
            std::string::npos)
      << md;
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
