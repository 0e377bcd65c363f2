#include "recording/player.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <system_error>

#include "geometry/errors.hpp"

namespace air::rec {

namespace fs = std::filesystem;

namespace {

struct Line {
  int number = 0;  ///< 1-based line in the file
  std::vector<std::string> tokens;
};

std::string lineField(int number) {
  return "line " + std::to_string(number);
}

// Non-comment, non-blank lines split at white space.
std::vector<Line> readTable(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw FileError(path.string(), "", "missing or unreadable");
  std::vector<Line> lines;
  std::string text;
  int number = 0;
  while (std::getline(f, text)) {
    ++number;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const auto first = text.find_first_not_of(" \t");
    if (first == std::string::npos || text[first] == '#') continue;
    std::istringstream in(text);
    Line l;
    l.number = number;
    for (std::string tok; in >> tok;) l.tokens.push_back(tok);
    lines.push_back(std::move(l));
  }
  return lines;
}

bool isSafeRelative(const std::string& p) {
  const fs::path path(p);
  if (p.empty() || path.is_absolute()) return false;
  for (const auto& part : path)
    if (part == "..") return false;
  return true;
}

struct ImageEntry {
  Timestamp time;
  std::string file;
  int line;
};

// rgb.txt / depth.txt: "<timestamp> <file>", every file present, times increasing.
std::vector<ImageEntry> readImageList(const fs::path& dir, const std::string& name) {
  const fs::path path = dir / name;
  std::vector<ImageEntry> out;
  for (const Line& l : readTable(path)) {
    const std::string field = lineField(l.number);
    if (l.tokens.size() < 2) throw FileError(path.string(), field, "must be '<timestamp> <file>'");
    const auto t = parseTimestamp(l.tokens[0]);
    if (!t)
      throw FileError(path.string(), field,
                      "timestamp '" + l.tokens[0] + "' is not seconds with up to 9 decimals");
    if (!out.empty() && *t <= out.back().time)
      throw FileError(path.string(), field, "timestamps must increase");
    const std::string& file = l.tokens[1];
    if (!isSafeRelative(file))
      throw FileError(path.string(), field, "'" + file + "' must be a path inside " + dir.string());
    std::error_code ec;
    if (!fs::is_regular_file(dir / file, ec))
      throw FileError(path.string(), field, "lists " + file + ", which is missing");
    out.push_back({*t, file, l.number});
  }
  return out;
}

std::optional<Timestamp> parseNanos(const std::string& tok, bool& ok) {
  ok = true;
  if (tok == "-") return std::nullopt;
  Timestamp v = 0;
  const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  ok = res.ec == std::errc() && res.ptr == tok.data() + tok.size();
  return v;
}

std::vector<FrameIndex> readCamera(const std::string& manifest_path, std::size_t index,
                                   const CameraEntry& cam, const fs::path& dir) {
  const std::string prefix = "cameras[" + std::to_string(index) + "].";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw FileError(manifest_path, prefix + "name",
                    "the folder of camera '" + cam.name + "' (" + dir.string() + ") is missing");
  const std::vector<ImageEntry> depth = readImageList(dir, "depth.txt");
  const std::vector<ImageEntry> color = readImageList(dir, "rgb.txt");
  const fs::path frames_path = dir / "frames.txt";
  std::vector<FrameIndex> frames;
  std::size_t next_depth = 0, next_color = 0;
  for (const Line& l : readTable(frames_path)) {
    const std::string field = lineField(l.number);
    if (l.tokens.size() != 3)
      throw FileError(frames_path.string(), field,
                      "must be '<sequence> <depth time ns|-> <color time ns|->'");
    FrameIndex f;
    const auto res =
        std::from_chars(l.tokens[0].data(), l.tokens[0].data() + l.tokens[0].size(), f.sequence);
    if (res.ec != std::errc() || res.ptr != l.tokens[0].data() + l.tokens[0].size())
      throw FileError(frames_path.string(), field, "sequence '" + l.tokens[0] + "' is not a count");
    bool ok = true;
    f.depth_time = parseNanos(l.tokens[1], ok);
    if (!ok) throw FileError(frames_path.string(), field, "depth time must be ns or -");
    f.color_time = parseNanos(l.tokens[2], ok);
    if (!ok) throw FileError(frames_path.string(), field, "color time must be ns or -");
    // Each frame takes the next entry of its list; the times must agree exactly.
    const auto take = [&](const std::optional<Timestamp>& t, const std::vector<ImageEntry>& list,
                          std::size_t& next, const char* list_name, std::string& file) {
      if (!t) return;
      if (next >= list.size() || list[next].time != *t)
        throw FileError(
            frames_path.string(), field,
            std::string("time ") + std::to_string(*t) + " ns has no matching line in " + list_name);
      file = list[next++].file;
    };
    take(f.depth_time, depth, next_depth, "depth.txt", f.depth_file);
    take(f.color_time, color, next_color, "rgb.txt", f.color_file);
    frames.push_back(std::move(f));
  }
  if (next_depth != depth.size())
    throw FileError((dir / "depth.txt").string(), lineField(depth[next_depth].line),
                    "no frame of frames.txt uses this image");
  if (next_color != color.size())
    throw FileError((dir / "rgb.txt").string(), lineField(color[next_color].line),
                    "no frame of frames.txt uses this image");
  const auto count = [&](const char* key, std::size_t manifest_value, std::size_t actual,
                         const char* what) {
    if (manifest_value != actual)
      throw FileError(manifest_path, prefix + key,
                      "says " + std::to_string(manifest_value) + ", but " + what + " lists " +
                          std::to_string(actual) + " (incomplete recording?)");
  };
  count("frames", cam.frames, frames.size(), "frames.txt");
  count("depth_frames", cam.depth_frames, depth.size(), "depth.txt");
  count("color_frames", cam.color_frames, color.size(), "rgb.txt");
  return frames;
}

std::vector<MotorReading> readMotors(const fs::path& path) {
  std::vector<MotorReading> out;
  for (const Line& l : readTable(path)) {
    const std::string field = lineField(l.number);
    if (l.tokens.size() != 4)
      throw FileError(path.string(), field, "must be '<timestamp> <pan_rad> <tilt_rad> <moving>'");
    MotorReading r;
    const auto t = parseTimestamp(l.tokens[0]);
    if (!t) throw FileError(path.string(), field, "timestamp '" + l.tokens[0] + "' is not seconds");
    r.time = *t;
    for (int k = 1; k <= 2; ++k) {
      const std::string& tok = l.tokens[static_cast<std::size_t>(k)];
      double v = 0.0;
      const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), v);
      if (res.ec != std::errc() || res.ptr != tok.data() + tok.size() || !std::isfinite(v))
        throw FileError(path.string(), field,
                        std::string(k == 1 ? "pan" : "tilt") + " '" + tok + "' is not a number");
      (k == 1 ? r.pan : r.tilt) = v;
    }
    if (l.tokens[3] != "0" && l.tokens[3] != "1")
      throw FileError(path.string(), field, "moving must be 0 or 1");
    r.moving = l.tokens[3] == "1";
    if (!out.empty() && r.time < out.back().time)
      throw FileError(path.string(), field, "timestamps must not decrease");
    out.push_back(r);
  }
  return out;
}

