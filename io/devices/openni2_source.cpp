#include "devices/openni2_source.hpp"

#include <OpenNI.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "devices/device_clock.hpp"
#include "geometry/errors.hpp"

namespace air::dev {

namespace {

namespace fs = std::filesystem;

// Whether OpenNI's recorder, started on its own thread, has written the "data begins" record of
// `streams` streams to `oni_path` (it does so, then sets the flag that lets frames in; the few
// instructions between are covered by a millisecond's grace, and by the frame period or more a
// stream takes to send its first frame after it starts). The file is a 24-byte header and
// then records, each a 28-byte header (magic "NIR\0", type, node, fields size counting the
// header, payload size, undo position) and its fields and payload (OpenNI's OniDataRecords).
bool oniRecorderStarted(const std::string& oni_path, int streams,
                        std::chrono::steady_clock::duration timeout) {
  constexpr std::uint32_t kRecordMagic = 0x0052494E;
  constexpr std::uint32_t kNodeDataBegin = 0x08;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::uint64_t pos = 24;
  int begun = 0;
  for (;;) {
    std::ifstream in(oni_path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(pos));
    std::uint32_t header[5] = {};
    while (in.read(reinterpret_cast<char*>(header), sizeof(header))) {
      if (header[0] != kRecordMagic || header[3] < 28) break;  // not (yet) a whole header
      if (header[1] == kNodeDataBegin) ++begun;
      pos += std::uint64_t{header[3]} + header[4];
      in.seekg(static_cast<std::streamoff>(pos));
    }
    if (begun >= streams) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// OpenNI's library-wide state: initialize() counts, shutdown() uncounts (OpenNI 2.2).
class OpenNiLibrary {
 public:
  OpenNiLibrary() {
    if (openni::OpenNI::initialize() != openni::STATUS_OK)
      throw DeviceError(std::string("OpenNI2 cannot start: ") + openni::OpenNI::getExtendedError());
  }
  ~OpenNiLibrary() { openni::OpenNI::shutdown(); }
  OpenNiLibrary(const OpenNiLibrary&) = delete;
  OpenNiLibrary& operator=(const OpenNiLibrary&) = delete;
};

std::string lastError() {
  std::string e = openni::OpenNI::getExtendedError();
  while (!e.empty() && (e.back() == '\n' || e.back() == ' ' || e.back() == '\t')) e.pop_back();
  while (!e.empty() && (e.front() == '\n' || e.front() == ' ' || e.front() == '\t')) e.erase(0, 1);
  for (char& c : e)
    if (c == '\n' || c == '\t') c = ' ';
  return e.empty() ? std::string("no detail from OpenNI") : e;
}

bool isDepthMm(openni::PixelFormat f) {
  return f == openni::PIXEL_FORMAT_DEPTH_1_MM || f == openni::PIXEL_FORMAT_DEPTH_100_UM;
}

bool isUsableColor(openni::PixelFormat f) {
  return f == openni::PIXEL_FORMAT_RGB888 || f == openni::PIXEL_FORMAT_YUV422 ||
         f == openni::PIXEL_FORMAT_YUYV || f == openni::PIXEL_FORMAT_GRAY8 ||
         f == openni::PIXEL_FORMAT_JPEG;
}

// The supported mode of a usable format closest to the request (resolution first, then fps).
std::optional<openni::VideoMode> closestMode(const openni::SensorInfo& info, bool depth, int w,
                                             int h, int fps) {
  const openni::Array<openni::VideoMode>& modes = info.getSupportedVideoModes();
  std::optional<openni::VideoMode> best;
  double best_cost = 0.0;
  for (int i = 0; i < modes.getSize(); ++i) {
    const openni::VideoMode& m = modes[i];
    const openni::PixelFormat f = m.getPixelFormat();
    if (depth ? !isDepthMm(f) : !isUsableColor(f)) continue;
    double cost = std::abs(m.getResolutionX() * m.getResolutionY() - w * h) * 10.0 +
                  std::abs(m.getFps() - fps);
    // Prefer millimetres and RGB (no conversion, the sharpest color) among equals.
    if (f == openni::PIXEL_FORMAT_DEPTH_100_UM || (!depth && f != openni::PIXEL_FORMAT_RGB888))
      cost += 0.5;
    if (!best || cost < best_cost) {
      best = m;
      best_cost = cost;
    }
  }
  return best;
}

PinholeCamera cameraFromFov(int w, int h, float hfov, float vfov) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  c.fx = 0.5 * w / std::tan(0.5 * static_cast<double>(hfov));
  c.fy = 0.5 * h / std::tan(0.5 * static_cast<double>(vfov));
  c.cx = 0.5 * w;
  c.cy = 0.5 * h;
  return c;
}

// `cam` for an image of w x h: unchanged, or scaled by a uniform factor; else nullopt.
std::optional<PinholeCamera> fitTo(const PinholeCamera& cam, int w, int h) {
  if (cam.width == w && cam.height == h) return cam;
  if (cam.width <= 0 || cam.height <= 0) return std::nullopt;
  const double s = static_cast<double>(w) / cam.width;
  if (std::abs(s * cam.height - h) > 0.5) return std::nullopt;
  PinholeCamera c = cam.scaled(s);
  c.width = w;
  c.height = h;
  return c;
}

}  // namespace

OpenNi2Session::OpenNi2Session() {
  if (openni::OpenNI::initialize() != openni::STATUS_OK)
    throw DeviceError(std::string("OpenNI2 cannot start: ") + openni::OpenNI::getExtendedError());
}

OpenNi2Session::~OpenNi2Session() {
  openni::OpenNI::shutdown();
}

std::string OpenNi2Options::invalidReason() const {
  if (depth_width <= 0 || depth_height <= 0) return "depth_width/depth_height: must be positive";
  if (color_width <= 0 || color_height <= 0) return "color_width/color_height: must be positive";
  if (fps <= 0 || fps > 1000) return "fps: must be in 1-1000";
  if (!(frame_timeout > 0.0) || frame_timeout > 600.0) return "frame_timeout: must be in (0, 600]";
  return "";
}

const Clock& OpenNi2Source::steadyClock() {
  static const SteadyClock clock;
  return clock;
}

struct OpenNi2Source::Impl : openni::OpenNI::DeviceDisconnectedListener,
                             openni::OpenNI::DeviceStateChangedListener {
  OpenNi2Options options;
  const Clock& clock;
  std::unique_ptr<OpenNiLibrary> library;
  openni::Device device;
  openni::VideoStream depth;
  openni::VideoStream color;
  bool has_color = false;
  bool registered = false;
  bool synced = false;
  bool file = false;
  bool depth_mirrored = false;  // mirroring stayed on: undone in software
  bool color_mirrored = false;
  std::string uri;
  std::string display_name;
  RgbdIntrinsics intr;
  std::string intr_source;
  openni::PlaybackControl* playback = nullptr;
  int file_frames[2] = {0, 0};
  int frames_read[2] = {0, 0};
  DeviceClockMapper device_clock;        // one device clock stamps both streams
  std::optional<Timestamp> file_offset;  // steady minus recorded time (ns), for files
  std::atomic<bool> unplugged{false};
  std::atomic<bool> at_eof{false};
  std::uint64_t sequence = 0;
  std::uint64_t dropped_color = 0;
  std::uint64_t last_depth_device_time = 0;
  struct Pending {
    cv::Mat image;
    std::uint64_t device_time = 0;
    Timestamp time = 0;
  };
  std::deque<Pending> depth_queue;      // depth frames waiting for their color frame
  std::optional<Pending> latest_color;  // the newest color frame not yet paired
  std::deque<std::pair<RgbdFrame, std::uint64_t>> ready;  // paired frames and depth stamps
  std::uint64_t half_period_us = 16666;
  openni::Recorder recorder;
  // OpenNI's Dummy device cannot stop and start its streams again safely: its stream threads set
  // their own run flag (a stop soon after a start does not hold, and a thread may go on past the
  // library's unloading). Its recordings cannot be played back anyway (no cropping property), so
  // it records with its streams running, as OpenNI's recorder alone does (endRecording() says how
  // it is ended then).
  bool restartable = true;
  bool listening = false;

  Impl(OpenNi2Options o, const Clock& c) : options(std::move(o)), clock(c) {}

  void onDeviceDisconnected(const openni::DeviceInfo* info) override {
    if (info != nullptr && uri == info->getUri()) unplugged = true;
  }
  void onDeviceStateChanged(const openni::DeviceInfo* info, openni::DeviceState state) override {
    if (info == nullptr || uri != info->getUri()) return;
    if (state == openni::DEVICE_STATE_EOF) at_eof = true;
    if (state == openni::DEVICE_STATE_ERROR && !file) unplugged = true;
  }

  void open();
  void openStream(openni::VideoStream& s, openni::SensorType type, bool is_depth);
  void chooseIntrinsics();
  void close();
  Pending convert(openni::VideoFrameRef& f, bool is_depth);
  void emit(Pending& depth_frame, std::optional<Pending> color_frame);
  void pair(bool flush);
  std::optional<RgbdFrame> grab();
  void stopStreams();
  std::string startStreams();  // what failed, or ""
  void endRecording();
};

void OpenNi2Source::Impl::openStream(openni::VideoStream& s, openni::SensorType type,
                                     bool is_depth) {
  const char* what = is_depth ? "depth" : "color";
  if (s.create(device, type) != openni::STATUS_OK)
    throw DeviceError(display_name + ": cannot open its " + what + " stream: " + lastError());
  if (!file) {
    const openni::SensorInfo& info = s.getSensorInfo();
    const auto mode =
        is_depth ? closestMode(info, true, options.depth_width, options.depth_height, options.fps)
                 : closestMode(info, false, options.color_width, options.color_height, options.fps);
    // Drivers with one fixed mode (OpenNI's Dummy) refuse to set it: the current one is kept.
    if (mode) s.setVideoMode(*mode);
  }
  const openni::VideoMode m = s.getVideoMode();
  if (is_depth ? !isDepthMm(m.getPixelFormat()) : !isUsableColor(m.getPixelFormat()))
    throw DeviceError(display_name + ": its " + what + " stream offers no usable pixel format (" +
                      std::to_string(m.getPixelFormat()) + ")");
  if (!file && s.setMirroringEnabled(false) != openni::STATUS_OK && s.getMirroringEnabled())
    (is_depth ? depth_mirrored : color_mirrored) = true;
  if (file && s.getMirroringEnabled()) (is_depth ? depth_mirrored : color_mirrored) = true;
  if (file) {
    // OpenNI's player drops every frame of a stream whose recording lacks the cropping property
    // (drivers that do not report it, such as OpenNI's Dummy device, record none).
    OniCropping cropping{};
    if (s.getProperty<OniCropping>(openni::STREAM_PROPERTY_CROPPING, &cropping) !=
        openni::STATUS_OK)
      throw DeviceError(options.uri + ": its " + what +
                        " stream was recorded without the cropping property, and OpenNI's "
                        "player delivers no frames from such a stream (recordings of OpenNI's "
                        "Dummy device are like that)");
  }
}

void OpenNi2Source::Impl::chooseIntrinsics() {
  const openni::VideoMode dm = depth.getVideoMode();
  const int dw = dm.getResolutionX();
  const int dh = dm.getResolutionY();
  int cw = dw;
  int ch = dh;
  if (has_color) {
    cw = color.getVideoMode().getResolutionX();
    ch = color.getVideoMode().getResolutionY();
  }
  if (options.intrinsics) {
    const auto d = fitTo(options.intrinsics->depth, dw, dh);
    const auto c = fitTo(options.intrinsics->color, cw, ch);
    if (!d || (has_color && !c))
      throw DeviceError(display_name + ": rig.yaml's intrinsics are for " +
                        std::to_string(options.intrinsics->depth.width) + "x" +
                        std::to_string(options.intrinsics->depth.height) +
                        " depth, the device streams " + std::to_string(dw) + "x" +
                        std::to_string(dh));
    intr.depth = *d;
    intr.color = c ? *c : *d;
    intr.color_from_depth =
        registered ? Eigen::Isometry3d::Identity() : options.intrinsics->color_from_depth;
    if (registered) intr.depth = *fitTo(intr.color, dw, dh);
    intr_source = "rig.yaml";
    return;
  }
  const float dh_fov = depth.getHorizontalFieldOfView();
  const float dv_fov = depth.getVerticalFieldOfView();
  const bool depth_fov_ok = std::isfinite(dh_fov) && dh_fov > 0.0f && std::isfinite(dv_fov) &&
                            dv_fov > 0.0f && dh_fov < 3.1f && dv_fov < 3.1f;
  if (!depth_fov_ok)
    throw DeviceError(display_name +
                      " reports no field of view: give its intrinsics in rig.yaml (front/rear "
                      "depth and color cameras)");
  intr.depth = cameraFromFov(dw, dh, dh_fov, dv_fov);
  intr.color = intr.depth;
  if (has_color) {
    const float chf = color.getHorizontalFieldOfView();
    const float cvf = color.getVerticalFieldOfView();
    if (std::isfinite(chf) && chf > 0.0f && std::isfinite(cvf) && cvf > 0.0f)
      intr.color = cameraFromFov(cw, ch, chf, cvf);
    else
      intr.color = fitTo(intr.depth, cw, ch).value_or(intr.depth);
  }
  // Registered depth is seen through the color camera.
  if (registered) {
    if (auto d = fitTo(intr.color, dw, dh)) intr.depth = *d;
  }
  intr.color_from_depth = Eigen::Isometry3d::Identity();
  intr_source = "device field of view";
}

void OpenNi2Source::Impl::open() {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("OpenNi2Options." + why);
  library = std::make_unique<OpenNiLibrary>();
  const std::string& want = options.uri;
  file = !want.empty() && fs::path(want).extension() == ".oni";
  if (file && !fs::is_regular_file(want)) throw DeviceError(want + ": no such .oni recording");
  display_name = want.empty() ? std::string("OpenNI2 device") : want;
  if (device.open(want.empty() ? openni::ANY_DEVICE : want.c_str()) != openni::STATUS_OK) {
    const std::string e = lastError();
    if (want.empty())
      throw DeviceError("no OpenNI2 camera found (" + e +
                        "): is it plugged in, and are AIR's udev rules installed? `air doctor` "
                        "checks both");
    throw DeviceError(want + ": OpenNI2 cannot open it (" + e + ")");
  }
  const openni::DeviceInfo& info = device.getDeviceInfo();
  uri = info.getUri();
  file = device.isFile();
  restartable = uri != "Dummy" && uri != "Oz" && uri != "PingPong";  // the Dummy driver's names
  display_name = std::string("OpenNI2 ") + (file ? "recording " : "") + info.getVendor() +
                 (std::string(info.getName()).empty() ? "" : std::string(" ") + info.getName()) +
                 " (" + uri + ")";
  openni::OpenNI::addDeviceDisconnectedListener(this);
  openni::OpenNI::addDeviceStateChangedListener(this);
  listening = true;
  if (file) {
    playback = device.getPlaybackControl();
    if (playback != nullptr) {
      playback->setRepeatEnabled(false);
      playback->setSpeed(options.playback_realtime ? 1.0f : -1.0f);
    }
  }
  if (!device.hasSensor(openni::SENSOR_DEPTH))
    throw DeviceError(display_name + " has no depth sensor");
  has_color = options.color && device.hasSensor(openni::SENSOR_COLOR);
  openStream(depth, openni::SENSOR_DEPTH, true);
  if (has_color) openStream(color, openni::SENSOR_COLOR, false);
  if (!file && has_color && options.register_depth &&
      device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR))
    registered = device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) ==
                 openni::STATUS_OK;
  if (file)
    registered = device.getImageRegistrationMode() == openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR;
  if (!file && has_color && options.frame_sync)
    synced = device.setDepthColorSyncEnabled(true) == openni::STATUS_OK;
  chooseIntrinsics();
  if (file && playback != nullptr) {
    file_frames[0] = playback->getNumberOfFrames(depth);
    if (has_color) file_frames[1] = playback->getNumberOfFrames(color);
  }
  if (depth.start() != openni::STATUS_OK)
    throw DeviceError(display_name + ": depth stream does not start: " + lastError());
  if (has_color && color.start() != openni::STATUS_OK)
    throw DeviceError(display_name + ": color stream does not start: " + lastError());
}

