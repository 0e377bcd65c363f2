#pragma once
// Head tracking on the rear RGB-D camera (design.md §5 "Head"): per frame, background model ->
// person segmentation -> head and eye of each person -> tracks with constant-velocity Kalman
// filters -> one primary user -> the ViewerState the renderer acts on.
//
// Tracks: measurements are associated to tracks greedily by distance to the predicted eye within
// a gate that grows while a track goes unseen; a track is confirmed after a few hits and dropped
// after a while unseen. Its confidence rises with each hit and decays with unseen time.
// Primary user: chosen once (the confirmed track nearest the rear camera) and kept while its
// track lives, whoever else comes nearer (setPrimary() overrides). When the primary's track is
// dropped, the first confirmed track that appears within reacquire_radius of where the primary
// was last seen becomes primary; after reacquire_timeout any confirmed track may.
//
// Nothing here prints; bad input throws air::InvalidInput naming it.
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "ports/frames.hpp"
#include "rig/rig_calibration.hpp"
#include "tracking/background_model.hpp"
#include "tracking/eye_filter.hpp"
#include "tracking/face_detector.hpp"
#include "tracking/head_estimator.hpp"
#include "tracking/person_segmenter.hpp"
#include "tracking/viewer_state.hpp"

namespace air::tracking {

struct TrackOptions {
  /// A measurement belongs to a track when it is within `gate` (metres) of the predicted eye,
  /// the gate growing by gate_growth (m/s) times the time the track went unseen, OR within
  /// gate_sigmas standard deviations of the prediction (filter and measurement covariance).
  /// A head moves ~5 cm per frame at walking speed; a fit that slipped to the shoulders is ~20 cm
  /// off and several centimetres is many sigmas: it starts a (tentative) track of its own.
  double gate = 0.10;
  double gate_growth = 1.5;
  double gate_sigmas = 5.0;
  /// Hits before a track is confirmed (may become primary).
  int confirm_hits = 3;
  /// A tentative track unseen this long is dropped (seconds).
  double tentative_timeout = 0.1;
  /// A confirmed track unseen this long is dropped (seconds).
  double lost_after = 0.5;
  /// Confidence: each hit moves it this fraction of the way to 1; unseen, it decays with this
  /// time constant (seconds).
  double hit_gain = 0.5;
  double confidence_decay = 0.1;
  /// Re-acquisition of a lost primary: near where it was last seen (metres, horizontally) ...
  double reacquire_radius = 1.0;
  /// ... or anywhere once it has been gone this long (seconds).
  double reacquire_timeout = 5.0;
  /// Each track learns its person's head shape (size and breadth) from its measurements, and
  /// once it has shape_min_frames of them the head fit uses it as its prior (HeadShape): one
  /// frame tells a head's size poorly, a person's head keeps its size. The shape is the mean over
  /// about the last shape_memory_frames (an exponential memory; a frame's size more than 3 of
  /// its standard deviations, at least shape_outlier, from it is not learned); the prior's sigma
  /// is that mean's standard error, at least shape_radius_floor and shape_breadth_floor.
  bool learn_head_shape = true;
  int shape_min_frames = 5;
  int shape_memory_frames = 60;
  double shape_outlier = 0.01;        ///< metres
  double shape_radius_floor = 0.002;  ///< metres
  double shape_breadth_floor = 0.02;

  std::string invalidReason() const;
};

struct ViewerOptions {
  /// The primary is followed while its confidence is at least this; below, the eye is held.
  double min_confidence = 0.5;
  /// Seconds to fade the content out once the eye is held, and back in once live again.
  double fade_out_time = 1.0;
  double fade_in_time = 0.3;
  /// Capture-to-display latency (seconds) of the result's viewer state (process()).
  double display_latency = 0.05;
  /// Predict the eye to display time (false: the filtered eye at capture time).
  bool predict = true;

  std::string invalidReason() const;
};

struct FaceOptions {
  bool enabled = false;  ///< off by default: a cascade per head costs milliseconds
  std::string cascade_file = kDefaultFaceCascade;
  /// How far the head moves towards the face's lateral position (0-1).
  double weight = 0.5;
  /// A face further than this (metres, sideways) from the depth head is not this head's.
  double max_shift = 0.08;
  double scale_factor = 1.1;
  int min_neighbors = 4;

  std::string invalidReason() const;
};

struct HeadTrackerOptions {
  BackgroundOptions background;
  SegmentationOptions segmentation;
  HeadOptions head;
  EyeFilterOptions filter;
  TrackOptions tracks;
  ViewerOptions viewer;
  FaceOptions face;
  /// Blobs looked at per frame, largest first.
  int max_people = 6;