class PlaybackSource final : public RgbdSource {
 public:
  PlaybackSource(std::string name, fs::path dir, RgbdIntrinsics intrinsics,
                 const std::vector<FrameIndex>& frames)
      : name_(std::move(name)),
        dir_(std::move(dir)),
        intrinsics_(std::move(intrinsics)),
        frames_(frames) {}

  std::string name() const override { return name_; }
  RgbdIntrinsics intrinsics() const override { return intrinsics_; }

  std::optional<RgbdFrame> grab() override {
    if (next_ >= frames_.size()) return std::nullopt;
    const FrameIndex& f = frames_[next_++];
    RgbdFrame frame;
    frame.sequence = f.sequence;
    if (f.depth_time) {
      frame.depth_time = *f.depth_time;
      frame.depth = dequantizeDepth(
          read(f.depth_file, CV_16UC1, intrinsics_.depth.size(), "a 16-bit single-channel PNG"));
    }
    if (f.color_time) {
      frame.color_time = *f.color_time;
      frame.color = read(f.color_file, CV_8UC3, intrinsics_.color.size(), "an 8-bit BGR PNG");
    }
    return frame;
  }

 private:
  cv::Mat read(const std::string& file, int type, cv::Size size, const char* what) const {
    const std::string path = (dir_ / file).string();
    cv::Mat m;
    try {
      m = cv::imread(path, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
      throw FileError(path, "", std::string("cannot be decoded: ") + e.err);
    }
    if (m.empty()) throw FileError(path, "", "missing or not an image");
    if (m.type() != type || m.size() != size)
      throw FileError(path, "",
                      std::string("must be ") + what + " of " + std::to_string(size.width) + "x" +
                          std::to_string(size.height));
    return m;
  }

  std::string name_;
  fs::path dir_;
  RgbdIntrinsics intrinsics_;
  std::vector<FrameIndex> frames_;
  std::size_t next_ = 0;
};

}  // namespace

