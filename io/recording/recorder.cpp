#include "recording/recorder.hpp"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <system_error>
#include <vector>

#include "geometry/errors.hpp"

namespace air::rec {

namespace fs = std::filesystem;

namespace {

std::string exact(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::ofstream openText(const fs::path& path, const std::string& header) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw FileError(path.string(), "", "cannot be written");
  f << header;
  return f;
}

void closeText(std::ofstream& f, const fs::path& path) {
  f.close();
  if (!f) throw FileError(path.string(), "", "cannot be written (disk full?)");
}

void writePng(const fs::path& path, const cv::Mat& image, int compression) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image, {cv::IMWRITE_PNG_COMPRESSION, compression});
  } catch (const cv::Exception& e) {
    throw FileError(path.string(), "", std::string("cannot be written: ") + e.err);
  }
  if (!ok) throw FileError(path.string(), "", "cannot be written");
}

void removePath(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
  if (ec) throw FileError(p.string(), "", "cannot be removed: " + ec.message());
}

}  // namespace

struct Recorder::CameraWriter {
  CameraEntry entry;
  fs::path dir;
  std::ofstream rgb, depth, frames;
  std::optional<Timestamp> last_depth, last_color;
};

struct Recorder::MotorWriter {
  fs::path path;
  std::ofstream file;
  std::size_t count = 0;
  std::optional<Timestamp> last;
};

Recorder::Recorder(std::string folder, RecorderOptions options)
    : folder_(std::move(folder)), options_(std::move(options)) {
  if (options_.png_compression < 0 || options_.png_compression > 9)
    throw InvalidInput("png_compression must be 0-9");
  const fs::path dir(folder_);
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw FileError(folder_, "", "exists and is not a folder");
    if (!fs::is_empty(dir, ec)) {
      if (!options_.overwrite)
        throw FileError(folder_, "", "is not empty: choose a new folder or overwrite it (--force)");
      // The manifest goes first, so an interrupted rewrite never looks like a finished recording.
      removePath(dir / "manifest.yaml");
      removePath(dir / "manifest.yaml.tmp");
      removePath(dir / "motors.txt");
      removePath(dir / "rig.yaml");
    }
  }
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw FileError(folder_, "", "cannot be created: " + ec.message());
}

Recorder::~Recorder() = default;

void Recorder::requireOpen() const {
  if (finished_) throw InvalidInput("recording " + folder_ + " is already finished");
}

Recorder::CameraWriter& Recorder::camera(const std::string& name) {
  const auto it = cameras_.find(name);
  if (it == cameras_.end())
    throw InvalidInput("recording " + folder_ + " has no camera '" + name + "'");
  return *it->second;
}

void Recorder::addCamera(const std::string& name, const std::string& source,
                         const RgbdIntrinsics& intrinsics) {
  requireOpen();
  if (!isValidCameraName(name))
    throw InvalidInput("'" + name + "' is not a camera name (1-64 of A-Z a-z 0-9 _ -)");
  if (cameras_.count(name)) throw InvalidInput("camera '" + name + "' is added twice");
  if (name == "manifest.yaml" || name == "motors.txt" || name == "rig.yaml")
    throw InvalidInput("'" + name + "' is reserved");
  for (const auto* cam : {&intrinsics.depth, &intrinsics.color}) {
    const std::string why = cam->invalidReason();
    if (!why.empty()) throw InvalidInput("camera '" + name + "': intrinsics: " + why);
  }
  auto w = std::make_unique<CameraWriter>();
  w->entry.name = name;
  w->entry.source = source;
  w->entry.intrinsics = intrinsics;
  w->dir = fs::path(folder_) / name;
  removePath(w->dir);  // a stale camera folder (only there with overwrite)
  std::error_code ec;
  fs::create_directories(w->dir / "rgb", ec);
  fs::create_directories(w->dir / "depth", ec);
  if (ec) throw FileError(w->dir.string(), "", "cannot be created: " + ec.message());
  w->rgb = openText(w->dir / "rgb.txt", "# color images of camera '" + name +
                                            "' (8-bit BGR PNG)\n"
                                            "# timestamp filename\n");
  w->depth =
      openText(w->dir / "depth.txt", "# depth maps of camera '" + name +
                                         "' (16-bit PNG, 5000 per metre, 0 = no measurement)\n"
                                         "# timestamp filename\n");
  w->frames = openText(w->dir / "frames.txt",
                       "# frames of camera '" + name +
                           "': which depth and color image belong together\n"
                           "# sequence depth_time_ns color_time_ns  (- = no such image)\n");
  cameras_.emplace(name, std::move(w));
  camera_order_.push_back(name);
}

