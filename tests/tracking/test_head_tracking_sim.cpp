// Head tracking on the virtual rig (design.md §6): the rear Kinect's frames of the tracking_*
// scenes through HeadTracker, against the scene's truth (sim::personEyePosition at each frame's
// timestamp). What issue 4 asks to show: eye RMS <= 1 cm walking at 0.5-1.5 m/s 1-3 m from the
// rear camera; at display time (+50 ms) <= 1.5 cm with prediction and larger without; two people
// with a stable primary; leaving and coming back; the face detector harmless without faces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>

#include "geometry/errors.hpp"

#include "tracking_sim.hpp"

namespace air::tracking {
namespace {

using test::FrameRecord;

double horizontalRange(const sim::SceneDescription& s, const Eigen::Vector3d& p) {
  Eigen::Vector3d d = p - s.truth.world_from_rear.translation();
  d -= d.dot(s.truth.world_up) * s.truth.world_up;
  return d.norm();
}

// ------------------------------------------------------------------ walking 1-3 m

struct Walk {
  const char* scene;
  double speed;  // m/s, as in the scene file
};
// Printed by name: ctest registers each case by its printed parameter, which must not be the
// struct's bytes (a pointer that changes with every build).
void PrintTo(const Walk& walk, std::ostream* os) {
  *os << walk.scene;
}

class WalkAccuracy : public ::testing::TestWithParam<Walk> {};

// The primary's filtered eye against the walker's true eye with the tracker's defaults, per frame
// from 0.1 s (a track is confirmed on its third frame) until the walk's first turn (`leg` s).
std::vector<double> defaultEyeErrors(const test::RearFrames& rear, double leg) {
  std::vector<double> errors;
  for (const FrameRecord& r : test::track(rear, HeadTrackerOptions())) {
    if (r.t < 0.1 || r.t + HeadTrackerOptions().viewer.display_latency > leg || !r.has_primary)
      continue;
    double d = 0.0;
    test::nearestPerson(r, r.primary_eye, &d);
    errors.push_back(d);
  }
  return errors;
}

TEST_P(WalkAccuracy, EyeWithinOneCentimetreAndPredictionBeatsLag) {
  const Walk walk = GetParam();
  // One leg of the walk, 1.0 m to 3.0 m away (2.09 m of path), then it turns back.
  const double leg = std::hypot(0.6, 2.0) / walk.speed;
  const int frames = static_cast<int>(std::ceil(leg * 30.0)) + 1;
  const test::RearFrames& rear = test::cachedRear(walk.scene, frames);
  ASSERT_DOUBLE_EQ(rear.scene.people.at(0).speed, walk.speed);
  // The walker's eyes are their own (eye height and offset in front of the head's axis), not
  // the tracker's defaults (the adult means). The truthful-rig issue's figure is the tracked eye
  // within 1.5 cm RMS with the defaults; the filter's own figures (1 cm, prediction) are taken
  // with the per-user correction the console's eye sliders make.
  {
    const std::vector<double> errors = defaultEyeErrors(rear, leg);
    ASSERT_GT(errors.size(), 10u);
    std::printf("[ figures  ] %s with the tracker's default eye: RMS %.1f mm\n", walk.scene,
                test::rms(errors) * 1e3);
    EXPECT_LE(test::rms(errors), 0.015);
  }
  HeadTrackerOptions options;  // defaults: 50 ms display latency, prediction on
  options.head.eye_below_top = rear.scene.people.at(0).eye_below_top;  // the per-user correction
  options.head.eye_forward = rear.scene.people.at(0).eye_forward;
  const std::vector<FrameRecord> rec = test::track(rear, options);

  std::vector<double> measured, filtered, predicted, unpredicted, areas;
  double nearest = 1e9, farthest = 0.0;
  int evaluated = 0;
  for (const FrameRecord& r : rec) {
    // The eye from 0.1 s (a track is confirmed on its third frame), the display-time figures
    // from 0.3 s (the filter's velocity has settled), up to the turn at 3 m: a constant-velocity
    // prediction across the turn is wrong by design.
    if (r.t < 0.1 || r.t + options.viewer.display_latency > leg) continue;
    ++evaluated;
    SCOPED_TRACE("t " + std::to_string(r.t));
    ASSERT_TRUE(r.has_primary);
    ASSERT_TRUE(r.viewer.live);
    double d = 0.0;
    ASSERT_EQ(test::nearestPerson(r, r.primary_eye, &d), 0);
    if (const HeadMeasurement* m = test::measurementOf(r, 0)) {
      measured.push_back((m->eye - r.truth[0]).norm());
      areas.push_back(m->noise_correlation_area);
    }
    filtered.push_back(d);
    if (r.t >= 0.3) {
      predicted.push_back((r.viewer.eye - r.truth_display[0]).norm());
      unpredicted.push_back((r.primary_eye - r.truth_display[0]).norm());
    }
    // How far the walker is: their head's axis, not their eyes (8-10 cm nearer the camera).
    Eigen::Vector3d towards = rear.scene.truth.world_from_rear.translation() - r.truth[0];
    towards -= towards.dot(rear.scene.truth.world_up) * rear.scene.truth.world_up;
    const double range = horizontalRange(rear.scene, r.truth[0]) +
                         (towards.norm() > 0.0 ? rear.scene.people.at(0).eye_forward : 0.0);
    nearest = std::min(nearest, range);
    farthest = std::max(farthest, range);
  }
  std::sort(areas.begin(), areas.end());
  std::printf("[ figures  ] %s: residuals correlated over %.1f px (median; 1 = white)\n",
              walk.scene, areas.empty() ? 0.0 : areas[areas.size() / 2]);
  const double rms_measured = test::rms(measured);
  const double rms_filtered = test::rms(filtered);
  const double rms_predicted = test::rms(predicted);
  const double rms_unpredicted = test::rms(unpredicted);
  std::printf(
      "[ figures  ] %s (%.1f m/s, %.2f-%.2f m, %d frames): eye RMS measured %.1f mm, filtered "
      "%.1f mm; at display time (+%.0f ms) with prediction %.1f mm, without %.1f mm\n",
      walk.scene, walk.speed, nearest, farthest, evaluated, rms_measured * 1e3, rms_filtered * 1e3,
      options.viewer.display_latency * 1e3, rms_predicted * 1e3, rms_unpredicted * 1e3);
  RecordProperty("eye_rms_mm", std::to_string(rms_filtered * 1e3));
  RecordProperty("display_rms_predicted_mm", std::to_string(rms_predicted * 1e3));
  RecordProperty("display_rms_unpredicted_mm", std::to_string(rms_unpredicted * 1e3));

  // The walk covered 1-3 m (it starts 1.03 m away; evaluated from 0.1 s on).
  EXPECT_LT(nearest, 1.05 + 0.15 * walk.speed);
  EXPECT_GT(farthest, 2.9);
  // A head measurement in nearly every frame (a dropout now and then is the filter's job).
  EXPECT_GE(measured.size(), static_cast<std::size_t>(0.95 * evaluated));
  // The figures.
  EXPECT_LE(rms_filtered, 0.010);
  EXPECT_LE(rms_predicted, 0.015);
  // Without prediction the eye lags by speed x latency (2.5-7.5 cm); prediction removes it.
  EXPECT_GT(rms_unpredicted, 0.8 * walk.speed * options.viewer.display_latency);
  EXPECT_GT(rms_unpredicted, 2.0 * rms_predicted);
}

INSTANTIATE_TEST_SUITE_P(Speeds, WalkAccuracy,
                         ::testing::Values(Walk{"tracking_walk_slow", 0.5},
                                           Walk{"tracking_walk", 1.0},
                                           Walk{"tracking_walk_fast", 1.5}),
                         [](const ::testing::TestParamInfo<Walk>& walk) {
                           return std::string(walk.param.scene).substr(9);  // after "tracking_"
                         });

// The Kinect 360's spatially correlated noise and edge fattening (on in every shipped scene) are
// what the tracker's learned head shape and silhouette margin are for: the fast walk with the
// per-user correction, the eye at display time, with the defaults against each turned off. The
// walks above measure the defaults; without the shape learned the same walks gave 13-16 mm, with
// the rim taken 10-14 mm (session 19).
TEST(HeadTrackingSim, TheLearnedShapeAndTheSilhouetteMarginWithstandTheStructuredLight) {
  const Walk walk{"tracking_walk_fast", 1.5};
  const double leg = std::hypot(0.6, 2.0) / walk.speed;
  const int frames = static_cast<int>(std::ceil(leg * 30.0)) + 1;
  const test::RearFrames& rear = test::cachedRear(walk.scene, frames);
  ASSERT_TRUE(rear.scene.imperfections.depth_correlated_noise);
  ASSERT_TRUE(rear.scene.imperfections.depth_edge_fattening);
  const auto displayRms = [&](const std::function<void(HeadTrackerOptions&)>& change) {
    HeadTrackerOptions options;
    options.head.eye_below_top = rear.scene.people.at(0).eye_below_top;
    options.head.eye_forward = rear.scene.people.at(0).eye_forward;
    change(options);
    std::vector<double> errors;
    for (const FrameRecord& r : test::track(rear, options))
      if (r.t >= 0.3 && r.t + options.viewer.display_latency <= leg && r.has_primary)
        errors.push_back((r.viewer.eye - r.truth_display[0]).norm());
    EXPECT_GT(errors.size(), 20u);
    return test::rms(errors);
  };
  const double defaults = displayRms([](HeadTrackerOptions&) {});
  const double no_shape =
      displayRms([](HeadTrackerOptions& o) { o.tracks.learn_head_shape = false; });
  const double rim = displayRms([](HeadTrackerOptions& o) { o.head.silhouette_margin_px = 0; });
  std::printf(
      "[ figures  ] %s, eye at display time: %.1f mm; without the learned shape %.1f mm, with "
      "the silhouette's rim %.1f mm\n",
      walk.scene, defaults * 1e3, no_shape * 1e3, rim * 1e3);
  EXPECT_LE(defaults, 0.015);
  EXPECT_LT(defaults, 0.8 * no_shape);
  EXPECT_LT(defaults, 0.8 * rim);
}

TEST(HeadTrackingSim, LearnsTheBackgroundWhileThePersonWalksWithAKinectV2) {
  // No empty room: the tracker learns its first second of frames with the person in them
  // (their pixels show the wall once they have moved on), then tracks. And the rear camera is a
  // Kinect v2 (time of flight: flying pixels at the head's silhouette) instead of a Kinect 360.
  sim::SceneDescription scene = sim::loadScene("tracking_walk");
  scene.rear_sensor.model = sim::DepthModel::KinectV2;
  scene.truth.rear = scene.truth.front;  // the scene's Kinect v2 intrinsics
  const test::RearFrames rear = test::renderRear(scene, 63, 0);
  const std::vector<FrameRecord> rec = test::track(rear, HeadTrackerOptions{}, false);
  std::vector<double> errors;
  for (const FrameRecord& r : rec) {
    if (r.t < 1.0) continue;  // learning (30 frames), then 3 frames to confirm
    if (r.t < 1.2 || r.t + 0.05 > 2.088) continue;
    ASSERT_TRUE(r.has_primary) << "t " << r.t;
    errors.push_back((r.primary_eye - r.truth[0]).norm());
  }
  const double e = test::rms(errors);
  std::printf(
      "[ figures  ] tracking_walk, Kinect v2 rear, background learned online: eye RMS "
      "%.1f mm over %zu frames (2.2-3.0 m)\n",
      e * 1e3, errors.size());
  EXPECT_GE(errors.size(), 20u);
  EXPECT_LE(e, 0.010);
}

// ------------------------------------------------------------------ two people

// setPrimary() on the same frames: the passer made primary at 0.5 s stays primary.
void checkSetPrimaryOverridesAndSticks(const test::RearFrames& rear) {
  HeadTracker tracker(rear.scene.truth);
  for (const RgbdFrame& f : rear.empty_room) tracker.learnBackground(f);
  const Eigen::Vector3d up = rear.scene.truth.world_up;
  int chosen = -1;
  int frames_on_passer = 0;
  for (const RgbdFrame& f : rear.frames) {
    const double t = toSeconds(f.depth_time);
    const HeadTrackingResult& res = tracker.process(f);
    const Eigen::Vector3d passer = sim::personEyePosition(
        rear.scene.people[1], t, up, rear.scene.truth.world_from_rear.translation());
    if (chosen < 0 && t >= 0.5) {
      for (const HeadTrack& tr : res.tracks)
        if (tr.confirmed && (tr.eye - passer).norm() < 0.05) chosen = tr.id;
      ASSERT_GE(chosen, 0) << "the passer is tracked at 0.5 s";
      tracker.setPrimary(chosen);
      EXPECT_EQ(tracker.last().primary_id, chosen);
      EXPECT_EQ(tracker.viewer(f.depth_time).primary_id, chosen);
      continue;
    }
    if (chosen < 0) continue;
    // While the passer's track lives it stays primary, whoever is nearer.
    bool alive = false;
    for (const HeadTrack& tr : res.tracks) alive |= tr.id == chosen;
    if (!alive) break;
    EXPECT_EQ(res.primary_id, chosen) << "t " << t;
    ++frames_on_passer;
  }
  EXPECT_GT(frames_on_passer, 20);
}

TEST(HeadTrackingSim, TwoPeopleThePrimaryStaysTheUserAndSetPrimaryOverrides) {
  const test::RearFrames& rear = test::cachedRear("tracking_two_people", 120);
  const std::vector<FrameRecord> rec = test::track(rear, HeadTrackerOptions{});
  int primary = -1;
  int passer_tracked = 0;
  bool passer_nearer = false;
  for (const FrameRecord& r : rec) {
    if (r.t < 0.3) continue;
    SCOPED_TRACE("t " + std::to_string(r.t));
    ASSERT_TRUE(r.has_primary);
    if (primary < 0) primary = r.primary_id;
    EXPECT_EQ(r.primary_id, primary);
    double d = 0.0;
    EXPECT_EQ(test::nearestPerson(r, r.primary_eye, &d), 0);
    EXPECT_LT(d, 0.03);  // the user's eye, not just the user's side of the room
    for (const HeadTrack& t : r.tracks)
      if (t.confirmed && (t.eye - r.truth[1]).norm() < 0.05) ++passer_tracked;
    passer_nearer |=
        horizontalRange(rear.scene, r.truth[1]) < horizontalRange(rear.scene, r.truth[0]) - 0.3;
  }
  // The other person was seen and tracked too, and came nearer to the camera than the user:
  // a "nearest person" rule would have switched.
  EXPECT_GT(passer_tracked, 40);
  EXPECT_TRUE(passer_nearer);
  // (Each scene is rendered once per test process, so one test checks both.)
  checkSetPrimaryOverridesAndSticks(rear);
}

// ------------------------------------------------------------------ leaving and coming back

struct LeaveReturnTimes {
  double lost = -1.0;      // first frame no longer live
  double faded = -1.0;     // first frame with fade 0
  double back = -1.0;      // first frame live again
  double restored = -1.0;  // first frame with fade 1 again
};

// With a short re-acquisition timeout the bystander takes over after it, and stays primary
// when the user comes back.
void checkAfterTheTimeoutAnyoneBecomesPrimaryAndStays(const test::RearFrames& rear) {
  HeadTrackerOptions options;
  options.tracks.reacquire_timeout = 1.0;
  const std::vector<FrameRecord> rec = test::track(rear, options);
  double taken = -1.0;
  double lost = -1.0;
  bool was_live = false;
  for (const FrameRecord& r : rec) {
    if (was_live && !r.viewer.live && lost < 0) lost = r.t;
    was_live = r.viewer.live;
    if (lost < 0 || !r.has_primary) continue;
    if (test::nearestPerson(r, r.primary_eye) == 1 && taken < 0) taken = r.t;
    if (taken >= 0) {
      EXPECT_EQ(test::nearestPerson(r, r.primary_eye), 1)
          << "the bystander stays primary at t " << r.t;
    }
  }
  ASSERT_GT(taken, 0.0);
  // The timeout runs from the primary's last sighting (a few frames before `lost`, when its
  // confidence fell below the viewer's threshold); its track was dropped before (lost_after).
  ASSERT_LT(options.tracks.lost_after, options.tracks.reacquire_timeout);
  EXPECT_NEAR(taken - lost, options.tracks.reacquire_timeout, 0.15);
  EXPECT_GT(rec.back().t, 4.5);  // the user was back in view for a while: no switch back
}

TEST(HeadTrackingSim, LeaveAndReturnFadesOutReacquiresTheUserAndTimesOut) {
  const test::RearFrames& rear = test::cachedRear("tracking_leave_return", 150);
  const HeadTrackerOptions options;
  const std::vector<FrameRecord> rec = test::track(rear, options);
  LeaveReturnTimes times;
  Eigen::Vector3d held = Eigen::Vector3d::Zero();
  bool was_live = false;
  for (const FrameRecord& r : rec) {
    SCOPED_TRACE("t " + std::to_string(r.t));
    if (r.has_primary) {
      // Whoever is primary is the user, never the bystander in view all the time.
      EXPECT_EQ(test::nearestPerson(r, r.primary_eye), 0);
    }
    if (was_live && !r.viewer.live && times.lost < 0) {
      times.lost = r.t;
      held = r.viewer.eye;
    }
    if (times.lost >= 0 && times.back < 0 && !r.viewer.live) {
      EXPECT_LT((r.viewer.eye - held).norm(), 1e-12) << "the last good eye is held";
      if (r.viewer.fade == 0.0 && times.faded < 0) times.faded = r.t;
    }
    if (times.lost >= 0 && times.back < 0 && r.viewer.live) times.back = r.t;
    if (times.back >= 0 && times.restored < 0 && r.viewer.fade == 1.0) times.restored = r.t;
    if (times.back >= 0 && r.viewer.live) {
      double d = 0.0;
      EXPECT_EQ(test::nearestPerson(r, r.viewer.eye, &d), 0);
    }
    was_live = r.viewer.live;
  }
  std::printf(
      "[ figures  ] tracking_leave_return: live until %.2f s, faded out at %.2f s, "
      "re-acquired at %.2f s, faded in at %.2f s\n",
      times.lost, times.faded, times.back, times.restored);
  // The user's head reaches the image's right edge at about 1.1 s and is fully back at about
  // 4.1 s (1 m/s, 2 m away, a 58 degree wide camera).
  EXPECT_NEAR(times.lost, 1.1, 0.2);
  EXPECT_NEAR(times.faded - times.lost, options.viewer.fade_out_time, 0.05);
  EXPECT_GT(times.back, 3.9);
  EXPECT_LT(times.back, 4.6);
  EXPECT_NEAR(times.restored - times.back, options.viewer.fade_in_time, 0.1);
  // In between nobody was primary (the bystander is 1.7 m from where the user left).
  for (const FrameRecord& r : rec) {
    if (r.t > times.lost + options.tracks.lost_after + 0.1 && r.t < times.back - 0.2) {
      EXPECT_EQ(r.primary_id, -1) << "t " << r.t;
    }
  }
  checkAfterTheTimeoutAnyoneBecomesPrimaryAndStays(rear);  // same frames, other options
}

// ------------------------------------------------------------------ the scene truth

TEST(HeadTrackingSim, EyeTruthSitsBelowTheTopAndInFrontOfTheHeadsAxis) {
  const sim::SceneDescription scene = sim::loadScene("tracking_walk");
  const sim::Person& p = scene.people.at(0);
  // This user's own eyes: not the tracker's defaults (the adult means 0.11 and 0.09).
  EXPECT_DOUBLE_EQ(p.eye_below_top, 0.105);
  EXPECT_DOUBLE_EQ(p.eye_forward, 0.085);
  EXPECT_DOUBLE_EQ(sim::Person().eye_forward, 0.09);  // the default
  const Eigen::Vector3d up = scene.truth.world_up;
  // Shaped (person_bodies is on by default), with this user's own head proportions.
  EXPECT_TRUE(p.shaped);
  EXPECT_DOUBLE_EQ(p.head_breadth_ratio, 0.78);
  EXPECT_DOUBLE_EQ(p.head_height_ratio, 1.19);
  const Eigen::Vector3d top = sim::personFloorPosition(p, 0.7) + up * p.height;
  EXPECT_LT((sim::personHeadCentre(p, 0.7, up) + up * (1.19 * p.head_radius) - top).norm(), 1e-12);
  const Eigen::Vector3d camera = scene.truth.world_from_rear.translation();
  const Eigen::Vector3d eye = sim::personEyePosition(p, 0.7, up, camera);
  const Eigen::Vector3d on_axis = top - 0.105 * up;
  // 8.5 cm from the axis, level, towards the rear camera.
  EXPECT_NEAR((eye - on_axis).norm(), 0.085, 1e-12);
  EXPECT_NEAR((eye - on_axis).dot(up), 0.0, 1e-12);
  Eigen::Vector3d towards = camera - on_axis;
  towards -= towards.dot(up) * up;
  EXPECT_GT((eye - on_axis).normalized().dot(towards.normalized()), 1.0 - 1e-12);
  // The key is read and checked like every other.
  const auto dir = std::filesystem::temp_directory_path();
  const std::string file = (dir / "air_test_tracking_eye_key.yaml").string();
  const auto write = [&](const std::string& value) {
    std::ofstream(file) << "name: t\ndescription: d\nmaterials: [{name: m}]\n"
                        << "people: [{path: [[0, 1, -2]], material: m, eye_below_top: " << value
                        << "}]\n";
  };
  write("0.09");
  EXPECT_DOUBLE_EQ(sim::loadScene(file).people.at(0).eye_below_top, 0.09);
  write("-0.1");
  try {
    sim::loadScene(file);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("eye_below_top"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

// ------------------------------------------------------------------ face detection

TEST(HeadTrackingSim, FaceDetectionRunsAndIsHarmlessWithoutFaces) {
  // The virtual rig's heads have no face texture: only the shading of an ellipsoid with a nose,
  // which the cascade now and then takes for a face (1 of these 20 frames). Where it does, the
  // detection lies on the head itself, so it may move the eye sideways by a few millimetres at
  // most (weight 0.5 of the face box's offset from the depth head, which is within the head's
  // width); it must not take the eye elsewhere, and most frames are not refined at all.
  const test::RearFrames rear =
      test::renderRear(sim::loadScene("tracking_walk"), 20, 10, /*with_color=*/true);
  HeadTrackerOptions off;
  off.background.learning_frames = 10;
  HeadTrackerOptions on = off;
  on.face.enabled = true;
  const std::vector<FrameRecord> a = test::track(rear, off);
  const std::vector<FrameRecord> b = test::track(rear, on);
  ASSERT_EQ(a.size(), b.size());
  int measured = 0;
  int refined = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].measurements.size(), b[i].measurements.size());
    for (std::size_t j = 0; j < b[i].measurements.size(); ++j) {
      const HeadMeasurement& with = b[i].measurements[j];
      const HeadMeasurement& without = a[i].measurements[j];
      if (with.face_refined) {
        ++refined;
        EXPECT_LT((with.eye - without.eye).norm(), 0.01) << "frame " << i;
        EXPECT_LT((with.eye - b[i].truth[0]).norm(), (without.eye - a[i].truth[0]).norm() + 0.005)
            << "frame " << i;
      } else {
        EXPECT_EQ(without.eye, with.eye);
      }
      ++measured;
    }
  }
  EXPECT_GT(measured, 15);
  EXPECT_LE(refined, 3);
}

}  // namespace
}  // namespace air::tracking