void OpenNi2Source::Impl::close() {
  endRecording();  // the streams stop before the recorder goes
  if (depth.isValid()) depth.stop();
  if (color.isValid()) color.stop();
  // Some drivers (OpenNI's Dummy) stop a stream without joining its thread, which may still
  // deliver a frame: give it a few frame periods before the stream is freed.
  if (depth.isValid() || color.isValid())
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::max(100, 3000 / std::max(1, options.fps))));
  if (depth.isValid()) depth.destroy();
  if (color.isValid()) color.destroy();
  if (listening) {
    openni::OpenNI::removeDeviceDisconnectedListener(this);
    openni::OpenNI::removeDeviceStateChangedListener(this);
    listening = false;
  }
  if (device.isValid()) device.close();
  library.reset();
}

OpenNi2Source::Impl::Pending OpenNi2Source::Impl::convert(openni::VideoFrameRef& f, bool is_depth) {
  Pending p;
  p.device_time = f.getTimestamp();
  const Timestamp arrival = clock.now();
  if (file) {
    // The recording's own spacing, on one offset for both streams.
    const auto recorded = static_cast<Timestamp>(p.device_time) * 1000;
    if (!file_offset) file_offset = arrival - recorded;
    p.time = recorded + *file_offset;
  } else {
    p.time = device_clock.map(p.device_time, arrival);
  }
  const int w = f.getWidth();
  const int h = f.getHeight();
  const auto* data = static_cast<const std::uint8_t*>(f.getData());
  const auto stride = static_cast<std::size_t>(f.getStrideInBytes());
  const openni::PixelFormat fmt = f.getVideoMode().getPixelFormat();
  if (is_depth) {
    const cv::Mat raw(h, w, CV_16UC1, const_cast<std::uint8_t*>(data), stride);
    raw.convertTo(p.image, CV_32FC1, fmt == openni::PIXEL_FORMAT_DEPTH_100_UM ? 1e-4 : 1e-3);
    if (depth_mirrored) cv::flip(p.image, p.image, 1);
    return p;
  }
  switch (fmt) {
    case openni::PIXEL_FORMAT_RGB888:
      cv::cvtColor(cv::Mat(h, w, CV_8UC3, const_cast<std::uint8_t*>(data), stride), p.image,
                   cv::COLOR_RGB2BGR);
      break;
    case openni::PIXEL_FORMAT_YUV422:  // OpenNI's YUV422 is UYVY
      cv::cvtColor(cv::Mat(h, w, CV_8UC2, const_cast<std::uint8_t*>(data), stride), p.image,
                   cv::COLOR_YUV2BGR_UYVY);
      break;
    case openni::PIXEL_FORMAT_YUYV:
      cv::cvtColor(cv::Mat(h, w, CV_8UC2, const_cast<std::uint8_t*>(data), stride), p.image,
                   cv::COLOR_YUV2BGR_YUYV);
      break;
    case openni::PIXEL_FORMAT_GRAY8:
      cv::cvtColor(cv::Mat(h, w, CV_8UC1, const_cast<std::uint8_t*>(data), stride), p.image,
                   cv::COLOR_GRAY2BGR);
      break;
    default: {  // JPEG
      const cv::Mat bytes(1, f.getDataSize(), CV_8UC1, const_cast<std::uint8_t*>(data));
      p.image = cv::imdecode(bytes, cv::IMREAD_COLOR);
      if (p.image.empty()) throw DeviceError(display_name + ": a JPEG color frame is corrupt");
    }
  }
  if (color_mirrored) cv::flip(p.image, p.image, 1);
  return p;
}

