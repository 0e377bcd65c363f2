// air calibrate: the calibration steps of paper §3.2 headless. `all --sim` runs every step on the
// virtual rig with its boards, motors and projector moved automatically; `intrinsics` calibrates
// one color camera from board images.
#include <chrono>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calibration/graycode_calibration.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "command.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "report/calibration_report.hpp"
#include "sim/scene.hpp"
#include "sim/sim_calibration.hpp"
#include "sim/virtual_rig.hpp"
#include "sim_helpers.hpp"

namespace air::app {

namespace {

namespace fs = std::filesystem;

nlohmann::json cameraJson(const PinholeCamera& c) {
  return {{"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"dist", c.dist},
          {"image_width", c.width},
          {"image_height", c.height}};
}

// ------------------------------------------------------------------ all --sim

struct AllOptions {
  bool sim = false;
  std::string scene = "calibration";
  std::string out;
  std::string report;
  std::string json;
  std::uint64_t seed = 1;
  bool quiet = false;
  bool factory_intrinsics = false;
  SweepPlan sweep;
};

int runAll(const AllOptions& o) {
  if (!o.sim)
    throw InvalidInput(
        "calibrate all drives the virtual rig's boards and motors: pass --sim "
        "(on a real rig use the console's wizards)");
  const auto t0 = std::chrono::steady_clock::now();
  sim::VirtualRig rig(sim::loadScene(o.scene), o.seed);
  sim::SimCalibrationOptions opt = sim::defaultSimCalibrationOptions();
  opt.intrinsics = !o.factory_intrinsics;
  opt.sweep = o.sweep;
  std::string last_step;
  opt.on_capture = [&](const WizardStep& step, const CaptureVerdict& v) {
    if (o.quiet) return;
    const StepProgress p = step.progress();
    if (step.id() != last_step) {
      std::cout << "== " << step.title() << "\n";
      last_step = step.id();
    }
    std::cout << "  [" << p.accepted << "/" << p.needed << "] "
              << (v.accepted ? "accepted: " : "refused: ") << v.reason << "\n"
              << std::flush;
  };
  opt.on_step = [&](const StepReport& r) {
    if (!o.quiet) std::cout << "  -> " << r.verdict << "\n" << std::flush;
  };
  // Everything below throws before anything is written: a failed run leaves rig.yaml alone.
  const sim::SimCalibrationResult r = sim::calibrateVirtualRig(rig, opt);
  r.rig.save(o.out);
  std::vector<std::string> files;
  if (!o.report.empty())
    files = report::writeCalibrationReport(
        o.report, r.reports, r.errors, rig.projector().resolution(),
        "Calibration of the virtual rig (scene " + rig.scene().name + ", seed " +
            std::to_string(o.seed) + ")" +
            (o.factory_intrinsics ? ", camera models trusted as the factory gave them" : ""),
        compareModels(r.factory, r.rig, rig.truth()));
  nlohmann::json j;
  j["command"] = "calibrate all";
  j["scene"] = rig.scene().name;
  j["seed"] = o.seed;
  j["rig"] = o.out;
  j["report"] = o.report;
  j["captures"] = r.captures;
  j["captures_refused"] = r.rejected;
  j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double solve_total = 0.0;
  for (const auto& [step, s] : r.solve_seconds) {
    j["solve_seconds"][step] = s;
    solve_total += s;
  }
  j["solve_seconds"]["total"] = solve_total;
  for (const StepReport& s : r.reports) {
    nlohmann::json step = {{"passed", s.passed}, {"verdict", s.verdict}};
    for (const auto& [name, value] : s.figures) step["figures"][name] = value;
    j["steps"][s.step] = step;
  }
  nlohmann::json err;
  for (const auto& [key, value] : r.errors.table()) err[key] = value;
  j["errors_vs_truth"] = err;
  int missed = 0;
  for (const report::Target& t : report::calibrationTargets())
    if (err.contains(t.key) && err[t.key].get<double>() > t.limit) {
      j["targets_missed"].push_back(t.key);
      ++missed;
    }
  for (const ModelRow& m : compareModels(r.factory, r.rig, rig.truth()))
    j["models"].push_back(
        {{"name", m.name}, {"factory", m.factory}, {"estimate", m.estimate}, {"truth", m.truth}});
  j["factory_intrinsics"] = o.factory_intrinsics;
  j["front_color"] = cameraJson(r.rig.front.color);
  j["front_depth"] = cameraJson(r.rig.front.depth);
  j["projector"] = cameraJson(r.rig.projector);
  writeJson(o.json, j);
  std::printf("wrote %s (%d captures, %d refused); %s\n", o.out.c_str(), r.captures, r.rejected,
              missed == 0 ? "every accuracy target met against the true rig"
                          : (std::to_string(missed) + " accuracy targets missed").c_str());
  if (!o.report.empty())
    std::printf("report: %s/report.md and %zu plots\n", o.report.c_str(), files.size() - 1);
  return 0;
}

// ------------------------------------------------------------------ intrinsics

struct IntrinsicsCliOptions {
  std::string images;
  std::string board = "9x6";
  double square = 0.025;
  bool fix_aspect = false;
  std::string lens_model = "thin-prism";  ///< brown5, rational8, thin-prism or full12
  std::string charuco;                    ///< dictionary name; empty: a chessboard
  double marker = 0.0;                    ///< ChArUco marker side; 0: 0.75 of the square
  bool exact_board = false;               ///< the corners as printed: no released print
  std::string out;
  std::string json;
};

int runIntrinsics(const IntrinsicsCliOptions& o) {
  BoardSpec spec;
  if (!BoardSpec::parseSize(o.board, &spec.cols, &spec.rows))
    throw InvalidInput("--board must be COLSxROWS (" +
                       std::string(o.charuco.empty() ? "inner corners" : "squares") +
                       "), e.g. 9x6; got '" + o.board + "'");
  if (!(o.square > 0)) throw InvalidInput("--square must be positive (metres)");
  spec.square = o.square;
  if (!o.charuco.empty()) {
    spec.kind = BoardSpec::Kind::Charuco;
    if (!BoardSpec::parseDictionary(o.charuco, &spec.dictionary))
      throw InvalidInput("--charuco: unknown dictionary '" + o.charuco +
                         "'; one of: " + BoardSpec::dictionaryNames());
    spec.marker = o.marker > 0 ? o.marker : 0.75 * o.square;
  } else if (o.marker > 0) {
    throw InvalidInput("--marker needs --charuco (a chessboard has no markers)");
  }
  if (const std::string why = spec.invalidReason(); !why.empty())
    throw InvalidInput("--board/--square/--marker/--charuco: " + why);
  std::vector<cv::String> files;
  cv::glob(o.images, files, false);
  if (files.empty()) throw InvalidInput("no images match '" + o.images + "'");
  std::sort(files.begin(), files.end());
  std::vector<BoardView> views;
  std::vector<RejectedView> rejected;
  cv::Size size;
  for (const cv::String& f : files) {
    const cv::Mat img = cv::imread(f, cv::IMREAD_GRAYSCALE);
    const std::string name = fs::path(f).filename().string();
    if (img.empty()) {
      rejected.push_back({name, "cannot be read as an image"});
      continue;
    }
    if (size.area() == 0) size = img.size();
    if (img.size() != size) {
      rejected.push_back({name, "image size differs from the first image"});
      continue;
    }
    const BoardDetection d = detectBoard(img, spec);
    if (!d.found) {
      rejected.push_back({name, d.reason});
      continue;
    }
    BoardView v;
    v.name = name;
    v.image_points = d.corners;
    const auto all = spec.objectPoints();
    for (int id : d.ids) v.object_points.push_back(all[static_cast<size_t>(id)]);
    views.push_back(v);
    std::cout << "  " << name << ": " << d.corners.size() << " corners\n";
  }
  for (const RejectedView& r : rejected)
    std::cout << "  " << r.name << ": refused: " << r.reason << "\n";
  if (views.empty())
    throw InvalidInput("no " + o.board + (o.charuco.empty() ? " chessboard" : " ChArUco board") +
                       " found in any of the " + std::to_string(files.size()) +
                       " images matching '" + o.images + "' (check --board" +
                       (o.charuco.empty() ? "" : ", --charuco") + " and the images)");
  IntrinsicsOptions io;
  io.fix_aspect_ratio = o.fix_aspect;
  io.thin_prism = o.lens_model == "thin-prism" || o.lens_model == "full12";
  io.rational_model = o.lens_model == "rational8" || o.lens_model == "full12";
  io.release_points = !o.exact_board;
  const IntrinsicsResult r = calibrateIntrinsics(views, size, io, rejected);
  saveOpenCvIntrinsics(o.out, r, spec, io);
  nlohmann::json j = {{"image_width", r.camera.width},
                      {"image_height", r.camera.height},
                      {"fx", r.camera.fx},
                      {"fy", r.camera.fy},
                      {"cx", r.camera.cx},
                      {"cy", r.camera.cy},
                      {"dist", r.camera.dist},
                      {"rms", r.rms},
                      {"rms_nominal_board", r.rms_nominal},
                      {"views_used", r.used.size()},
                      {"thin_prism", r.thin_prism},
                      {"board_released", r.board.released()},
                      {"board_print_rms_mm", 1e3 * r.board.printRms()},
                      {"board_flatness_max_mm", 1e3 * r.board.flatnessMax()}};
  j["views_rejected"] = nlohmann::json::array();
  for (const RejectedView& v : r.rejected) j["views_rejected"].push_back(v.name);
  for (const RejectedView& v : r.rejected) j["views_rejected_reasons"][v.name] = v.reason;
  writeJson(o.json, j);
  const std::string prism_note =
      io.thin_prism && !r.thin_prism
          ? " (the thin-prism terms need " + std::to_string(io.thin_prism_min_views) + " views)"
          : "";
  const std::string print_note =
      o.exact_board        ? "; the board taken as printed exactly (--exact-board)"
      : r.board.released() ? "; " + r.board.summary()
                           : "; the board's print not released (it needs " +
                                 std::to_string(io.release_min_views) + " views)";
  std::printf(
      "wrote %s: fx %.2f fy %.2f cx %.2f cy %.2f, RMS %.3f px over %zu views (%zu refused; %.3f px "
      "on the nominal board); %zu distortion coefficients%s%s\n",
      o.out.c_str(), r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy, r.rms, r.used.size(),
      r.rejected.size(), r.rms_nominal, r.camera.dist.size(), prism_note.c_str(),
      print_note.c_str());
  return 0;
}

// ------------------------------------------------------------------ projector --graycode

struct GrayCodeCliOptions {
  bool graycode = false;
  std::string captures;
  bool sim = false;
  std::string scene = "calibration";
  std::uint64_t seed = 1;
  int poses = 0;
  std::string save_captures;
  bool force = false;
  bool factory_camera = false;
  std::string projector = "1280x800";
  std::string board = "9x6";
  double square = 0.025;
  std::string camera;
  std::string out;
  std::string json;
  // Whether these were given (with --sim they come from the scene).
  bool projector_given = false, board_given = false, square_given = false;
};

// A camera file in OpenCV's calibration-sample layout (what `air calibrate intrinsics` writes).
PinholeCamera loadOpenCvCamera(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw FileError(path, "", "cannot be opened");
  } catch (const cv::Exception& e) {
    throw FileError(path, "", std::string("not OpenCV YAML: ") + e.err);
  }
  PinholeCamera c;
  cv::Mat k;
  cv::Mat d;
  try {
    if (fs["camera_matrix"].empty()) throw FileError(path, "camera_matrix", "missing");
    fs["camera_matrix"] >> k;
    if (!fs["distortion_coefficients"].empty()) fs["distortion_coefficients"] >> d;
  } catch (const cv::Exception& e) {
    throw FileError(path, "camera_matrix", std::string("malformed: ") + e.err);
  }
  if (k.rows != 3 || k.cols != 3) throw FileError(path, "camera_matrix", "must be 3x3");
  k.convertTo(k, CV_64F);
  if (fs["image_width"].empty() || fs["image_height"].empty())
    throw FileError(path, "image_width", "image_width and image_height are needed");
  c.width = static_cast<int>(fs["image_width"]);
  c.height = static_cast<int>(fs["image_height"]);
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
  if (!d.empty()) {
    d.convertTo(d, CV_64F);
    c.dist.assign(d.begin<double>(), d.end<double>());
  }
  const std::string why = c.invalidReason();
  if (!why.empty()) throw FileError(path, "camera_matrix", why);
  return c;
}

nlohmann::json grayCodeJson(const GrayCodeCalibration& r) {
  const GrayCodeSummary s = summarizeGrayCodeCalibration(r);
  auto lens = [](const GrayCodeSummary::Lens& l) {
    return nlohmann::json{{"fx", l.fx}, {"fy", l.fy}, {"cx", l.cx}, {"cy", l.cy}, {"dist", l.dist}};
  };
  nlohmann::json j = {
      {"camera", lens(s.camera)},
      {"projector", lens(s.projector)},
      {"camera_from_projector",
       {{"R", s.camera_from_projector.R}, {"t", s.camera_from_projector.t}}},
      {"rms", {{"camera", s.rms.camera}, {"projector", s.rms.projector}, {"stereo", s.rms.stereo}}},
      {"seconds", s.seconds}};
  j["camera_fixed"] = r.camera_fixed;
  j["poses"] = nlohmann::json::array();
  for (const GrayCodePoseReport& p : r.poses)
    j["poses"].push_back({{"name", p.name},
                          {"used", p.used},
                          {"reason", p.reason},
                          {"corners_found", p.corners_found},
                          {"corners_used", p.corners_used},
                          {"camera_rms", p.camera_rms},
                          {"projector_rms", p.projector_rms}});
  return j;
}

void printGrayCodeResult(const std::string& out, const GrayCodeCalibration& r) {
  const GrayCodeSummary s = summarizeGrayCodeCalibration(r);
  std::printf(
      "wrote %s: projector fx %.2f fy %.2f cx %.2f cy %.2f; RMS camera %.3f, projector "
      "%.3f, stereo %.3f px (%.2f s)\n",
      out.c_str(), s.projector.fx, s.projector.fy, s.projector.cx, s.projector.cy, s.rms.camera,
      s.rms.projector, s.rms.stereo, s.seconds);
}

// A camera file in OpenCV's calibration-sample layout, written for a capture folder.
void saveOpenCvCamera(const std::string& path, const PinholeCamera& c, const std::string& note) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) throw FileError(path, "", "cannot be written");
  fs << "note" << note;
  fs << "image_width" << c.width << "image_height" << c.height;
  fs << "camera_matrix" << cv::Mat(c.cameraMatrix());
  fs << "distortion_coefficients" << c.distCoeffs();
}

