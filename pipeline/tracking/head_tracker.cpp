#include "tracking/head_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "geometry/errors.hpp"

namespace air::tracking {

std::string TrackOptions::invalidReason() const {
  if (!(gate > 0.0)) return "tracks.gate: must be > 0 metres";
  if (!(gate_growth >= 0.0)) return "tracks.gate_growth: must be >= 0 m/s";
  if (!(gate_sigmas >= 0.0)) return "tracks.gate_sigmas: must be >= 0";
  if (confirm_hits < 1) return "tracks.confirm_hits: must be at least 1";
  if (!(tentative_timeout > 0.0)) return "tracks.tentative_timeout: must be > 0 seconds";
  if (!(lost_after > 0.0)) return "tracks.lost_after: must be > 0 seconds";
  if (!(hit_gain > 0.0 && hit_gain <= 1.0)) return "tracks.hit_gain: must be in (0, 1]";
  if (!(confidence_decay > 0.0)) return "tracks.confidence_decay: must be > 0 seconds";
  if (!(reacquire_radius >= 0.0)) return "tracks.reacquire_radius: must be >= 0 metres";
  if (!(reacquire_timeout >= 0.0)) return "tracks.reacquire_timeout: must be >= 0 seconds";
  if (shape_min_frames < 1) return "tracks.shape_min_frames: must be at least 1";
  if (shape_memory_frames < shape_min_frames)
    return "tracks.shape_memory_frames: must be at least shape_min_frames";
  if (!(shape_outlier > 0.0)) return "tracks.shape_outlier: must be > 0 metres";
  if (!(shape_radius_floor > 0.0)) return "tracks.shape_radius_floor: must be > 0 metres";
  if (!(shape_breadth_floor > 0.0)) return "tracks.shape_breadth_floor: must be > 0";
  return {};
}

std::string ViewerOptions::invalidReason() const {
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    return "viewer.min_confidence: must be in [0, 1]";
  if (!(fade_out_time > 0.0)) return "viewer.fade_out_time: must be > 0 seconds";
  if (!(fade_in_time > 0.0)) return "viewer.fade_in_time: must be > 0 seconds";
  if (!(display_latency >= 0.0 && display_latency < 1.0))
    return "viewer.display_latency: must be in [0, 1) seconds";
  return {};
}

std::string FaceOptions::invalidReason() const {
  if (enabled && cascade_file.empty()) return "face.cascade_file: must name a cascade file";
  if (!(weight >= 0.0 && weight <= 1.0)) return "face.weight: must be in [0, 1]";
  if (!(max_shift > 0.0)) return "face.max_shift: must be > 0 metres";
  if (!(scale_factor > 1.0)) return "face.scale_factor: must be > 1";
  if (min_neighbors < 0) return "face.min_neighbors: must be >= 0";
  return {};
}

std::string HeadTrackerOptions::invalidReason() const {
  for (const std::string& r : {background.invalidReason(), segmentation.invalidReason(),
                               head.invalidReason(), filter.invalidReason(), tracks.invalidReason(),
                               viewer.invalidReason(), face.invalidReason()})
    if (!r.empty()) return r;
  if (max_people < 1) return "max_people: must be at least 1";
  return {};
}

namespace {

// A track's head shape: exponentially weighted means and variances of the frames' own sizes and
// breadths (weight 1/n, n growing to the memory).
struct ShapeMemory {
  int frames = 0;
  double n = 0.0;
  double radius = 0.0, radius_var = 0.0;
  double breadth = 0.0, breadth_var = 0.0;

  void learn(double r, double b, const TrackOptions& o) {
    if (frames >= o.shape_min_frames &&
        std::abs(r - radius) > std::max(3.0 * std::sqrt(radius_var), o.shape_outlier))
      return;  // a fit that slipped (the shoulders, an arm): not this head's size
    ++frames;
    n = std::min(n + 1.0, static_cast<double>(o.shape_memory_frames));
    const double w = 1.0 / n;
    const auto add = [w](double x, double& mean, double& var) {
      const double d = x - mean;
      mean += w * d;
      var = (1.0 - w) * (var + w * d * d);
    };
    add(r, radius, radius_var);
    add(b, breadth, breadth_var);
  }