void OpenNi2Source::Impl::emit(Pending& d, std::optional<Pending> c) {
  RgbdFrame frame;
  frame.sequence = sequence++;
  frame.depth = d.image;
  frame.depth_time = d.time;
  frame.color_time = d.time;
  if (c) {
    frame.color = c->image;
    frame.color_time = c->time;
  }
  ready.emplace_back(std::move(frame), d.device_time);
}

// Pairs waiting depth frames with the color frame of the same device time (within half a
// period). A depth frame goes out alone when the color stream has moved past it, when too many
// wait (a color stream that stalled), or at the end of a recording (`flush`).
void OpenNi2Source::Impl::pair(bool flush) {
  while (!depth_queue.empty()) {
    Pending& d = depth_queue.front();
    const bool match = has_color && latest_color &&
                       latest_color->device_time + half_period_us >= d.device_time &&
                       latest_color->device_time <= d.device_time + half_period_us;
    if (has_color && latest_color && !match && latest_color->device_time < d.device_time) {
      latest_color.reset();  // older than every waiting depth frame: nothing will pair with it
      ++dropped_color;
      continue;
    }
    if (match) {
      emit(d, std::move(latest_color));
      latest_color.reset();
    } else if (!has_color || latest_color || flush || depth_queue.size() > 3) {
      // No color stream; or it moved past this frame (its color never came), stalled or ended.
      emit(d, std::nullopt);
    } else {
      break;
    }
    depth_queue.pop_front();
  }
}

