// Gray-code projector calibration speed: decoding and calibrating 5 board poses captured by a
// 1280x1024 camera of a 1280x800 projector (target: <= 1 s on the project's 2-core machine).
// The captures are rendered once, outside the timed loops.
#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "calibration/graycode_calibration.hpp"
#include "graycode_synth.hpp"

namespace {

using air::GrayCodePose;

struct Captures {
  air::testing::GrayCodeScene scene;
  std::vector<GrayCodePose> poses;
};

const Captures& captures() {
  static const Captures c = [] {
    Captures out;
    out.scene = air::testing::airLikeGrayCodeScene({1280, 1024}, {1280, 800});
    const air::testing::GrayCodeRenderer renderer(out.scene);
    const auto truth = air::testing::graycodeBoardPoses(out.scene, 5);
    for (size_t i = 0; i < truth.size(); ++i)
      out.poses.push_back(
          renderer.render(truth[i], "pose_" + std::to_string(i), static_cast<unsigned>(i) + 1u)
              .pose);
    return out;
  }();
  return c;
}

air::GrayCodeCalibrationOptions options() {
  air::GrayCodeCalibrationOptions o;
  o.board = captures().scene.board;
  o.projector = captures().scene.projector.size();
  return o;
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The whole job: decode 5 poses (board detection, windows, local homographies) and calibrate
/// (camera, projector, stereo). Counters split it into its two stages.
void BM_GrayCodeDecodeAndCalibrate5Poses(benchmark::State& state) {
  const Captures& c = captures();
  double decode_s = 0.0;
  double calibrate_s = 0.0;
  double projector_rms = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    air::GrayCodeCalibrator calibrator(options());
    for (const GrayCodePose& p : c.poses) calibrator.addPose(p);
    const auto t1 = std::chrono::steady_clock::now();
    decode_s += since(t0);
    const air::GrayCodeCalibration r = calibrator.calibrate();
    calibrate_s += since(t1);
    projector_rms = r.projector_rms;
    benchmark::DoNotOptimize(r);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["decode_s"] = decode_s / n;
  state.counters["calibrate_s"] = calibrate_s / n;
  state.counters["projector_rms_px"] = projector_rms;
}
BENCHMARK(BM_GrayCodeDecodeAndCalibrate5Poses)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

/// One pose: board detection (coarse, then on the board's region), decoding of the corner
/// windows and their local homographies.
void BM_GrayCodeDecodeOnePose(benchmark::State& state) {
  const Captures& c = captures();
  const air::GrayCodeDecoder decoder(c.scene.projector.size());
  for (auto _ : state) {
    const air::GrayCodePoseCorners corners = decoder.projectorCorners(c.poses[1], c.scene.board);
    benchmark::DoNotOptimize(corners);
  }
}
BENCHMARK(BM_GrayCodeDecodeOnePose)->Unit(benchmark::kMillisecond)->UseRealTime();

/// For comparison: detectBoard on the whole 1280x1024 white image, which the decoder avoids.
void BM_FullImageDetectBoardOnePose(benchmark::State& state) {
  const Captures& c = captures();
  const cv::Mat& white = c.poses[1].images[c.poses[1].images.size() - 2];
  for (auto _ : state) {
    const air::BoardDetection d = air::detectBoard(white, c.scene.board);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_FullImageDetectBoardOnePose)->Unit(benchmark::kMillisecond)->UseRealTime();

// From files, as `air calibrate projector --graycode --captures DIR` runs (issue 17, item 1): 5
// board poses of 42 PNG images each, 1280x1024 grey (a 1024x768 projector: 20 Gray-code bits
// with their inverses, white and black), written once to a temporary folder in the Python procam
// tools' layout (graycode_00.png ...). Beside the whole job: the same job as before (cv::imread on
// one thread), decoding alone both ways, and the CLI as a process (its peak resident memory);
// the projector's RMS is a counter of both paths (the same images, the same fit).
namespace files {

namespace fs = std::filesystem;

struct Folder {
  air::testing::GrayCodeScene scene;
  fs::path dir;
  std::vector<std::string> files;
  ~Folder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

/// `colour`: the images saved as 3-channel PNGs, as a colour camera's capture tool writes them.
void fill(Folder& out, bool colour) {
  out.scene = air::testing::airLikeGrayCodeScene({1280, 1024}, {1024, 768});
  out.dir = fs::temp_directory_path() / ("air_bench_graycode_" + std::string(colour ? "rgb_" : "") +
                                         std::to_string(::getpid()));
  fs::remove_all(out.dir);
  const air::testing::GrayCodeRenderer renderer(out.scene);
  const auto truth = air::testing::graycodeBoardPoses(out.scene, 5);
  for (size_t i = 0; i < truth.size(); ++i) {
    const GrayCodePose p =
        renderer.render(truth[i], "pose_" + std::to_string(i), static_cast<unsigned>(i) + 1u).pose;
    fs::create_directories(out.dir / p.name);
    for (size_t k = 0; k < p.images.size(); ++k) {
      const std::string number = (k < 10 ? "0" : "") + std::to_string(k);
      const std::string path = (out.dir / p.name / ("graycode_" + number + ".png")).string();
      cv::Mat image = p.images[k];
      if (colour) cv::cvtColor(p.images[k], image, cv::COLOR_GRAY2BGR);
      cv::imwrite(path, image);
      out.files.push_back(path);
    }
  }
}

/// The grey folder, or (`colour`) the 3-channel one; each written when first asked for.
const Folder& folder(bool colour = false) {
  static Folder folders[2];
  Folder& f = folders[colour ? 1 : 0];
  if (f.files.empty()) fill(f, colour);
  return f;
}

air::GrayCodeCalibrationOptions options() {
  air::GrayCodeCalibrationOptions o;
  o.board = folder().scene.board;
  o.projector = folder().scene.projector.size();
  return o;
}

void fromFiles(benchmark::State& state, const Folder& f) {
  double rms = 0.0;
  for (auto _ : state) {
    const air::GrayCodeCalibration r = air::calibrateGrayCodeCapture(f.dir.string(), options());
    rms = r.projector_rms;
    benchmark::DoNotOptimize(r);
  }
  state.counters["projector_rms_px"] = rms;
  state.counters["images"] = static_cast<double>(f.files.size());
}

void BM_GrayCodeFromFiles5Poses(benchmark::State& state) {
  fromFiles(state, folder());
}
BENCHMARK(BM_GrayCodeFromFiles5Poses)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

/// The same from 3-channel PNGs (each read as grey).
void BM_GrayCodeFromColourFiles5Poses(benchmark::State& state) {
  fromFiles(state, folder(true));
}
BENCHMARK(BM_GrayCodeFromColourFiles5Poses)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

/// For comparison: the same job as before session 23, one thread reading with cv::imread
/// (libpng), pose after pose.
void BM_GrayCodeFromFiles5PosesImreadOneThread(benchmark::State& state) {
  const Folder& f = folder();
  double rms = 0.0;
  for (auto _ : state) {
    const air::GrayCodeCaptureFolder capture =
        air::scanGrayCodeCapture(f.dir.string(), options().projector);
    air::GrayCodeCalibrator calibrator(options());
    for (const auto& p : capture.poses) {
      GrayCodePose pose;
      pose.name = p.name;
      for (const std::string& file : p.files)
        pose.images.push_back(cv::imread(file, cv::IMREAD_GRAYSCALE));
      calibrator.addPose(pose);
    }
    const air::GrayCodeCalibration r = calibrator.calibrate();
    rms = r.projector_rms;
    benchmark::DoNotOptimize(r);
  }
  state.counters["projector_rms_px"] = rms;
}
BENCHMARK(BM_GrayCodeFromFiles5PosesImreadOneThread)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

/// Decoding alone, the floor: every image read by forEachGrayCodePose (both cores).
void BM_GrayCodeDecodeOnly(benchmark::State& state) {
  const Folder& f = folder();
  const air::GrayCodeCaptureFolder capture =
      air::scanGrayCodeCapture(f.dir.string(), options().projector);
  for (auto _ : state) {
    std::size_t pixels = 0;
    air::forEachGrayCodePose(capture, 0, [&](GrayCodePose&& p) {
      for (const cv::Mat& m : p.images) pixels += m.total();
    });
    benchmark::DoNotOptimize(pixels);
  }
}
BENCHMARK(BM_GrayCodeDecodeOnly)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

/// Decoding alone with cv::imread on one thread (libpng).
void BM_GrayCodeDecodeOnlyImreadOneThread(benchmark::State& state) {
  const Folder& f = folder();
  for (auto _ : state) {
    std::size_t pixels = 0;
    for (const std::string& file : f.files)
      pixels += cv::imread(file, cv::IMREAD_GRAYSCALE).total();
    benchmark::DoNotOptimize(pixels);
  }
}
BENCHMARK(BM_GrayCodeDecodeOnlyImreadOneThread)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

#ifdef AIR_CLI_FOR_BENCH
/// `air calibrate projector --graycode --captures DIR` as a process of its own: its wall time
/// (process start, reading, decoding, calibrating, writing) and its peak resident memory (its
/// --json's peak_memory_mib), the figures a user sees.
void BM_GrayCodeCliFromFiles5Poses(benchmark::State& state) {
  const Folder& f = folder();
  const std::string out = (f.dir / "projector.yaml").string();
  const std::string json = (f.dir / "projector.json").string();
  const std::string square = std::to_string(f.scene.board.square);
  const std::string board =
      std::to_string(f.scene.board.cols) + "x" + std::to_string(f.scene.board.rows);
  const std::string projector =
      std::to_string(f.scene.projector.width) + "x" + std::to_string(f.scene.projector.height);
  std::vector<std::string> args = {
      AIR_CLI_FOR_BENCH, "calibrate", "projector", "--graycode", "--captures", f.dir.string(),
      "--projector",     projector,   "--board",   board,        "--square",   square,
      "--out",           out,         "--json",    json};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  double peak = 0.0;
  for (auto _ : state) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
      state.SkipWithError("cannot start air");
      break;
    }
    posix_spawn_file_actions_destroy(&actions);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      state.SkipWithError("air calibrate projector failed");
      break;
    }
    // The CLI's own figure (VmHWM): ru_maxrss would count this process's memory as well, which
    // a spawned child's high-water mark starts from until its exec.
    std::ostringstream read;
    read << std::ifstream(json).rdbuf();
    const std::string text = read.str();
    const std::size_t at = text.find("\"peak_memory_mib\":");
    if (at != std::string::npos) peak = std::max(peak, std::stod(text.substr(at + 18)));
  }
  state.counters["peak_rss_MiB"] = peak;
}
BENCHMARK(BM_GrayCodeCliFromFiles5Poses)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
#endif

}  // namespace files
}  // namespace