void Recorder::write(const std::string& name, const RgbdFrame& frame) {
  requireOpen();
  CameraWriter& w = camera(name);
  const RgbdIntrinsics& in = w.entry.intrinsics;
  const bool has_depth = !frame.depth.empty();
  const bool has_color = !frame.color.empty();
  const std::string what = "camera '" + name + "' frame " + std::to_string(frame.sequence);
  if (has_depth) {
    if (frame.depth.type() != CV_32FC1) throw InvalidInput(what + ": depth must be CV_32FC1");
    if (frame.depth.size() != in.depth.size())
      throw InvalidInput(what + ": depth size differs from the depth intrinsics");
    if (w.last_depth && frame.depth_time <= *w.last_depth)
      throw InvalidInput(what + ": depth time does not increase");
  }
  if (has_color) {
    if (frame.color.type() != CV_8UC3) throw InvalidInput(what + ": color must be CV_8UC3");
    if (frame.color.size() != in.color.size())
      throw InvalidInput(what + ": color size differs from the color intrinsics");
    if (w.last_color && frame.color_time <= *w.last_color)
      throw InvalidInput(what + ": color time does not increase");
  }
  std::string depth_col = "-";
  std::string color_col = "-";
  if (has_depth) {
    const std::string t = formatTimestamp(frame.depth_time);
    const std::string file = "depth/" + t + ".png";
    writePng(w.dir / file, quantizeDepth(frame.depth), options_.png_compression);
    w.depth << t << ' ' << file << '\n';
    w.last_depth = frame.depth_time;
    ++w.entry.depth_frames;
    depth_col = std::to_string(frame.depth_time);
  }
  if (has_color) {
    const std::string t = formatTimestamp(frame.color_time);
    const std::string file = "rgb/" + t + ".png";
    writePng(w.dir / file, frame.color, options_.png_compression);
    w.rgb << t << ' ' << file << '\n';
    w.last_color = frame.color_time;
    ++w.entry.color_frames;
    color_col = std::to_string(frame.color_time);
  }
  w.frames << frame.sequence << ' ' << depth_col << ' ' << color_col << '\n';
  ++w.entry.frames;
}

void Recorder::writeMotors(const MotorReading& reading) {
  requireOpen();
  if (!motors_) {
    motors_ = std::make_unique<MotorWriter>();
    motors_->path = fs::path(folder_) / "motors.txt";
    motors_->file = openText(
        motors_->path,
        "# AIR motor readings: what the pan/tilt drive was commanded (hobby servos report no\n"
        "# position; the calibrated motor model in rig.yaml maps these to true angles).\n"
        "# columns: timestamp pan_rad tilt_rad moving\n"
        "#   timestamp: seconds on the rig's steady clock, nine decimals (exact nanoseconds)\n"
        "#   pan_rad, tilt_rad: commanded angles, radians\n"
        "#   moving: 1 while the drive is still travelling towards its last command, else 0\n");
  }
  if (motors_->last && reading.time < *motors_->last)
    throw InvalidInput("motor reading times must not decrease (recording " + folder_ + ")");
  motors_->file << formatTimestamp(reading.time) << ' ' << exact(reading.pan) << ' '
                << exact(reading.tilt) << ' ' << (reading.moving ? 1 : 0) << '\n';
  motors_->last = reading.time;
  ++motors_->count;
}

void Recorder::saveRig(const RigCalibration& rig) {
  requireOpen();
  rig.save((fs::path(folder_) / "rig.yaml").string());
  rig_file_ = "rig.yaml";
}

void Recorder::copyRig(const std::string& rig_yaml) {
  requireOpen();
  const fs::path target = fs::path(folder_) / "rig.yaml";
  std::error_code ec;
  fs::copy_file(rig_yaml, target, fs::copy_options::overwrite_existing, ec);
  if (ec)
    throw FileError(rig_yaml, "", "cannot be copied to " + target.string() + ": " + ec.message());
  rig_file_ = "rig.yaml";
}

Manifest Recorder::finish() {
  requireOpen();
  Manifest m;
  m.creator = options_.creator;
  m.description = options_.description;
  m.rig_file = rig_file_;
  for (const std::string& name : camera_order_) {
    CameraWriter& w = *cameras_.at(name);
    closeText(w.rgb, w.dir / "rgb.txt");
    closeText(w.depth, w.dir / "depth.txt");
    closeText(w.frames, w.dir / "frames.txt");
    m.cameras.push_back(w.entry);
  }
  if (motors_) {
    closeText(motors_->file, motors_->path);
    m.motors_file = "motors.txt";
    m.motor_readings = motors_->count;
  }
  m.save((fs::path(folder_) / "manifest.yaml").string());
  finished_ = true;
  return m;
}

}  // namespace air::rec