std::optional<RgbdFrame> OpenNi2Source::Impl::grab() {
  const int fps = std::max(1, depth.getVideoMode().getFps());
  // Device clocks count microseconds: depth and color of one frame lie within half a period.
  half_period_us = static_cast<std::uint64_t>(500000 / fps);
  const auto deadline_step = std::chrono::duration<double>(options.frame_timeout);
  auto deadline = std::chrono::steady_clock::now() + deadline_step;
  for (;;) {
    if (unplugged)
      throw DeviceError(display_name + " was unplugged (or stopped answering): plug it back in");
    if (!ready.empty()) {
      RgbdFrame f = std::move(ready.front().first);
      last_depth_device_time = ready.front().second;
      ready.pop_front();
      return f;
    }
    const bool depth_done = file && file_frames[0] > 0 && frames_read[0] >= file_frames[0];
    const bool color_done =
        file && (at_eof || (file_frames[1] > 0 && frames_read[1] >= file_frames[1]));
    if (depth_done && (color_done || !has_color)) {
      pair(true);
      if (ready.empty()) return std::nullopt;
      continue;
    }
    openni::VideoStream* streams[2] = {&depth, &color};
    int index = -1;
    const openni::Status st =
        openni::OpenNI::waitForAnyStream(streams, has_color ? 2 : 1, &index, 100);
    if (st != openni::STATUS_OK) {
      // A recording at its end delivers nothing more: what waits goes out, then the end.
      if (file && (at_eof || std::chrono::steady_clock::now() >= deadline)) {
        pair(true);
        if (ready.empty()) return std::nullopt;
        continue;
      }
      if (std::chrono::steady_clock::now() < deadline) continue;
      throw DeviceError(display_name + " sent no frame for " +
                        std::to_string(options.frame_timeout).substr(0, 3) +
                        " s: it was unplugged or stalled");
    }
    deadline = std::chrono::steady_clock::now() + deadline_step;
    openni::VideoFrameRef f;
    if (streams[index]->readFrame(&f) != openni::STATUS_OK || !f.isValid()) continue;
    const bool is_depth = index == 0;
    ++frames_read[is_depth ? 0 : 1];
    Pending p = convert(f, is_depth);
    if (is_depth) {
      depth_queue.push_back(std::move(p));
    } else {
      if (latest_color) ++dropped_color;
      latest_color = std::move(p);
    }
    pair(false);
  }
}