  /// Empty when valid; otherwise "group.field: reason" for the first problem.
  std::string invalidReason() const;
};

/// A tracked person's eye.
struct HeadTrack {
  int id = 0;
  bool confirmed = false;
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();       ///< filtered, world, at the frame time
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, world
  double confidence = 0.0;                             ///< [0, 1]
  int hits = 0;
  Timestamp last_seen = 0;   ///< time of its last measurement
  double head_radius = 0.0;  ///< metres: the head shape learned over its measurements
  double head_breadth_ratio = 0.0;
  int shape_frames = 0;  ///< measurements the shape was learned from
};

struct HeadTrackingResult {
  Timestamp time = 0;     ///< the frame's depth capture time
  bool learning = false;  ///< the frame only taught the background model
  std::vector<HeadMeasurement> measurements;
  std::vector<HeadTrack> tracks;
  int primary_id = -1;
  /// For display at time + options.viewer.display_latency.
  ViewerState viewer;
};

class HeadTracker {
 public:
  /// The rear camera of `rig`: rear.depth (with distortion), rear.color and color_from_depth
  /// (face detection), world_from_rear, world_up. Throws InvalidInput naming a bad rig field or
  /// option, and FileError naming the face cascade when face detection is on and it is missing.
  explicit HeadTracker(const RigCalibration& rig, const HeadTrackerOptions& options = {});
  HeadTracker(const RgbdIntrinsics& rear, const Eigen::Isometry3d& world_from_rear,
              const Eigen::Vector3d& world_up, const HeadTrackerOptions& options = {});
  ~HeadTracker();
  HeadTracker(const HeadTracker&) = delete;
  HeadTracker& operator=(const HeadTracker&) = delete;

  const HeadTrackerOptions& options() const { return options_; }
  /// Changes the head model (eye below the top, forward) and the viewer options (latency,
  /// prediction, fades) live, keeping the background model and the tracks. Throws InvalidInput
  /// naming the field, the tracker unchanged.
  void setLiveOptions(const HeadOptions& head, const ViewerOptions& viewer);

  /// Teaches the background one frame (an empty room is best; people walking are fine). Frames
  /// given to process() while fewer than background.learning_frames were learned are learned.
  void learnBackground(const RgbdFrame& frame);
  /// One rear frame through background, segmentation, heads, filters, primary and viewer.
  /// Throws InvalidInput for a frame without depth, of the wrong type or size, or older than the
  /// previous one.
  const HeadTrackingResult& process(const RgbdFrame& frame);
  /// The result of the last process().
  const HeadTrackingResult& last() const { return result_; }

  /// The viewer state for display at `display_time` (normally a frame time plus the latency).
  ViewerState viewer(Timestamp display_time) const;
  /// Makes track `id` the primary user. Throws InvalidInput when no confirmed track has that id.
  void setPrimary(int id);
  int primaryId() const { return primary_id_; }

  const BackgroundModel& background() const { return background_; }
  /// The people found in the last processed frame: CV_8UC1 at the depth image's size, 255 on a
  /// person's pixels (empty before the first frame).
  const cv::Mat& peopleMask() const { return people_; }
  /// Forgets the background (it is learned again) and every track.
  void reset();

 private:
  struct Track;
  void checkFrame(const RgbdFrame& frame) const;
  void refineWithFace(const cv::Mat& color, HeadMeasurement& m) const;
  const cv::Mat& correctedDepth(const RgbdFrame& frame);
  void associate(Timestamp t, std::vector<HeadMeasurement>& measurements);
  void choosePrimary(Timestamp t);
  void refreshViewer(Timestamp t);
  double fadeAt(Timestamp t) const;
  const Track* findTrack(int id) const;

  HeadTrackerOptions options_;
  RgbdIntrinsics rear_;
  Eigen::Isometry3d world_from_rear_;
  Eigen::Vector3d up_;
  BackgroundModel background_;
  PersonSegmenter segmenter_;
  HeadEstimator estimator_;
  std::unique_ptr<FaceDetector> faces_;

  std::vector<Track> tracks_;
  int next_id_ = 1;
  int primary_id_ = -1;
  bool had_primary_ = false;
  Eigen::Vector3d lost_position_ = Eigen::Vector3d::Zero();
  Timestamp lost_time_ = 0;
  bool have_time_ = false;
  Timestamp last_time_ = 0;

  // Viewer: live or holding, since when, and the fade then.
  bool live_ = false;
  bool eye_valid_ = false;
  Timestamp transition_time_ = 0;
  double fade_at_transition_ = 0.0;
  Eigen::Vector3d held_eye_ = Eigen::Vector3d::Zero();

  cv::Mat corrected_;  // the frame's depth with the depth correction taken out
  cv::Mat foreground_;
  cv::Mat labels_;
  cv::Mat people_;
  HeadTrackingResult result_;
};

}  // namespace air::tracking
