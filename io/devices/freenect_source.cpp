#include "devices/freenect_source.hpp"

#include <dlfcn.h>
#include <libfreenect.h>
#include <libfreenect_registration.h>
#include <sys/time.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "devices/device_clock.hpp"
#include "geometry/errors.hpp"

namespace air::dev {

namespace {

constexpr double kTicksPerSecond = 60e6;  // the Kinect's frame clock
constexpr int kWidth = 640;
constexpr int kHeight = 480;

// libfreenect's registration data, looked up at run time: fakenect (libfreenect's file player,
// a drop-in replacement library) does not have it.
using CopyRegistration = freenect_registration (*)(freenect_device*);
using DestroyRegistration = int (*)(freenect_registration*);

// Extends the 32-bit device clock to 64 bits.
struct Unwrapper {
  std::uint64_t wraps = 0;
  std::optional<std::uint32_t> last;
  std::uint64_t operator()(std::uint32_t t) {
    if (last && t<*last&& * last - t> 0x80000000u) wraps += 0x100000000ull;
    last = t;
    return wraps + t;
  }
};

}  // namespace

std::string FreenectOptions::invalidReason() const {
  if (index < 0) return "index: must be >= 0";
  if (!(frame_timeout > 0.0) || frame_timeout > 600.0) return "frame_timeout: must be in (0, 600]";
  return "";
}

const Clock& FreenectSource::steadyClock() {
  static const SteadyClock clock;
  return clock;
}

struct FreenectSource::Impl {
  FreenectOptions options;
  const Clock& clock;
  freenect_context* ctx = nullptr;
  freenect_device* dev = nullptr;
  std::string display_name;
  RgbdIntrinsics intr;
  std::string intr_source;
  std::optional<double> factory_focal;
  std::thread events;
  std::atomic<bool> running{false};
  std::atomic<bool> lost{false};
  std::string lost_reason;
  std::mutex mutex;
  std::condition_variable changed;
  DeviceClockMapper device_clock{DeviceClockOptions{kTicksPerSecond, 200.0, 1.0}};
  Unwrapper depth_unwrap, video_unwrap;
  struct Image {
    cv::Mat mat;
    std::uint64_t ticks = 0;
    Timestamp time = 0;
  };
  std::optional<Image> depth, video;
  std::uint64_t sequence = 0;

  Impl(FreenectOptions o, const Clock& c) : options(std::move(o)), clock(c) {}

  static Impl* of(freenect_device* d) { return static_cast<Impl*>(freenect_get_user(d)); }

  static void onDepth(freenect_device* d, void* data, std::uint32_t timestamp) {
    Impl* self = of(d);
    const Timestamp arrival = self->clock.now();
    Image img;
    cv::Mat(kHeight, kWidth, CV_16UC1, data).convertTo(img.mat, CV_32FC1, 1e-3);
    std::lock_guard<std::mutex> lock(self->mutex);
    img.ticks = self->depth_unwrap(timestamp);
    img.time = self->device_clock.map(img.ticks, arrival);
    self->depth = std::move(img);
    self->changed.notify_all();
  }

  static void onVideo(freenect_device* d, void* data, std::uint32_t timestamp) {
    Impl* self = of(d);
    const Timestamp arrival = self->clock.now();
    Image img;
    cv::cvtColor(cv::Mat(kHeight, kWidth, CV_8UC3, data), img.mat, cv::COLOR_RGB2BGR);
    std::lock_guard<std::mutex> lock(self->mutex);
    img.ticks = self->video_unwrap(timestamp);
    img.time = self->device_clock.map(img.ticks, arrival);
    self->video = std::move(img);
  }

