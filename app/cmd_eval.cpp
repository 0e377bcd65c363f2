// air eval: the paper's evaluation (§4) on the virtual rig: checkerboard corner dislocation
// per scene, method and rig, with a markdown table, a CSV and the paper's figure.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "geometry/errors.hpp"
#include "rig/rig_calibration.hpp"
#include "runner/eval_report.hpp"
#include "runner/sim_evaluation.hpp"
#include "sim_helpers.hpp"

namespace air::app {

namespace {

struct EvalCliOptions {
  std::string rig;
  std::vector<std::string> scenes;
  std::vector<std::string> methods;
  std::vector<std::string> eyes;
  std::string baseline;
  bool no_true_rig = false;
  std::string out = "out/eval";
  bool force = false;
  std::uint64_t seed = 1;
  std::string seeds;  // "1-5" or "1,3,4": a report per seed and their summary
  std::string json;
};

void writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw FileError(path, "", "could not be written");
}

// "--seeds 1-5" or "1,3,4" (ranges and single seeds, comma-separated), in order, each once.
std::vector<std::uint64_t> parseSeeds(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return InvalidInput("--seeds '" + text + "': " + why +
                        " (give a range like 1-5 or a list like 1,3,4)");
  };
  std::vector<std::uint64_t> seeds;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    const std::size_t dash = item.find('-');
    const auto number = [&](const std::string& t) -> std::uint64_t {
      if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 9)
        throw bad("'" + t + "' is not a seed");
      return std::stoull(t);
    };
    const std::uint64_t first = number(item.substr(0, dash));
    const std::uint64_t last = dash == std::string::npos ? first : number(item.substr(dash + 1));
    if (last < first) throw bad("the range " + item + " runs backwards");
    if (last - first >= 100) throw bad("more than 100 seeds");
    for (std::uint64_t s = first; s <= last; ++s)
      if (std::find(seeds.begin(), seeds.end(), s) == seeds.end()) seeds.push_back(s);
  }
  if (seeds.empty()) throw bad("no seed");
  if (seeds.size() > 100) throw bad("more than 100 seeds");
  return seeds;
}

int run(const EvalCliOptions& o) {
  sim::EvalOptions eo;
  if (!o.scenes.empty()) eo.scenes = o.scenes;
  if (!o.methods.empty()) {
    eo.methods.clear();
    for (const std::string& m : o.methods) eo.methods.push_back(sim::evalMethodFromString(m));
  }
  if (!o.eyes.empty()) {
    eo.eyes.clear();
    for (const std::string& e : o.eyes) eo.eyes.push_back(sim::evalEyeFromString(e));
  }
  if (!o.baseline.empty()) {
    if (o.rig.empty()) throw InvalidInput("--baseline-rig needs --rig FILE (the rig it is beside)");
    eo.baseline = RigCalibration::load(o.baseline);
  }
  if (!o.rig.empty()) {
    eo.calibrated = RigCalibration::load(o.rig);
  } else if (o.no_true_rig) {
    throw InvalidInput("--no-true-rig needs --rig FILE (a calibrated rig to evaluate)");
  }
  eo.true_rig = !o.no_true_rig;
  eo.seed = o.seed;
  const std::vector<std::uint64_t> seeds =
      o.seeds.empty() ? std::vector<std::uint64_t>{o.seed} : parseSeeds(o.seeds);
  prepareOutputFolder(o.out, o.force);
  std::vector<sim::SeedRun> runs;
  std::vector<std::string> files;
  for (const std::uint64_t seed : seeds) {
    eo.seed = seed;
    const std::string tag = o.seeds.empty() ? "" : "seed " + std::to_string(seed) + ": ";
    eo.on_progress = [tag](std::size_t done, std::size_t total, const std::string& what) {
      std::cerr << "[" << tag << done << "/" << total << "] " << what << "\n";
    };
    sim::SeedRun run{seed, sim::runEvaluation(eo)};
    const std::string dir =
        o.seeds.empty()
            ? o.out
            : (std::filesystem::path(o.out) / ("seed_" + std::to_string(seed))).string();
    for (const std::string& f : sim::writeEvalReport(run.records, dir)) files.push_back(f);
    if (o.seeds.empty()) std::cout << sim::evalMarkdown(run.records);
    for (sim::EvalRecord& r : run.records) r.observer_view.release();  // written; not kept
    runs.push_back(std::move(run));
  }
  if (!o.seeds.empty()) {
    const auto path = [&](const char* name) {
      return (std::filesystem::path(o.out) / name).string();
    };
    writeTextFile(path("eval_seeds.md"), sim::evalSeedsMarkdown(runs));
    writeTextFile(path("eval_seeds.csv"), sim::evalSeedsCsv(runs));
    files.push_back(path("eval_seeds.md"));
    files.push_back(path("eval_seeds.csv"));
    std::cout << sim::evalSeedsMarkdown(runs);
  }
  std::cout << "eval: wrote";
  for (const std::string& f : files) std::cout << " " << f;
  std::cout << "\n";

  nlohmann::json list = nlohmann::json::array();
  for (const sim::SeedRun& run : runs)
    for (const sim::EvalRecord& r : run.records) {
      nlohmann::json rec = {{"seed", run.seed},
                            {"rig", r.rig},
                            {"method", sim::toString(r.method)},
                            {"scene", r.scene},
                            {"eye", r.eye},
                            {"mean_px", r.dislocation.mean_px},
                            {"p95_px", r.dislocation.p95_px},
                            {"max_px", r.dislocation.max_px},
                            {"corners_found", r.dislocation.corners_found},
                            {"corners_lit", r.dislocation.corners_lit},
                            {"coverage", r.dislocation.coverage},
                            {"corners_shadow", r.dislocation.corners_shadow},
                            {"shadow_fraction", r.dislocation.shadowFraction()},
                            {"shadow_found", r.dislocation.shadow_found},
                            {"corners_total", r.dislocation.corners_total},
                            {"failed", r.dislocation.failed}};
      if (r.method == sim::EvalMethod::Tracked) rec["eye_error_m"] = r.eye_error_m;
      if (!r.status.empty()) rec["status"] = r.status;
      list.push_back(rec);
    }
  writeJson(o.json, list);
  return 0;
}

