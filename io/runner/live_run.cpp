#include "runner/live_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "devices/camera_feed.hpp"
#include "devices/device_factory.hpp"
#include "devices/reconnecting_source.hpp"
#include "geometry/errors.hpp"
#include "ports/clock.hpp"
#include "ports/device_ports.hpp"
#include "rig/motor_track.hpp"

namespace air::sim {

namespace {

using WallClock = std::chrono::steady_clock;

double msSince(WallClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - t0).count();
}

// Commands the platform and waits until it stops there (at the drive's speed limit), up to the
// time the slowest move allows and a margin. A drive that does not get there is reported, and the
// run goes on with the angles it reached: they are what the pipeline reads.
void moveTo(PanTiltDrive& drive, const PanTilt& target,
            const std::function<void(const std::string&)>& log) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  drive.command(target.pan, target.tilt);
  const PanTiltLimits limits = drive.limits();
  const double span = std::max(limits.pan_max - limits.pan_min, limits.tilt_max - limits.tilt_min);
  const double timeout_s = 1.0 + (limits.max_speed > 0.0 ? span / limits.max_speed : 10.0);
  auto fixed1 = [](double value) {  // one decimal
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(1);
    s << value;
    return s.str();
  };
  auto deg = [&fixed1](double radians) { return fixed1(radians / kDeg) + " deg"; };
  // Where it will go: a command beyond a limit is clamped (and logged) by the drive itself.
  log(drive.name() + ": moving to pan " +
      deg(std::clamp(target.pan, limits.pan_min, limits.pan_max)) + ", tilt " +
      deg(std::clamp(target.tilt, limits.tilt_min, limits.tilt_max)));
  const auto t0 = WallClock::now();
  MotorReading at = drive.read();
  while (at.moving && drive.lostReason().empty() && msSince(t0) < 1000.0 * timeout_s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    at = drive.read();
  }
  if (!drive.lostReason().empty())
    throw DeviceError("run: " + drive.name() +
                      " lost before the first frame: " + drive.lostReason());
  if (at.moving) {
    log(drive.name() + ": still moving after " + fixed1(timeout_s) + " s (at pan " + deg(at.pan) +
        ", tilt " + deg(at.tilt) + "); going on");
  }
}

}  // namespace

