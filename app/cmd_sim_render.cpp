// air sim render: renders frames of the virtual rig to image files people can look at, with the
// scene's true rig as rig.yaml.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "command.hpp"
#include "depth_images.hpp"
#include "geometry/errors.hpp"
#include "recording/format.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"
#include "sim_helpers.hpp"

namespace air::app {

namespace {

namespace fs = std::filesystem;
using SteadyClockT = std::chrono::steady_clock;

struct RenderOptions {
  std::string scene = "room";
  std::string out;
  std::uint64_t seed = 1;
  int frames = 1;
  bool force = false;
  std::string json;
};

void writeImage(const fs::path& dir, const std::string& name, const cv::Mat& image,
                nlohmann::json& files) {
  const std::string path = (dir / name).string();
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw FileError(path, "", std::string("cannot be written: ") + e.err);
  }
  if (!ok) throw FileError(path, "", "cannot be written");
  files.push_back(name);
}

struct CameraStats {
  double valid_sum = 0.0;
  std::vector<double> valid;
  double ms = 0.0;
};

int run(const RenderOptions& o) {
  if (o.frames < 1) throw InvalidInput("--frames must be at least 1");
  const auto t_start = SteadyClockT::now();
  sim::SceneDescription scene = sim::loadScene(o.scene);
  prepareOutputFolder(o.out, o.force);
  const fs::path dir(o.out);
  const auto t_setup = SteadyClockT::now();
  sim::VirtualRig rig(scene, o.seed);
  const double setup_ms = msSince<SteadyClockT>(t_setup);

  nlohmann::json files = nlohmann::json::array();
  rig.truth().save((dir / "rig.yaml").string());
  files.push_back("rig.yaml");

  CameraStats stats[2];
  double observer_ms = 0.0, write_ms = 0.0;
  nlohmann::json frame_times = nlohmann::json::array();
  for (int i = 0; i < o.frames; ++i) {
    char idx[16];
    std::snprintf(idx, sizeof idx, "%04d", i);
    const char* names[2] = {"front", "rear"};
    RgbdSource* sources[2] = {&rig.front(), &rig.rear()};
    nlohmann::json times;
    for (int c = 0; c < 2; ++c) {
      const auto t0 = SteadyClockT::now();
      const std::optional<RgbdFrame> f = sources[c]->grab();
      stats[c].ms += msSince<SteadyClockT>(t0);
      if (!f) throw DeviceError(sources[c]->name() + ": delivered no frame");
      const auto t1 = SteadyClockT::now();
      const std::string base = std::string(names[c]) + "_";
      const double valid = validDepthFraction(f->depth);
      stats[c].valid.push_back(valid);
      stats[c].valid_sum += valid;
      if (!f->depth.empty()) {
        writeImage(dir, base + "depth_" + idx + ".png", rec::quantizeDepth(f->depth), files);
        const cv::Vec2d range = previewRange(f->depth);
        writeImage(dir, base + "depth_preview_" + idx + ".png",
                   depthPreview(f->depth, range[0], range[1]), files);
      }
      if (!f->color.empty()) writeImage(dir, base + "color_" + idx + ".png", f->color, files);
      write_ms += msSince<SteadyClockT>(t1);
      times[names[c]] = f->depth_time;
    }
    const auto t2 = SteadyClockT::now();
    const cv::Mat observer = rig.renderObserver();
    observer_ms += msSince<SteadyClockT>(t2);
    const auto t3 = SteadyClockT::now();
    writeImage(dir, std::string("observer_") + idx + ".png", observer, files);
    write_ms += msSince<SteadyClockT>(t3);
    frame_times.push_back(times);
    std::cout << "rendered frame " << (i + 1) << "/" << o.frames << "  (front depth valid "
              << std::lround(100.0 * stats[0].valid.back()) << "%, rear "
              << std::lround(100.0 * stats[1].valid.back()) << "%)\n";
  }
  const double n = static_cast<double>(o.frames);
  nlohmann::json report;
  report["command"] = "sim render";
  report["scene"] = scene.name;
  report["scene_file"] = scene.file;
  report["seed"] = o.seed;
  report["frames"] = o.frames;
  report["out"] = o.out;
  report["files"] = files;
  report["frame_times_ns"] = frame_times;
  report["depth_png"] = {{"bits", 16}, {"units_per_metre", rec::kDepthScale}};
  const RgbdSource* sources[2] = {&rig.front(), &rig.rear()};
  const char* names[2] = {"front", "rear"};
  for (int c = 0; c < 2; ++c) {
    const RgbdIntrinsics in = sources[c]->intrinsics();
    report["cameras"][names[c]] = {{"source", sources[c]->name()},
                                   {"depth_size", {in.depth.width, in.depth.height}},
                                   {"color_size", {in.color.width, in.color.height}},
                                   {"valid_depth_fraction", stats[c].valid_sum / n},
                                   {"valid_depth_fraction_per_frame", stats[c].valid}};
  }
  report["timings_ms"] = {{"setup", setup_ms},
                          {"front_per_frame", stats[0].ms / n},
                          {"rear_per_frame", stats[1].ms / n},
                          {"observer_per_frame", observer_ms / n},
                          {"writing_per_frame", write_ms / n},
                          {"total", msSince<SteadyClockT>(t_start)}};
  writeJson(o.json, report);
  std::cout << "wrote " << files.size() << " files to " << o.out << "\n";
  return 0;
}

void attachRender(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<RenderOptions>();
  sub.add_option("--scene", o->scene, "Shipped scene name or scene .yaml file")
      ->capture_default_str();
  sub.add_option("--out", o->out, "Output folder")->required()->type_name("DIR");
  sub.add_option("--seed", o->seed, "Noise seed (same seed, same images)")->capture_default_str();
  sub.add_option("--frames", o->frames, "Frames to render")->capture_default_str();
  sub.add_flag("--force", o->force, "Write into a folder that is not empty");
  addJsonOption(sub, o->json);
  sub.footer(
      "Writes, per frame NNNN: {front,rear}_depth_NNNN.png (16-bit, 5000 per metre, 0 = no "
      "measurement, as TUM RGB-D), {front,rear}_depth_preview_NNNN.png (false colour over the "
      "frame's 2-98% depth range, black = no measurement), {front,rear}_color_NNNN.png, "
      "observer_NNNN.png (the user's view); and rig.yaml, the scene's true rig.");
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

void attach(CLI::App& sub, Action& chosen) {
  sub.require_subcommand(1);
  CLI::App* render =
      sub.add_subcommand("render", "Render frames of both cameras and the observer to PNG files");
  attachRender(*render, chosen);
  CLI::App* mesh = sub.add_subcommand(
      "mesh",
      "Mesh a real organised point cloud (.pcd) into a PLY a scene can stand in front of the wall");
  attachSimMesh(*mesh, chosen);
}

}  // namespace

Command simCommand() {
  return {"sim", "The virtual rig: render what it sees; mesh real captures for its scenes", attach};
}

}  // namespace air::app