void writePose(const fs::path& dir, const GrayCodePose& pose) {
  const fs::path folder = dir / pose.name;
  std::error_code ec;
  fs::create_directories(folder, ec);
  for (size_t i = 0; i < pose.images.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%03zu.png", i);
    const std::string path = (folder / name).string();
    bool ok = false;
    try {
      ok = cv::imwrite(path, pose.images[i]);
    } catch (const cv::Exception& e) {
      throw FileError(path, "", std::string("cannot be written: ") + e.err);
    }
    if (!ok) throw FileError(path, "", "cannot be written");
  }
}

// --sim: the capture runs live on the virtual rig's ports (the code path of a real rig), then
// calibrates and compares with the scene's truth.
int runGrayCodeSim(const GrayCodeCliOptions& o) {
  if (!o.captures.empty())
    throw InvalidInput(
        "--captures and --sim exclude each other: --sim captures from the virtual rig");
  if (o.projector_given || o.board_given || o.square_given)
    throw InvalidInput(
        "with --sim the projector, board and square come from the scene: drop --projector, "
        "--board and --square");
  if (o.factory_camera && !o.camera.empty())
    throw InvalidInput("--camera and --factory-camera exclude each other");
  const auto t0 = std::chrono::steady_clock::now();
  sim::VirtualRig rig(sim::loadScene(o.scene), o.seed);
  sim::SimGrayCodeOptions opt;
  opt.poses = o.poses;
  if (!o.camera.empty()) opt.camera = loadOpenCvCamera(o.camera);
  if (o.factory_camera) opt.camera = rig.front().intrinsics().color;
  if (!o.save_captures.empty()) {
    // The folder describes itself from the start: the truth, the camera, then each pose as it
    // is accepted (kept when the calibration refuses, to look at what went wrong).
    prepareOutputFolder(o.save_captures, o.force);
    const fs::path dir(o.save_captures);
    rig.truth().save((dir / "true_rig.yaml").string());
    if (opt.camera)
      saveOpenCvCamera((dir / "camera.yaml").string(), *opt.camera,
                       o.factory_camera ? "the front color camera's factory intrinsics"
                                        : "the camera intrinsics given to the capture");
    opt.on_pose = [dir](const GrayCodePose& p) { writePose(dir, p); };
  }
  opt.on_capture = [](const WizardStep& step, const CaptureVerdict& v) {
    const StepProgress p = step.progress();
    std::cout << "  [" << p.accepted << "/" << p.needed << "] "
              << (v.accepted ? "accepted: " : "refused: ") << v.reason << "\n"
              << std::flush;
  };
  const sim::SimGrayCodeResult r = sim::calibrateGrayCodeOnVirtualRig(rig, opt);
  saveGrayCodeCalibration(o.out, r.calibration);
  nlohmann::json j = grayCodeJson(r.calibration);
  j["command"] = "calibrate projector --graycode --sim";
  j["scene"] = rig.scene().name;
  j["seed"] = o.seed;
  j["captures"] = r.captures;
  j["captures_refused"] = r.rejected;
  j["captures_dir"] = o.save_captures;
  j["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json err;
  for (const auto& [key, value] : r.errors.table()) err[key] = value;
  j["errors_vs_truth"] = err;
  j["targets_missed"] = nlohmann::json::array();
  int missed = 0;
  for (const report::Target& t : report::calibrationTargets())
    if (err.contains(t.key) && err[t.key].get<double>() > t.limit) {
      j["targets_missed"].push_back(t.key);
      ++missed;
    }
  if (r.calibration.projector_rms > 0.3) {
    j["targets_missed"].push_back("rms_projector");
    ++missed;
  }
  writeJson(o.json, j);
  printGrayCodeResult(o.out, r.calibration);
  std::printf(
      "against the virtual rig's truth: projector fx %.3f%%, cx %.2f px, cy %.2f px, "
      "camera_from_projector %.4f deg, %.3f mm; %s\n",
      r.errors.projector_fx_pct, r.errors.projector_cx_px, r.errors.projector_cy_px,
      r.errors.projector_rotation_deg, r.errors.projector_translation_mm,
      missed == 0 ? "every accuracy target met"
                  : (std::to_string(missed) + " accuracy targets missed").c_str());
  return 0;
}

int runGrayCode(const GrayCodeCliOptions& o) {
  if (!o.graycode)
    throw InvalidInput(
        "calibrate projector needs --graycode here (the Kimura method runs in "
        "`calibrate all`, which drives the platform)");
  if (o.sim) return runGrayCodeSim(o);
  if (o.captures.empty())
    throw InvalidInput("calibrate projector --graycode needs --captures DIR (or --sim)");
  if (o.factory_camera)
    throw InvalidInput("--factory-camera needs --sim (a capture folder names no device)");
  if (!o.save_captures.empty()) throw InvalidInput("--save-captures needs --sim");
  GrayCodeCalibrationOptions opt;
  if (!BoardSpec::parseSize(o.board, &opt.board.cols, &opt.board.rows))
    throw InvalidInput("--board must be COLSxROWS (inner corners), e.g. 9x6; got '" + o.board +
                       "'");
  if (!BoardSpec::parseSize(o.projector, &opt.projector.width, &opt.projector.height))
    throw InvalidInput("--projector must be WIDTHxHEIGHT in pixels, e.g. 1280x800; got '" +
                       o.projector + "'");
  if (!(o.square > 0)) throw InvalidInput("--square must be positive");
  opt.board.square = o.square;
  if (!o.camera.empty()) opt.camera = loadOpenCvCamera(o.camera);
  const GrayCodeCaptureFolder capture = scanGrayCodeCapture(o.captures, opt.projector);
#ifdef __GLIBC__
  // Hundreds of same-size images are allocated and freed: glibc's defaults hand each back to the
  // kernel (mmap above its threshold, heap trimming) and take fresh zeroed pages for the next.
  // Kept instead, this process (it ends with the command) spent 0.3 s in the kernel against
  // 0.7 and took 1.55 s against 2.0 on 5 poses of 1280x1024 PNGs, for ~25 MiB more at its peak.
  mallopt(M_MMAP_THRESHOLD, 8 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
  std::cout << o.captures << ": " << describeGrayCodeCapture(capture) << "\n";
  const GrayCodeCalibration r = calibrateGrayCodeCapture(capture, opt);
  for (const GrayCodePoseReport& p : r.poses)
    std::cout << "  " << p.name << ": " << (p.used ? "used" : "not used: " + p.reason) << ", "
              << p.corners_used << " of " << p.corners_found << " corners mapped\n";
  saveGrayCodeCalibration(o.out, r);
  nlohmann::json j = grayCodeJson(r);
  j["command"] = "calibrate projector --graycode";
  j["captures_dir"] = o.captures;
  writeJson(o.json, j);
  printGrayCodeResult(o.out, r);
  return 0;
}

void attach(CLI::App& sub, Action& chosen) {
  sub.require_subcommand(1);
  {
    auto o = std::make_shared<AllOptions>();
    CLI::App* all = sub.add_subcommand("all",
                                       "Every calibration step in turn (--sim: hands-free "
                                       "on the virtual rig)");
    all->add_flag("--sim", o->sim, "Run on the virtual rig, moving its boards and motors");
    all->add_option("--scene", o->scene, "Calibration scene (name or .yaml)")
        ->capture_default_str();
    all->add_option("--out", o->out,
                    "rig.yaml to write (kept as .bak when it exists; never "
                    "touched when the calibration fails)")
        ->required()
        ->type_name("FILE");
    all->add_option("--report", o->report, "Folder for report.md and plots")->type_name("DIR");
    all->add_flag("--quiet", o->quiet, "Print only the result");
    all->add_flag("--factory-intrinsics", o->factory_intrinsics,
                  "Trust the RGB-D cameras' factory models (skip the colour intrinsics and "
                  "depth-to-colour steps of both cameras): the paper's assumption, a baseline");
    all->add_option("--seed", o->seed,
                    "Seed of the virtual rig: its noise and its devices' "
                    "factory models")
        ->capture_default_str();
    all->add_option("--pan-span-deg", o->sweep.pan_span_deg,
                    "Motor-axis sweep: pan span, symmetric about 0 (degrees)")
        ->capture_default_str();
    all->add_option("--tilt-span-deg", o->sweep.tilt_span_deg,
                    "Motor-axis sweep: tilt span, symmetric about 0 (degrees)")
        ->capture_default_str();
    all->add_option("--sweep-steps", o->sweep.steps, "Motor-axis sweep: captures per sweep")
        ->capture_default_str();
    addJsonOption(*all, o->json);
    all->callback([o, &chosen] { chosen = [o] { return runAll(*o); }; });
  }
  {
    auto o = std::make_shared<IntrinsicsCliOptions>();
    CLI::App* in = sub.add_subcommand("intrinsics", "Color camera intrinsics from board images");
    in->add_option("--images", o->images, "Glob of board images, e.g. 'captures/*.png'")
        ->required()
        ->type_name("GLOB");
    in->add_option("--board", o->board, "Inner corners COLSxROWS (ChArUco: squares)")
        ->capture_default_str();
    in->add_option("--square", o->square, "Square size in metres")->capture_default_str();
    in->add_flag("--fix-aspect-ratio", o->fix_aspect, "Keep fx/fy fixed (square pixels)");
    in->add_option("--lens-model", o->lens_model,
                   "Distortion model: brown5 (k1 k2 p1 p2 k3), rational8 (+ k4 k5 k6), "
                   "thin-prism (brown5 + s1..s4, 12 coefficients) or full12 (all of OpenCV's)")
        ->check(CLI::IsMember({"brown5", "rational8", "thin-prism", "full12"}))
        ->capture_default_str();
    in->add_option("--charuco", o->charuco,
                   "The board is a ChArUco board of this OpenCV dictionary (e.g. DICT_4X4_50); "
                   "--board then counts squares, not inner corners")
        ->type_name("DICT");
    in->add_flag("--exact-board", o->exact_board,
                 "The board's corners are where its nominal grid puts them (a glass or etched "
                 "target): do not release the print (by default every corner is estimated in the "
                 "board's plane from 15 views, as a printed board needs)");
    in->add_option("--marker", o->marker,
                   "ChArUco marker side in metres (default 0.75 of --square)");
    in->add_option("--out", o->out, "Camera YAML (OpenCV calibration-sample layout)")
        ->required()
        ->type_name("FILE");
    addJsonOption(*in, o->json);
    in->callback([o, &chosen] { chosen = [o] { return runIntrinsics(*o); }; });
  }
  {
    auto o = std::make_shared<GrayCodeCliOptions>();
    CLI::App* pr = sub.add_subcommand("projector",
                                      "Projector and camera from Gray-code captures "
                                      "of a printed chessboard (Moreno & Taubin)");
    pr->add_flag("--graycode", o->graycode, "Use Gray-code captures (required)");
    pr->add_option("--captures", o->captures,
                   "Folder with one sub-folder per board pose, each holding the camera images of "
                   "the Gray-code sequence, then one white and one black frame")
        ->type_name("DIR");
    pr->add_flag("--sim", o->sim,
                 "Capture live from the virtual rig instead: the scene's graycode_board moves "
                 "through its poses while the projector shows the sequence and the front color "
                 "camera is grabbed; the result is compared with the scene's true rig");
    pr->add_option("--scene", o->scene, "With --sim: the scene (name or .yaml)")
        ->capture_default_str();
    pr->add_option("--seed", o->seed, "With --sim: noise seed of the virtual rig")
        ->capture_default_str();
    pr->add_option("--poses", o->poses, "With --sim: board poses to capture (0: all)")
        ->capture_default_str();
    pr->add_option("--save-captures", o->save_captures,
                   "With --sim: also write the capture folder (the --captures layout) as the "
                   "poses are taken, with the scene's true_rig.yaml and, when a camera was "
                   "given, camera.yaml")
        ->type_name("DIR");
    pr->add_flag("--force", o->force, "Write --save-captures into a folder that is not empty");
    pr->add_flag("--factory-camera", o->factory_camera,
                 "With --sim: keep the front color camera's factory intrinsics fixed");
    auto* proj = pr->add_option("--projector", o->projector, "Projector resolution WxH")
                     ->capture_default_str();
    auto* board =
        pr->add_option("--board", o->board, "Inner corners COLSxROWS")->capture_default_str();
    auto* square =
        pr->add_option("--square", o->square, "Square size (metres, or the unit t is wanted in)")
            ->capture_default_str();
    pr->add_option("--camera", o->camera,
                   "Known camera intrinsics (OpenCV YAML, e.g. from `air calibrate intrinsics`) "
                   "to keep fixed; without, the camera is calibrated from the same poses")
        ->type_name("FILE.yaml");
    pr->add_option("--out", o->out, "Result YAML (camera, projector, R, T, RMS)")
        ->required()
        ->type_name("FILE.yaml");
    addJsonOption(*pr, o->json);
    pr->footer(
        "Captures come from one of two places. --captures DIR reads a folder: one sub-folder per "
        "board pose holding the camera images of OpenCV's GrayCodePattern sequence in its "
        "generate() order, then one all-white and one all-black frame, numbered in projection "
        "order (000.png, 001.png, ...). --sim captures them live from the virtual rig: its "
        "projector shows each image, the front color camera is grabbed once the image is on "
        "the screen, through the same capture step a real rig uses; the result is compared with "
        "the scene's true rig (errors_vs_truth in --json).");
    pr->callback([o, proj, board, square, &chosen] {
      o->projector_given = proj->count() > 0;
      o->board_given = board->count() > 0;
      o->square_given = square->count() > 0;
      chosen = [o] { return runGrayCode(*o); };
    });
  }
}

}  // namespace

Command calibrateCommand() {
  return {"calibrate", "Calibrate the rig: intrinsics, motor axes, rear camera, projector", attach};
}

}  // namespace air::app