SimRunReport runLive(const LiveRunOptions& options) {
  if (options.frames < 1) throw InvalidInput("run: --frames must be at least 1");
  if (options.front.empty()) throw InvalidInput("run: --front names no camera");
  if (const std::string why = options.rig.invalidReason(); !why.empty())
    throw InvalidInput("run: --rig: " + why);
  // Each camera on its own capture thread behind a reconnecting source: a device unplugged
  // mid-run is reported, its last frame is held (so is the last surface), the status line says
  // so, and frames come back when the device does.
  auto open_camera = [&options](const std::string& spec, const RgbdIntrinsics& intrinsics) {
    return options.open_camera ? options.open_camera(spec, intrinsics)
                               : dev::openRgbdSource(spec, intrinsics);
  };
  dev::ReconnectOptions reconnect;
  reconnect.retry_seconds = options.reconnect_seconds;
  if (const std::string why = reconnect.invalidReason(); !why.empty())
    throw InvalidInput("run: reconnect " + why);
  auto feed = [&](const std::string& spec, const RgbdIntrinsics& intrinsics, const char* label) {
    auto source = std::make_unique<dev::ReconnectingRgbdSource>(
        [open_camera, spec, intrinsics] { return open_camera(spec, intrinsics); }, reconnect);
    return std::make_unique<dev::CameraFeed>(std::move(source), label);
  };
  std::unique_ptr<dev::CameraFeed> front_feed = feed(options.front, options.rig.front, "front");
  std::unique_ptr<dev::CameraFeed> rear_feed;
  if (!options.rear.empty()) rear_feed = feed(options.rear, options.rig.rear, "rear");
  RgbdSource* front = &front_feed->source();
  RgbdSource* rear = rear_feed ? &rear_feed->source() : nullptr;
  // The drive (every one wrapped in io/devices' ServoPanTilt: limits, speed, park) goes to the
  // commanded angles before the first frame; it parks when it is closed, at the end of the run.
  auto log = [&options](const std::string& line) {
    if (options.log) options.log(line);
  };
  std::unique_ptr<PanTiltDrive> drive;
  if (!options.drive.empty()) {
    if (options.open_drive) {
      drive = options.open_drive(options.drive, log);
    } else {
      dev::ServoPanTiltOptions so;
      so.log = log;
      drive = dev::openPanTiltDrive(options.drive, so);
    }
    moveTo(*drive, options.fixed, log);
  }
  // The cameras as they stream: a device opened in another mode than rig.yaml's gets its
  // intrinsics scaled to the stream (or its own, when it reports them).
  RigCalibration rig = options.rig;
  rig.front = front->intrinsics();
  if (rear) rig.rear = rear->intrinsics();
  FramePipeline pipeline(rig, options.pipeline, makeCorrectionRenderer(options.opengl),
                         options.assets);

  SimRunReport report;
  report.scene = front->name();
  report.renderer = pipeline.renderer().name();
  report.rig_source = options.rig.source.empty() ? "the given rig.yaml" : options.rig.source;
  report.eye_rms_m = std::nan("");  // no truth on a real rig
  const SteadyClock clock;
  auto reading = [&] {
    if (drive) return drive->read();
    MotorReading r;  // a fixed platform: its angles at every moment
    r.time = clock.now();
    r.pan = options.fixed.pan;
    r.tilt = options.fixed.tilt;
    return r;
  };
  MotorTrack motors;
  LoopStats stats;
  const auto run_start = WallClock::now();
  for (int i = 0; i < options.frames; ++i) {
    const auto t0 = WallClock::now();
    motors.push(reading());
    // A camera that is lost: go on with its last frame after a second (the first may take longer).
    front_feed->waitForFresh(i == 0 ? 5.0 : 1.0);
    const dev::FeedSnapshot fs = front_feed->latest();
    if (fs.ended || !fs.frame) {
      if (fs.ended) break;  // a recording ended
      throw DeviceError("run: " + front->name() + " gave no frame within 5 seconds");
    }
    const std::optional<RgbdFrame>& f = fs.frame;
    motors.push(reading());
    std::optional<RgbdFrame> r;
    std::string camera_status = fs.status;
    if (rear_feed) {
      const dev::FeedSnapshot rs = rear_feed->latest();
      r = rs.frame;
      if (!rs.status.empty()) camera_status += (camera_status.empty() ? "" : "; ") + rs.status;
    }
    if (drive) {
      // A lost drive has stopped where it was: its last angles hold, and the status says so.
      const std::string lost = drive->lostReason();
      if (!lost.empty())
        camera_status += (camera_status.empty() ? "" : "; ") + drive->name() + " lost: " + lost +
                         "; holding its last angles";
    } else {  // the fixed platform's readings bracket the frame's time
      MotorReading at = reading();
      at.time = std::min(at.time, f->depth_time);
      motors.push(at);
    }
    const double sensors_ms = msSince(t0);
    FrameOutput out = pipeline.process(*f, motors, r ? &*r : nullptr, f->depth_time);
    if (!camera_status.empty())
      out.status = camera_status + (out.status.empty() ? "" : "; " + out.status);
    stats.add(sensors_ms, out, &report);
    stats.total.push_back(msSince(t0));
    ++report.frames;
    if (options.on_frame && !options.on_frame(i, out)) break;
  }
  // RGB-D cameras stream at 30 Hz; a real rig has no observer.
  stats.summarize(msSince(run_start) / 1000.0, 30.0, false, &report);
  return report;
}

}  // namespace air::sim
