// An OpenNI2 driver for tests: a device that behaves as OpenNI's own PS1080 driver does towards
// the OpenNI core (fields of view, mirroring on by default, cropping, depth-to-color
// registration, frames stamped in microseconds) with images the tests can rebuild, and which the
// test can unplug and plug back in (airTestDeviceUnplug / airTestDevicePlug, found with dlsym),
// stall, or have it send color a fixed time after depth (airTestDeviceColorLag, from the next
// stream start). OpenNI loads it from a driver folder next to a copy of libOpenNI2.so (see
// tests/devices/CMakeLists.txt); the real OpenNI core and its real .oni recorder and player sit
// between it and the code under test.
//
// Images of frame n (n from 1, stamped n x 33333 us): depth (mm) = base + x + n % 50 with base
// 1000, or 1500 while registered to color; color (RGB) = (x % 256, y % 256, n % 256). While
// mirroring is on, both are flipped left to right, as a mirroring driver delivers them.
// ONI_EXPORT_DRIVER allocates with XnLib's macros, which OpenNI does not install.
#define XN_NEW(type, ...) new type(__VA_ARGS__)
#define XN_DELETE(p) delete (p)
#include <Driver/OniDriverAPI.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

namespace {

constexpr const char* kUri = "air-test://0";
constexpr float kHorizontalFov = 1.0225999f;  // 58.59 deg, as a PS1080 reports
constexpr float kVerticalFov = 0.79661566f;   // 45.64 deg

std::atomic<bool> g_plugged{true};
std::atomic<bool> g_stalled{false};
std::atomic<bool> g_registered{false};
// How long after its depth frame a color frame arrives (us; both carry the same time stamp), as
// a device that sends color later than depth does (airTestDeviceColorLag).
std::atomic<int> g_color_lag_us{0};

class TestStream : public oni::driver::StreamBase {
 public:
  explicit TestStream(OniSensorType type) : type_(type) {
    mode_.pixelFormat =
        type == ONI_SENSOR_DEPTH ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888;
    mode_.resolutionX = 640;
    mode_.resolutionY = 480;
    mode_.fps = 30;
  }
  ~TestStream() override { stop(); }

  OniStatus start() override {
    stop();
    running_ = true;
    thread_ = std::thread([this] { run(); });
    return ONI_STATUS_OK;
  }
  void stop() override {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }

  OniStatus getProperty(int id, void* data, int* size) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE:
        return copyOut(mode_, data, size);
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
        return copyOut(kHorizontalFov, data, size);
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
        return copyOut(kVerticalFov, data, size);
      case ONI_STREAM_PROPERTY_MIRRORING: {
        const OniBool m = mirror_ ? TRUE : FALSE;
        return copyOut(m, data, size);
      }
      case ONI_STREAM_PROPERTY_CROPPING: {
        OniCropping c{};
        c.enabled = FALSE;
        return copyOut(c, data, size);
      }
      case ONI_STREAM_PROPERTY_MAX_VALUE:
        return copyOut(type_ == ONI_SENSOR_DEPTH ? 10000 : 255, data, size);
      case ONI_STREAM_PROPERTY_MIN_VALUE:
        return copyOut(0, data, size);
      default:
        return ONI_STATUS_NOT_SUPPORTED;
    }
  }
  OniStatus setProperty(int id, const void* data, int size) override {
    if (id == ONI_STREAM_PROPERTY_MIRRORING && size == sizeof(OniBool)) {
      mirror_ = *static_cast<const OniBool*>(data) != FALSE;
      return ONI_STATUS_OK;
    }
    if (id == ONI_STREAM_PROPERTY_VIDEO_MODE && size == sizeof(OniVideoMode)) {
      const auto* m = static_cast<const OniVideoMode*>(data);
      if (m->pixelFormat != mode_.pixelFormat || m->fps != 30) return ONI_STATUS_NOT_SUPPORTED;
      if (!(m->resolutionX == 640 && m->resolutionY == 480) &&
          !(m->resolutionX == 320 && m->resolutionY == 240))
        return ONI_STATUS_NOT_SUPPORTED;
      mode_ = *m;
      return ONI_STATUS_OK;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }
  OniBool isPropertySupported(int id) override {
    return id == ONI_STREAM_PROPERTY_VIDEO_MODE || id == ONI_STREAM_PROPERTY_HORIZONTAL_FOV ||
           id == ONI_STREAM_PROPERTY_VERTICAL_FOV || id == ONI_STREAM_PROPERTY_MIRRORING ||
           id == ONI_STREAM_PROPERTY_CROPPING || id == ONI_STREAM_PROPERTY_MAX_VALUE ||
           id == ONI_STREAM_PROPERTY_MIN_VALUE;
  }
  int getRequiredFrameSize() override {
    return mode_.resolutionX * mode_.resolutionY * (type_ == ONI_SENSOR_DEPTH ? 2 : 3);
  }

 private:
  template <typename T>
  static OniStatus copyOut(const T& value, void* data, int* size) {
    if (*size != static_cast<int>(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
    std::memcpy(data, &value, sizeof(T));
    return ONI_STATUS_OK;
  }

  void run() {
    auto next = std::chrono::steady_clock::now();
    if (type_ == ONI_SENSOR_COLOR) next += std::chrono::microseconds(g_color_lag_us.load());
    int n = 0;
    while (running_) {
      next += std::chrono::microseconds(33333);
      std::this_thread::sleep_until(next);
      if (!running_) break;
      ++n;
      if (!g_plugged || g_stalled) continue;
      OniFrame* f = getServices().acquireFrame();
      if (f == nullptr) continue;
      const int w = mode_.resolutionX, h = mode_.resolutionY;
      f->sensorType = type_;
      f->frameIndex = n;
      f->timestamp = static_cast<uint64_t>(n) * 33333u;
      f->videoMode = mode_;
      f->width = w;
      f->height = h;
      f->croppingEnabled = FALSE;
      f->cropOriginX = f->cropOriginY = 0;
      if (type_ == ONI_SENSOR_DEPTH) {
        f->stride = w * 2;
        f->dataSize = w * h * 2;
        auto* d = static_cast<OniDepthPixel*>(f->data);
        const int base = g_registered ? 1500 : 1000;
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            d[y * w + (mirror_ ? w - 1 - x : x)] = static_cast<OniDepthPixel>(base + x + n % 50);
      } else {
        f->stride = w * 3;
        f->dataSize = w * h * 3;
        auto* c = static_cast<OniRGB888Pixel*>(f->data);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) {
            OniRGB888Pixel& p = c[y * w + (mirror_ ? w - 1 - x : x)];
            p.r = static_cast<uint8_t>(x % 256);
            p.g = static_cast<uint8_t>(y % 256);
            p.b = static_cast<uint8_t>(n % 256);
          }
      }
      raiseNewFrame(f);
      getServices().releaseFrame(f);
    }
  }

  OniSensorType type_;
  OniVideoMode mode_{};
  std::atomic<bool> mirror_{true};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

class TestDevice : public oni::driver::DeviceBase {
 public:
  TestDevice() {
    for (int i = 0; i < 2; ++i) {
      const bool depth = i == 0;
      modes_[i][0].pixelFormat = depth ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888;
      modes_[i][0].resolutionX = 640;
      modes_[i][0].resolutionY = 480;
      modes_[i][0].fps = 30;
      modes_[i][1] = modes_[i][0];
      modes_[i][1].resolutionX = 320;
      modes_[i][1].resolutionY = 240;
      sensors_[i].sensorType = depth ? ONI_SENSOR_DEPTH : ONI_SENSOR_COLOR;
      sensors_[i].numSupportedVideoModes = 2;
      sensors_[i].pSupportedVideoModes = modes_[i];
    }
  }
  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override {
    *infos = sensors_;
    *count = 2;
    return ONI_STATUS_OK;
  }
  oni::driver::StreamBase* createStream(OniSensorType type) override {
    if (type != ONI_SENSOR_DEPTH && type != ONI_SENSOR_COLOR) return nullptr;
    return new TestStream(type);
  }
  void destroyStream(oni::driver::StreamBase* s) override { delete s; }
  OniBool isImageRegistrationModeSupported(OniImageRegistrationMode mode) override {
    return mode == ONI_IMAGE_REGISTRATION_OFF || mode == ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR;
  }
  OniStatus setProperty(int id, const void* data, int size) override {
    if (id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION && size == sizeof(OniImageRegistrationMode)) {
      g_registered = *static_cast<const OniImageRegistrationMode*>(data) ==
                     ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR;
      return ONI_STATUS_OK;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }
  OniStatus getProperty(int id, void* data, int* size) override {
    if (id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION && *size == sizeof(OniImageRegistrationMode)) {
      *static_cast<OniImageRegistrationMode*>(data) =
          g_registered ? ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR : ONI_IMAGE_REGISTRATION_OFF;
      return ONI_STATUS_OK;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }
  OniBool isPropertySupported(int id) override {
    return id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION;
  }

 private:
  OniSensorInfo sensors_[2]{};
  OniVideoMode modes_[2][2]{};
};

class TestDriver;
TestDriver* g_driver = nullptr;

class TestDriver : public oni::driver::DriverBase {
 public:
  explicit TestDriver(OniDriverServices* services) : DriverBase(services) {
    std::memset(&info_, 0, sizeof info_);
    std::strncpy(info_.uri, kUri, ONI_MAX_STR - 1);
    std::strncpy(info_.vendor, "AIR tests", ONI_MAX_STR - 1);
    std::strncpy(info_.name, "Test RGB-D", ONI_MAX_STR - 1);
    info_.usbVendorId = 0x1d27;
    info_.usbProductId = 0x0601;
  }
  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback state, void* cookie) override {
    const OniStatus rc = DriverBase::initialize(connected, disconnected, state, cookie);
    g_driver = this;
    if (g_plugged) deviceConnected(&info_);
    return rc;
  }
  oni::driver::DeviceBase* deviceOpen(const char* uri, const char*) override {
    if (std::strcmp(uri, kUri) != 0 || !g_plugged) return nullptr;
    return new TestDevice();
  }
  void deviceClose(oni::driver::DeviceBase* d) override { delete d; }
  OniStatus tryDevice(const char* uri) override {
    return std::strcmp(uri, kUri) == 0 && g_plugged ? ONI_STATUS_OK : ONI_STATUS_ERROR;
  }
  void shutdown() override { g_driver = nullptr; }

  void unplug() { deviceDisconnected(&info_); }
  void plug() { deviceConnected(&info_); }

 private:
  OniDeviceInfo info_;
};

}  // namespace

ONI_EXPORT_DRIVER(TestDriver)

extern "C" {
ONI_C_API_EXPORT void airTestDeviceUnplug() {
  g_plugged = false;
  if (g_driver != nullptr) g_driver->unplug();
}
ONI_C_API_EXPORT void airTestDevicePlug() {
  g_plugged = true;
  if (g_driver != nullptr) g_driver->plug();
}
ONI_C_API_EXPORT void airTestDeviceStall(int stalled) {
  g_stalled = stalled != 0;
}
ONI_C_API_EXPORT void airTestDeviceColorLag(int microseconds) {
  g_color_lag_us = microseconds;
}
ONI_C_API_EXPORT void airTestDeviceReset() {
  g_plugged = true;
  g_stalled = false;
  g_registered = false;
  g_color_lag_us = 0;
}
}