OpenNi2Source::OpenNi2Source(OpenNi2Options options, const Clock& clock)
    : impl_(std::make_unique<Impl>(std::move(options), clock)) {
  try {
    impl_->open();
  } catch (...) {
    impl_->close();
    throw;
  }
}

OpenNi2Source::~OpenNi2Source() {
  impl_->close();
}

std::string OpenNi2Source::name() const {
  return impl_->display_name;
}
RgbdIntrinsics OpenNi2Source::intrinsics() const {
  return impl_->intr;
}
std::optional<RgbdFrame> OpenNi2Source::grab() {
  return impl_->grab();
}
std::string OpenNi2Source::intrinsicsSource() const {
  return impl_->intr_source;
}
bool OpenNi2Source::depthRegistered() const {
  return impl_->registered;
}
bool OpenNi2Source::frameSynced() const {
  return impl_->synced;
}
bool OpenNi2Source::isFile() const {
  return impl_->file;
}
std::uint64_t OpenNi2Source::lastDepthDeviceTime() const {
  return impl_->last_depth_device_time;
}
int OpenNi2Source::recordedFrames(bool color) const {
  return impl_->file_frames[color ? 1 : 0];
}
std::uint64_t OpenNi2Source::droppedColorFrames() const {
  return impl_->dropped_color;
}

