#pragma once
// An RGB-D camera through OpenNI2: any device its installed drivers open (PrimeSense Carmine and
// Asus Xtion through Debian's PS1080 driver; Kinect v2 and Orbbec through their own OpenNI2
// drivers once installed), OpenNI's test device ("Dummy"), and .oni recordings.
//
// - Depth is registered to color where the device supports it (then both share the color
//   camera's intrinsics and color_from_depth is the identity); frame sync is enabled where
//   supported; mirroring is turned off (and undone in software where the driver cannot).
// - Depth and color of one frame are paired by device timestamp (within half a frame period);
//   device timestamps (microseconds) are mapped to the steady clock (DeviceClockMapper). A
//   recording keeps its recorded spacing: times are the first frame's arrival plus the recorded
//   offset.
// - Intrinsics come from rig.yaml (options.intrinsics) or else from the fields of view the
//   device reports (principal point at the image centre, as OpenNI's own depth-to-world
//   conversion assumes); a device that reports none (OpenNI's Dummy) needs rig.yaml.
// - A device unplugged mid-run, or one that sends nothing for frame_timeout, makes grab() throw
//   DeviceError naming it; an .oni file at its end makes grab() return nullopt.
// - record() writes what the source delivers to an .oni file through OpenNI's recorder, with
//   depth and color starting at one frame (see record()).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ports/device_ports.hpp"

namespace air::dev {

struct OpenNi2Options {
  /// A device URI as `air devices` lists it, "" for the first device found, "Dummy" for OpenNI's
  /// test device, or the path of an .oni recording.
  std::string uri;
  int depth_width = 640;  ///< the supported mode closest to these is used
  int depth_height = 480;
  int color_width = 640;
  int color_height = 480;
  int fps = 30;
  bool color = true;           ///< also open the color stream
  bool register_depth = true;  ///< depth registered to color where supported
  bool frame_sync = true;      ///< OpenNI's depth/color frame sync where supported
  /// From rig.yaml: replaces whatever the device reports (scaled when the stream's resolution
  /// differs by a uniform factor).
  std::optional<RgbdIntrinsics> intrinsics;
  double frame_timeout = 2.0;  ///< seconds without a frame before a live device counts as lost
  /// .oni playback: false plays every frame as fast as grab() asks (OpenNI's manual-trigger
  /// speed); true plays at the recorded pace.
  bool playback_realtime = false;

  std::string invalidReason() const;
};

/// Keeps the OpenNI2 library initialized while it lives (OpenNI counts initializations): held
/// across a reconnect, its drivers stay loaded and see the device come back.
class OpenNi2Session {
 public:
  OpenNi2Session();
  ~OpenNi2Session();
  OpenNi2Session(const OpenNi2Session&) = delete;
  OpenNi2Session& operator=(const OpenNi2Session&) = delete;
};

/// One device OpenNI2 can open.
struct OpenNi2DeviceInfo {
  std::string uri;
  std::string vendor;
  std::string name;
  int usb_vendor_id = 0;
  int usb_product_id = 0;
};

class OpenNi2Source final : public RgbdSource {
 public:
  /// Opens the device or file. Throws DeviceError naming it (not found, no permission, no usable
  /// depth mode, no intrinsics, a recording OpenNI cannot play) and InvalidInput for options.
  explicit OpenNi2Source(OpenNi2Options options, const Clock& clock = steadyClock());
  ~OpenNi2Source() override;
  OpenNi2Source(const OpenNi2Source&) = delete;
  OpenNi2Source& operator=(const OpenNi2Source&) = delete;

  std::string name() const override;
  RgbdIntrinsics intrinsics() const override;
  std::optional<RgbdFrame> grab() override;

  /// Where the intrinsics came from: "rig.yaml", "device field of view".
  std::string intrinsicsSource() const;
  bool depthRegistered() const;
  bool frameSynced() const;
  bool isFile() const;
  /// The device's own timestamp (microseconds) of the last depth frame grab() returned.
  std::uint64_t lastDepthDeviceTime() const;
  /// Frames in the recording per stream (depth, color); 0 for live devices.
  int recordedFrames(bool color) const;
  /// Color frames dropped because no depth frame matched them in time.
  std::uint64_t droppedColorFrames() const;

  /// Records the frames the streams deliver into `oni_path` (lossless unless `lossy_color`: JPEG
  /// color). OpenNI's recorder counts each stream's time from that stream's own first recorded
  /// frame, so a recording begun while frames flow can start color a frame ahead of depth, and
  /// every frame of it then plays back paired with the wrong one. record() therefore stops the
  /// streams, starts the recorder, waits until the file shows it running, and restarts them:
  /// both streams' first recorded frames are their first after one restart (the order OpenNI's
  /// own samples use). Frames waiting for their color go out alone first; the restart costs the
  /// device's start-up time. Throws DeviceError naming the file (or the device, when its streams
  /// do not restart); a recording of a recording is refused. OpenNI's Dummy device, whose
  /// streams cannot restart safely, records with them running.
  void record(const std::string& oni_path, bool lossy_color = false);
  /// Ends the recording and closes its file. The streams stop meanwhile and start again (OpenNI
  /// can hang when a recorder is destroyed while frames arrive); DeviceError if they do not.
  void stopRecording();

  /// Devices OpenNI2 finds (enumeration; "Dummy" is never listed, it is opened by name).
  static std::vector<OpenNi2DeviceInfo> listDevices();
  static const Clock& steadyClock();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air::dev