  void open();
  void close();
};

void FreenectSource::Impl::open() {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("FreenectOptions." + why);
  if (freenect_init(&ctx, nullptr) < 0 || ctx == nullptr) {
    ctx = nullptr;
    throw DeviceError("Kinect 360: libfreenect cannot start (no USB access here?)");
  }
  freenect_set_log_level(ctx, FREENECT_LOG_FATAL);
  freenect_select_subdevices(ctx, FREENECT_DEVICE_CAMERA);
  const int count = freenect_num_devices(ctx);
  if (count <= 0)
    throw DeviceError(
        "no Kinect 360 found (USB 045e:02ae): is it plugged in and powered (its "
        "own power supply)? `air doctor` checks permissions");
  const int opened = options.serial.empty()
                         ? freenect_open_device(ctx, &dev, options.index)
                         : freenect_open_device_by_camera_serial(ctx, &dev, options.serial.c_str());
  if (opened < 0 || dev == nullptr) {
    dev = nullptr;
    throw DeviceError("Kinect 360 " +
                      (options.serial.empty() ? "#" + std::to_string(options.index)
                                              : "serial " + options.serial) +
                      " of " + std::to_string(count) +
                      " found cannot be opened (permissions: install AIR's udev rules)");
  }
  display_name =
      "Kinect 360 (libfreenect) " +
      (options.serial.empty() ? "#" + std::to_string(options.index) : "serial " + options.serial);
  freenect_set_user(dev, this);
  freenect_set_depth_callback(dev, &Impl::onDepth);
  freenect_set_video_callback(dev, &Impl::onVideo);
  // The modes this libfreenect offers, looked up rather than asked for (a library without one
  // may assert instead of answering).
  const freenect_depth_format want =
      options.registered ? FREENECT_DEPTH_REGISTERED : FREENECT_DEPTH_MM;
  std::optional<freenect_frame_mode> dmode, vmode;
  for (int i = 0; i < freenect_get_depth_mode_count(); ++i) {
    const freenect_frame_mode m = freenect_get_depth_mode(i);
    if (m.is_valid && m.resolution == FREENECT_RESOLUTION_MEDIUM && m.depth_format == want)
      dmode = m;
  }
  for (int i = 0; i < freenect_get_video_mode_count(); ++i) {
    const freenect_frame_mode m = freenect_get_video_mode(i);
    if (m.is_valid && m.resolution == FREENECT_RESOLUTION_MEDIUM &&
        m.video_format == FREENECT_VIDEO_RGB)
      vmode = m;
  }
  if (!dmode)
    throw DeviceError(display_name + ": this libfreenect offers no 640x480 depth " +
                      (options.registered ? "registered to RGB" : "in millimetres") +
                      " (only raw 11-bit disparity: an old libfreenect or its fakenect player)");
  if (!vmode) throw DeviceError(display_name + ": this libfreenect offers no 640x480 RGB");
  if (freenect_set_video_mode(dev, *vmode) < 0 || freenect_set_depth_mode(dev, *dmode) < 0)
    throw DeviceError(display_name + ": the Kinect refuses 640x480 RGB with depth in mm");

  // The factory data, where this libfreenect has it.
  auto copy = reinterpret_cast<CopyRegistration>(dlsym(RTLD_DEFAULT, "freenect_copy_registration"));
  auto destroy =
      reinterpret_cast<DestroyRegistration>(dlsym(RTLD_DEFAULT, "freenect_destroy_registration"));
  double rgb_offset_m = 0.025;
  if (copy != nullptr && destroy != nullptr) {
    freenect_registration reg = copy(dev);
    const auto dist = static_cast<double>(reg.zero_plane_info.reference_distance);
    const auto pix = static_cast<double>(reg.zero_plane_info.reference_pixel_size);
    if (dist > 0.0 && pix > 0.0) factory_focal = dist / (2.0 * pix);
    if (reg.zero_plane_info.dcmos_rcmos_dist > 0.0f)
      rgb_offset_m = 0.01 * static_cast<double>(reg.zero_plane_info.dcmos_rcmos_dist);
    destroy(&reg);
  }
  if (options.intrinsics) {
    intr = *options.intrinsics;
    intr_source = "rig.yaml";
  } else if (options.registered) {
    PinholeCamera rgb;
    rgb.width = kWidth;
    rgb.height = kHeight;
    rgb.fx = rgb.fy = 525.0;
    rgb.cx = 319.5;
    rgb.cy = 239.5;
    intr.depth = intr.color = rgb;
    intr.color_from_depth = Eigen::Isometry3d::Identity();
    intr_source =
        "nominal Kinect 360 RGB camera (depth registered by libfreenect's factory tables)";
  } else {
    if (!factory_focal)
      throw DeviceError(display_name +
                        ": no factory calibration from libfreenect; give the "
                        "intrinsics in rig.yaml");
    PinholeCamera ir;
    ir.width = kWidth;
    ir.height = kHeight;
    ir.fx = ir.fy = *factory_focal;
    ir.cx = 320.0;
    ir.cy = 240.0;
    intr.depth = ir;
    intr.color = ir;
    intr.color.fx = intr.color.fy = 525.0;
    intr.color.cx = 319.5;
    intr.color.cy = 239.5;
    intr.color_from_depth = Eigen::Isometry3d::Identity();
    intr.color_from_depth.translation() = Eigen::Vector3d(-rgb_offset_m, 0.0, 0.0);
    intr_source = "factory depth focal length, nominal RGB camera";
  }
  if (freenect_start_depth(dev) < 0 || freenect_start_video(dev) < 0)
    throw DeviceError(display_name + ": its streams do not start");
  running = true;
  events = std::thread([this] {
    while (running) {
      timeval tv{0, 100000};
      if (freenect_process_events_timeout(ctx, &tv) < 0) {
        std::lock_guard<std::mutex> lock(mutex);
        lost_reason = "libfreenect's USB events failed (unplugged?)";
        lost = true;
        changed.notify_all();
        return;
      }
    }
  });
}

void FreenectSource::Impl::close() {
  running = false;
  if (events.joinable()) events.join();
  if (dev != nullptr) {
    if (!lost) {
      freenect_stop_depth(dev);
      freenect_stop_video(dev);
    }
    freenect_close_device(dev);
    dev = nullptr;
  }
  if (ctx != nullptr) freenect_shutdown(ctx);
  ctx = nullptr;
}

FreenectSource::FreenectSource(FreenectOptions options, const Clock& clock)
    : impl_(std::make_unique<Impl>(std::move(options), clock)) {
  try {
    impl_->open();
  } catch (...) {
    impl_->close();
    throw;
  }
}

FreenectSource::~FreenectSource() {
  impl_->close();
}

std::string FreenectSource::name() const {
  return impl_->display_name;
}
RgbdIntrinsics FreenectSource::intrinsics() const {
  return impl_->intr;
}
std::string FreenectSource::intrinsicsSource() const {
  return impl_->intr_source;
}
std::optional<double> FreenectSource::factoryDepthFocalPx() const {
  return impl_->factory_focal;
}

std::optional<RgbdFrame> FreenectSource::grab() {
  Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mutex);
  const bool got = m.changed.wait_for(lock, std::chrono::duration<double>(m.options.frame_timeout),
                                      [&] { return m.depth.has_value() || m.lost.load(); });
  if (m.lost) throw DeviceError(m.display_name + " lost: " + m.lost_reason);
  if (!got)
    throw DeviceError(m.display_name + " sent no depth frame for " +
                      std::to_string(m.options.frame_timeout).substr(0, 3) + " s");
  RgbdFrame f;
  f.sequence = m.sequence++;
  f.depth = m.depth->mat;
  f.depth_time = m.depth->time;
  f.color_time = f.depth_time;
  // The Kinect's RGB and depth run unsynchronised: the newest RGB within one period.
  const auto period_ticks = static_cast<std::uint64_t>(kTicksPerSecond / 30.0);
  if (m.video && (m.video->ticks + period_ticks >= m.depth->ticks) &&
      (m.video->ticks <= m.depth->ticks + period_ticks)) {
    f.color = m.video->mat;
    f.color_time = m.video->time;
  }
  m.depth.reset();
  return f;
}

std::vector<std::string> FreenectSource::listSerials() {
  std::vector<std::string> out;
  freenect_context* ctx = nullptr;
  if (freenect_init(&ctx, nullptr) < 0 || ctx == nullptr) return out;
  freenect_set_log_level(ctx, FREENECT_LOG_FATAL);
  freenect_device_attributes* list = nullptr;
  if (freenect_list_device_attributes(ctx, &list) > 0)
    for (freenect_device_attributes* a = list; a != nullptr; a = a->next)
      out.emplace_back(a->camera_serial != nullptr ? a->camera_serial : "");
  if (list != nullptr) freenect_free_device_attributes(list);
  freenect_shutdown(ctx);
  return out;
}

}  // namespace air::dev