void OpenNi2Source::Impl::stopStreams() {
  if (!restartable) return;
  // What waits for its color goes out alone: that color comes after the restart, if at all.
  pair(true);
  latest_color.reset();
  if (has_color) color.stop();
  depth.stop();
}

std::string OpenNi2Source::Impl::startStreams() {
  if (!restartable) return {};
  // Device timestamps may start again from zero: the clock mapping starts again too.
  device_clock.reset();
  if (depth.start() != openni::STATUS_OK || (has_color && color.start() != openni::STATUS_OK))
    return display_name + ": its streams do not start again around the recording (" + lastError() +
           ")";
  // Until each stream has sent a frame (left for grab()), its driver may not have begun.
  const int wait_ms = static_cast<int>(options.frame_timeout * 1000.0);
  for (openni::VideoStream* s : {&depth, &color}) {
    if (s == &color && !has_color) continue;
    int index = -1;
    if (openni::OpenNI::waitForAnyStream(&s, 1, &index, wait_ms) != openni::STATUS_OK)
      return display_name + ": its " + (s == &depth ? "depth" : "color") +
             " stream sent no frame after starting again around the recording";
  }
  return {};
}

void OpenNi2Source::record(const std::string& oni_path, bool lossy_color) {
  Impl& m = *impl_;
  if (m.recorder.isValid())
    throw DeviceError(oni_path + ": " + m.display_name + " is already recording");
  if (m.file)
    throw DeviceError(oni_path + ": " + m.display_name +
                      " is a recording already: copy its file instead");
  // The streams stop until the recorder runs (record()'s comment in the header says why).
  m.stopStreams();
  std::string failure;
  if (m.recorder.create(oni_path.c_str()) != openni::STATUS_OK) {
    failure = oni_path + ": cannot be written (" + lastError() + ")";
  } else if (m.recorder.attach(m.depth, false) != openni::STATUS_OK ||
             (m.has_color && m.recorder.attach(m.color, lossy_color) != openni::STATUS_OK) ||
             m.recorder.start() != openni::STATUS_OK) {
    failure = oni_path + ": recording does not start (" + lastError() + ")";
  } else if (m.restartable &&
             !oniRecorderStarted(oni_path, m.has_color ? 2 : 1, std::chrono::seconds(3))) {
    failure = oni_path + ": OpenNI's recorder did not start within 3 s";
  }
  if (!failure.empty() && m.recorder.isValid()) {
    m.recorder.destroy();
    std::error_code ignored;
    fs::remove(oni_path, ignored);  // the recorder's unfinished file
  }
  const std::string restart_failure = m.startStreams();
  if (!failure.empty()) throw DeviceError(failure);
  if (!restart_failure.empty()) {
    m.endRecording();
    throw DeviceError(restart_failure);
  }
}