Player::Player(std::string folder) : folder_(std::move(folder)) {
  const fs::path dir(folder_);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw FileError(folder_, "", "is not a folder");
  const std::string manifest_path = (dir / "manifest.yaml").string();
  manifest_ = Manifest::load(manifest_path);
  for (std::size_t i = 0; i < manifest_.cameras.size(); ++i) {
    const CameraEntry& cam = manifest_.cameras[i];
    frames_.push_back(readCamera(manifest_path, i, cam, dir / cam.name));
  }
  if (!manifest_.motors_file.empty()) {
    if (!isSafeRelative(manifest_.motors_file))
      throw FileError(manifest_path, "motors.file", "must be a path inside the recording");
    motors_ = readMotors(dir / manifest_.motors_file);
    if (motors_.size() != manifest_.motor_readings)
      throw FileError(manifest_path, "motors.readings",
                      "says " + std::to_string(manifest_.motor_readings) + ", but " +
                          manifest_.motors_file + " holds " + std::to_string(motors_.size()));
  }
  if (!manifest_.rig_file.empty()) {
    if (!isSafeRelative(manifest_.rig_file))
      throw FileError(manifest_path, "rig", "must be a path inside the recording");
    rig_ = RigCalibration::load(rigPath());
  }
}

Player::~Player() = default;
Player::Player(Player&&) noexcept = default;
Player& Player::operator=(Player&&) noexcept = default;

std::vector<std::string> Player::cameraNames() const {
  std::vector<std::string> names;
  for (const CameraEntry& c : manifest_.cameras) names.push_back(c.name);
  return names;
}

const std::vector<FrameIndex>& Player::frames(const std::string& name) const {
  for (std::size_t i = 0; i < manifest_.cameras.size(); ++i)
    if (manifest_.cameras[i].name == name) return frames_[i];
  std::string known;
  for (const CameraEntry& c : manifest_.cameras) known += (known.empty() ? "" : ", ") + c.name;
  throw FileError((fs::path(folder_) / "manifest.yaml").string(), "cameras",
                  "no camera named '" + name + "' (has: " + (known.empty() ? "none" : known) + ")");
}

std::unique_ptr<RgbdSource> Player::camera(const std::string& name) const {
  const std::vector<FrameIndex>& f = frames(name);
  const CameraEntry& cam = *manifest_.findCamera(name);
  return std::make_unique<PlaybackSource>(
      "recording " + folder_ + " camera " + name + " (recorded from " + cam.source + ")",
      fs::path(folder_) / name, cam.intrinsics, f);
}

std::optional<MotorReading> Player::motorsAt(Timestamp t) const {
  if (motors_.empty()) return std::nullopt;
  const auto after =
      std::upper_bound(motors_.begin(), motors_.end(), t,
                       [](Timestamp v, const MotorReading& r) { return v < r.time; });
  MotorReading r;
  if (after == motors_.begin()) {
    r = motors_.front();
  } else if (after == motors_.end()) {
    r = motors_.back();
  } else {
    const MotorReading& a = *(after - 1);
    const MotorReading& b = *after;
    const double alpha = static_cast<double>(t - a.time) / static_cast<double>(b.time - a.time);
    r.pan = a.pan + alpha * (b.pan - a.pan);
    r.tilt = a.tilt + alpha * (b.tilt - a.tilt);
    r.moving = a.moving || b.moving;
  }
  r.time = t;
  return r;
}

std::string Player::rigPath() const {
  if (manifest_.rig_file.empty()) return {};
  return (fs::path(folder_) / manifest_.rig_file).string();
}

}  // namespace air::rec