void attach(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<EvalCliOptions>();
  sub.add_option("--rig", o->rig,
                 "A calibrated rig.yaml (e.g. from `air calibrate all --sim`): rows `calibrated`")
      ->type_name("FILE");
  sub.add_option("--baseline-rig", o->baseline,
                 "A second rig.yaml evaluated beside --rig (rows `baseline`), e.g. from "
                 "`air calibrate all --sim --factory-intrinsics`")
      ->type_name("FILE");
  sub.add_flag("--no-true-rig", o->no_true_rig, "Only the calibrated (and baseline) rigs' rows");
  sub.add_option("--scenes", o->scenes,
                 "Scenes to run (default: the paper's six, then the three real-geometry scenes "
                 "eval_real_boxes, eval_real_stacked, eval_real_cylinders)")
      ->delimiter(',');
  sub.add_option("--methods", o->methods,
                 "Methods: none, raw, filled, fused, tracked (default: all)")
      ->delimiter(',');
  sub.add_option("--eyes", o->eyes,
                 "Where the user stands: behind (the projector, the paper's), right and left "
                 "(0.6 m to either side), seated (0.4 m lower, 0.6 m nearer); default: all four")
      ->delimiter(',');
  sub.add_option("--out", o->out, "Folder for eval.md, eval.csv and the figures")
      ->capture_default_str();
  sub.add_flag("--force", o->force, "Write into a folder that is not empty");
  auto* seed = sub.add_option("--seed", o->seed, "Noise seed")->capture_default_str();
  sub.add_option("--seeds", o->seeds,
                 "Several seeds (1-5, or 1,3,4): each seed's report in OUT/seed_N, and "
                 "eval_seeds.md / .csv with the median and worst per row")
      ->type_name("LIST")
      ->excludes(seed);
  addJsonOption(sub, o->json);
  sub.footer(
      "The observer stands at each eye of --eyes; the base is where the corners of the "
      "checkerboard on the virtual screen should appear in its 1920x1080 view. The figure is "
      "over the corners the projector can light where the eye sees them (lit): mean, 95th "
      "percentile and max dislocation, and the coverage (lit corners found); a scene with a "
      "coverage under 95% is reported as failed. Corners in the projector's shadow are "
      "reported apart. --json FILE: a list of records {rig, method, scene, mean_px, p95_px, "
      "max_px, corners_found, corners_lit, coverage, corners_shadow, failed, ...}.");
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace

Command evalCommand() {
  return {"eval", "The paper's evaluation on the virtual rig: corner dislocation per scene",
          attach};
}

}  // namespace air::app