// OpenNI takes two locks in opposite orders when a recorder is destroyed while its streams
// deliver frames (Recorder::detachAllStreams against VideoStream's frame callback, which
// records): both threads can hang. The streams therefore stop before the recorder goes. The
// Dummy's keep running (see `restartable`): once the recorder is stopped a new frame no longer
// takes its lock, and two frame periods let a callback already past that check finish.
void OpenNi2Source::Impl::endRecording() {
  if (!recorder.isValid()) return;
  recorder.stop();
  if (restartable) {
    stopStreams();
  } else {
    const int fps = std::max(1, depth.getVideoMode().getFps());
    std::this_thread::sleep_for(std::chrono::milliseconds(2000 / fps));
  }
  recorder.destroy();
}

void OpenNi2Source::stopRecording() {
  Impl& m = *impl_;
  if (!m.recorder.isValid()) return;
  m.endRecording();
  if (const std::string e = m.startStreams(); !e.empty()) throw DeviceError(e);
}

std::vector<OpenNi2DeviceInfo> OpenNi2Source::listDevices() {
  OpenNiLibrary library;
  openni::Array<openni::DeviceInfo> list;
  openni::OpenNI::enumerateDevices(&list);
  std::vector<OpenNi2DeviceInfo> out;
  out.reserve(static_cast<std::size_t>(list.getSize()));
  for (int i = 0; i < list.getSize(); ++i)
    out.push_back({list[i].getUri(), list[i].getVendor(), list[i].getName(),
                   list[i].getUsbVendorId(), list[i].getUsbProductId()});
  return out;
}

}  // namespace air::dev