  std::optional<HeadShape> prior(const TrackOptions& o) const {
    if (!o.learn_head_shape || frames < o.shape_min_frames) return std::nullopt;
    HeadShape s;
    s.radius = radius;
    s.radius_sigma = std::max(std::sqrt(radius_var / n), o.shape_radius_floor);
    s.breadth_ratio = breadth;
    s.breadth_sigma = std::max(std::sqrt(breadth_var / n), o.shape_breadth_floor);
    return s;
  }
};

}  // namespace

struct HeadTracker::Track {
  int id = 0;
  EyeFilter filter;
  int hits = 0;
  bool confirmed = false;
  double confidence = 0.0;
  Timestamp last_seen = 0;
  Eigen::Vector3d last_eye = Eigen::Vector3d::Zero();  // last measured
  ShapeMemory shape;
};

namespace {

const HeadTrackerOptions& checked(const HeadTrackerOptions& options) {
  const std::string reason = options.invalidReason();
  if (!reason.empty()) throw InvalidInput("head tracking options: " + reason);
  return options;
}

const RgbdIntrinsics& checkedRear(const RgbdIntrinsics& rear) {
  const std::string reason = rear.depth.invalidReason();
  if (!reason.empty()) throw InvalidInput("head tracking: rig field 'rear.depth': " + reason);
  return rear;
}

Eigen::Vector3d horizontal(const Eigen::Vector3d& v, const Eigen::Vector3d& up) {
  return v - v.dot(up) * up;
}

}  // namespace

HeadTracker::HeadTracker(const RigCalibration& rig, const HeadTrackerOptions& options)
    : HeadTracker(rig.rear, rig.world_from_rear, rig.world_up, options) {}

HeadTracker::HeadTracker(const RgbdIntrinsics& rear, const Eigen::Isometry3d& world_from_rear,
                         const Eigen::Vector3d& world_up, const HeadTrackerOptions& options)
    : options_(checked(options)),
      rear_(checkedRear(rear)),
      world_from_rear_(world_from_rear),
      up_(world_up),
      background_(options_.background),
      segmenter_(rear_.depth, world_from_rear_, up_, options_.segmentation),
      estimator_(rear_.depth.size(), up_, world_from_rear_.translation(), options_.head) {
  if (options_.face.enabled) {
    const std::string reason = rear_.color.invalidReason();
    if (!reason.empty())
      throw InvalidInput(
          "head tracking: face detection needs the rear colour camera: rig field "
          "'rear.color': " +
          reason);
    faces_ = std::make_unique<FaceDetector>(options_.face.cascade_file);
  }
}

HeadTracker::~HeadTracker() = default;

void HeadTracker::setLiveOptions(const HeadOptions& head, const ViewerOptions& viewer) {
  HeadTrackerOptions next = options_;
  next.head = head;
  next.viewer = viewer;
  options_ = checked(next);
  estimator_ =
      HeadEstimator(rear_.depth.size(), up_, world_from_rear_.translation(), options_.head);
}

void HeadTracker::reset() {
  background_.reset();
  tracks_.clear();
  primary_id_ = -1;
  had_primary_ = false;
  have_time_ = false;
  live_ = false;
  eye_valid_ = false;
  fade_at_transition_ = 0.0;
  result_ = HeadTrackingResult{};
}

void HeadTracker::checkFrame(const RgbdFrame& frame) const {
  if (frame.depth.empty()) throw InvalidInput("rear depth frame: the frame has no depth image");
  if (frame.depth.type() != CV_32FC1)
    throw InvalidInput("rear depth frame: the depth image must be CV_32FC1 metres (got type " +
                       std::to_string(frame.depth.type()) + ")");
  if (frame.depth.size() != rear_.depth.size())
    throw InvalidInput("rear depth frame: the depth image is " + std::to_string(frame.depth.cols) +
                       "x" + std::to_string(frame.depth.rows) + ", the rear depth camera " +
                       std::to_string(rear_.depth.width) + "x" +
                       std::to_string(rear_.depth.height));
  if (have_time_ && frame.depth_time < last_time_)
    throw InvalidInput("rear depth frame " + std::to_string(frame.sequence) + ": depth_time " +
                       std::to_string(frame.depth_time) + " ns is before the previous frame's " +
                       std::to_string(last_time_) + " ns");
}

const cv::Mat& HeadTracker::correctedDepth(const RgbdFrame& frame) {
  // The rear depth camera's range bias (rig.yaml rear.depth_correction) out before anything
  // reads the depth.
  if (rear_.depth_correction.empty()) return frame.depth;
  rear_.depth_correction.apply(frame.depth, corrected_);
  return corrected_;
}

void HeadTracker::learnBackground(const RgbdFrame& frame) {
  checkFrame(frame);
  background_.learn(correctedDepth(frame));
}

const HeadTracker::Track* HeadTracker::findTrack(int id) const {
  for (const Track& t : tracks_)
    if (t.id == id) return &t;
  return nullptr;
}

void HeadTracker::refineWithFace(const cv::Mat& color, HeadMeasurement& m) const {
  const Eigen::Isometry3d color_from_world = rear_.color_from_depth * world_from_rear_.inverse();
  const Eigen::Vector3d c = color_from_world * m.centre;
  if (c.z() <= 0.1) return;
  const Eigen::Vector2d px = rear_.color.project(c);
  const double r_px = rear_.color.fx * m.radius / c.z();
  const int half = static_cast<int>(std::ceil(2.0 * r_px));
  const cv::Rect roi(static_cast<int>(px.x()) - half, static_cast<int>(px.y()) - half, 2 * half,
                     2 * half);
  const auto faces =
      faces_->detect(color, roi, std::max(12, static_cast<int>(r_px)), static_cast<int>(4.0 * r_px),
                     options_.face.scale_factor, options_.face.min_neighbors);
  if (faces.empty()) return;
  const cv::Rect& f = faces.front();
  // The face's centre on the ray through it, at the head centre's depth; only the sideways part
  // (across the ray, across up) of the difference is used: a face box says little about height.
  const Eigen::Vector3d ray =
      rear_.color.rayThrough(Eigen::Vector2d(f.x + 0.5 * f.width, f.y + 0.5 * f.height));
  const Eigen::Vector3d q_world = color_from_world.inverse() * (ray * c.z());
  const Eigen::Vector3d view = (m.centre - world_from_rear_.translation()).normalized();
  Eigen::Vector3d side = view.cross(up_);
  if (side.norm() < 1e-6) return;
  side.normalize();
  const double shift = side.dot(q_world - m.centre);
  if (std::abs(shift) > options_.face.max_shift) return;
  const Eigen::Vector3d delta = options_.face.weight * shift * side;
  m.centre += delta;
  m.top += delta;
  m.eye += delta;
  m.face_refined = true;
}

void HeadTracker::associate(Timestamp t, std::vector<HeadMeasurement>& measurements) {
  for (Track& tr : tracks_) tr.filter.predict(t);
  // Greedy nearest neighbour: all (track, measurement) pairs within their gates, nearest first.
  struct Pair {
    double distance;
    std::size_t track;
    std::size_t measurement;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& tr = tracks_[i];
    const double gate =
        options_.tracks.gate + options_.tracks.gate_growth * toSeconds(t - tr.last_seen);
    const double sigmas2 = options_.tracks.gate_sigmas * options_.tracks.gate_sigmas;
    for (std::size_t j = 0; j < measurements.size(); ++j) {
      const HeadMeasurement& m = measurements[j];
      const double d = (m.eye - tr.filter.position()).norm();
      if (d <= gate || tr.filter.mahalanobis2(m.eye, m.eye_covariance) <= sigmas2)
        pairs.push_back({d, i, j});
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
  std::vector<bool> track_used(tracks_.size(), false);
  std::vector<bool> measurement_used(measurements.size(), false);
  for (const Pair& p : pairs) {
    if (track_used[p.track] || measurement_used[p.measurement]) continue;
    track_used[p.track] = true;
    measurement_used[p.measurement] = true;
    Track& tr = tracks_[p.track];
    const HeadMeasurement& m = measurements[p.measurement];
    tr.filter.update(m.eye, m.eye_covariance);
    ++tr.hits;
    if (tr.hits >= options_.tracks.confirm_hits) tr.confirmed = true;
    tr.confidence += (1.0 - tr.confidence) * options_.tracks.hit_gain;
    tr.last_seen = t;
    tr.last_eye = m.eye;
    tr.shape.learn(m.frame_radius, m.frame_breadth_ratio, options_.tracks);
  }
  // Unseen tracks lose confidence; stale ones go.
  const double dt = have_time_ ? toSeconds(t - last_time_) : 0.0;
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (!track_used[i]) tracks_[i].confidence *= std::exp(-dt / options_.tracks.confidence_decay);
  std::vector<Track> kept;
  kept.reserve(tracks_.size() + measurements.size());
  for (Track& tr : tracks_) {
    const double unseen = toSeconds(t - tr.last_seen);
    const double limit =
        tr.confirmed ? options_.tracks.lost_after : options_.tracks.tentative_timeout;
    if (unseen > limit) {
      if (tr.id == primary_id_) {
        lost_position_ = tr.last_eye;
        lost_time_ = tr.last_seen;
        primary_id_ = -1;
      }
      continue;
    }
    kept.push_back(std::move(tr));
  }
  tracks_ = std::move(kept);
  // New tentative tracks for what no track took.
  for (std::size_t j = 0; j < measurements.size(); ++j) {
    if (measurement_used[j]) continue;
    Track tr;
    tr.id = next_id_++;
    tr.filter = EyeFilter(options_.filter);
    tr.filter.reset(t, measurements[j].eye, measurements[j].eye_covariance);
    tr.hits = 1;
    tr.confirmed = tr.hits >= options_.tracks.confirm_hits;
    tr.confidence = options_.tracks.hit_gain;
    tr.last_seen = t;
    tr.last_eye = measurements[j].eye;
    tr.shape.learn(measurements[j].frame_radius, measurements[j].frame_breadth_ratio,
                   options_.tracks);
    tracks_.push_back(std::move(tr));
  }
}

void HeadTracker::choosePrimary(Timestamp t) {
  if (primary_id_ >= 0 && findTrack(primary_id_) != nullptr) return;
  primary_id_ = -1;
  const Eigen::Vector3d camera = world_from_rear_.translation();
  const bool anywhere =
      !had_primary_ || toSeconds(t - lost_time_) >= options_.tracks.reacquire_timeout;
  const Track* best = nullptr;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const Track& tr : tracks_) {
    if (!tr.confirmed) continue;
    const Eigen::Vector3d eye = tr.filter.position();
    double cost = 0.0;
    if (anywhere) {
      cost = horizontal(eye - camera, up_).norm();  // the nearest person is most likely the user
    } else {
      cost = horizontal(eye - lost_position_, up_).norm();
      if (cost > options_.tracks.reacquire_radius) continue;
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = &tr;
    }
  }
  if (best != nullptr) {
    primary_id_ = best->id;
    had_primary_ = true;
  }
}

double HeadTracker::fadeAt(Timestamp t) const {
  const double since = std::max(0.0, toSeconds(t - transition_time_));
  if (live_) return std::min(1.0, fade_at_transition_ + since / options_.viewer.fade_in_time);
  return std::max(0.0, fade_at_transition_ - since / options_.viewer.fade_out_time);
}

void HeadTracker::refreshViewer(Timestamp t) {
  const Track* primary = findTrack(primary_id_);
  const bool live_now = primary != nullptr && primary->confidence >= options_.viewer.min_confidence;
  if (live_now != live_) {
    fade_at_transition_ = fadeAt(t);
    transition_time_ = t;
    live_ = live_now;
  }
  if (live_now) {
    const Timestamp shown = t + fromSeconds(options_.viewer.display_latency);
    held_eye_ = options_.viewer.predict ? primary->filter.predictPosition(shown)
                                        : primary->filter.position();
    eye_valid_ = true;
  }
}

ViewerState HeadTracker::viewer(Timestamp display_time) const {
  ViewerState v;
  v.time = display_time;
  v.valid = eye_valid_;
  v.live = live_;
  v.primary_id = primary_id_;
  const Track* primary = findTrack(primary_id_);
  v.confidence = primary != nullptr ? primary->confidence : 0.0;
  if (live_ && primary != nullptr) {
    v.eye = options_.viewer.predict ? primary->filter.predictPosition(display_time)
                                    : primary->filter.position();
  } else {
    v.eye = held_eye_;
  }
  v.fade = eye_valid_ ? fadeAt(display_time) : 0.0;
  return v;
}

void HeadTracker::setPrimary(int id) {
  const Track* tr = findTrack(id);
  if (tr == nullptr || !tr->confirmed) {
    std::string known;
    for (const Track& t : tracks_)
      if (t.confirmed) known += (known.empty() ? "" : ", ") + std::to_string(t.id);
    throw InvalidInput("setPrimary: no confirmed head track with id " + std::to_string(id) +
                       " (confirmed tracks: " + (known.empty() ? "none" : known) + ")");
  }
  primary_id_ = id;
  had_primary_ = true;
  if (have_time_) {
    refreshViewer(last_time_);
    result_.primary_id = primary_id_;
    result_.viewer = viewer(last_time_ + fromSeconds(options_.viewer.display_latency));
  }
}

const HeadTrackingResult& HeadTracker::process(const RgbdFrame& frame) {
  checkFrame(frame);
  const cv::Mat& depth = correctedDepth(frame);
  const Timestamp t = frame.depth_time;
  result_.time = t;
  result_.learning = false;
  result_.measurements.clear();

  if (!background_.learned()) {
    background_.learn(depth);
    result_.learning = true;
  } else {
    background_.foreground(depth, foreground_);
    std::vector<PersonBlob> blobs = segmenter_.segment(depth, foreground_, &labels_);
    if (static_cast<int>(blobs.size()) > options_.max_people)
      blobs.resize(static_cast<std::size_t>(options_.max_people));
    people_.create(depth.size(), CV_8UC1);
    people_.setTo(0);
    // The head shape a track has learned is the prior of its head's fit: the track this frame's
    // head would join (the nearest prediction within its gate, as associate() will choose).
    const auto shape_of = [&](const HeadMeasurement& m) -> std::optional<HeadShape> {
      const Track* nearest = nullptr;
      double best = std::numeric_limits<double>::infinity();
      for (const Track& tr : tracks_) {
        const double d = (m.eye - tr.filter.predictPosition(t)).norm();
        const double gate =
            options_.tracks.gate + options_.tracks.gate_growth * toSeconds(t - tr.last_seen);
        if (d <= gate && d < best) {
          best = d;
          nearest = &tr;
        }
      }
      return nearest != nullptr ? nearest->shape.prior(options_.tracks) : std::nullopt;
    };
    for (std::size_t b = 0; b < blobs.size(); ++b) {
      std::optional<HeadMeasurement> m = estimator_.estimate(blobs[b], shape_of);
      if (!m) continue;
      m->blob = static_cast<int>(b);
      if (faces_ && !frame.color.empty()) refineWithFace(frame.color, *m);
      result_.measurements.push_back(*m);
      people_.setTo(255, labels_ == static_cast<int>(b) + 1);
    }
    associate(t, result_.measurements);
    background_.update(depth, people_);
  }
  have_time_ = true;
  last_time_ = t;
  choosePrimary(t);
  refreshViewer(t);

  result_.tracks.clear();
  for (const Track& tr : tracks_) {
    HeadTrack h;
    h.id = tr.id;
    h.confirmed = tr.confirmed;
    h.eye = tr.filter.position();
    h.velocity = tr.filter.velocity();
    h.confidence = tr.confidence;
    h.hits = tr.hits;
    h.last_seen = tr.last_seen;
    h.head_radius = tr.shape.radius;
    h.head_breadth_ratio = tr.shape.breadth;
    h.shape_frames = tr.shape.frames;
    result_.tracks.push_back(h);
  }
  result_.primary_id = primary_id_;
  result_.viewer = viewer(t + fromSeconds(options_.viewer.display_latency));
  return result_;
}

}  // namespace air::tracking
