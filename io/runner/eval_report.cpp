#include "runner/eval_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "geometry/errors.hpp"
#include "report/plot.hpp"

namespace air::sim {

namespace {

std::string fixed(double v, int digits) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", digits, v);
  return text;
}

std::string percent(double fraction) {
  return fixed(100.0 * fraction, 0) + "%";
}

// Mean (95th percentile, max) over the lit corners, and their coverage; a failed scene's mean is
// not a result: its coverage only.
std::string cell(const EvalRecord& r) {
  const Dislocation& d = r.dislocation;
  if (d.failed)
    return "failed (" + std::to_string(d.corners_found) + "/" + std::to_string(d.corners_lit) +
           " lit)";
  return fixed(d.mean_px, 2) + " (" + fixed(d.p95_px, 2) + ", " + fixed(d.max_px, 2) + "; " +
         percent(d.coverage) + ")";
}

std::vector<std::string> uniqueInOrder(const std::vector<EvalRecord>& records,
                                       std::string (*key)(const EvalRecord&)) {
  std::vector<std::string> out;
  for (const EvalRecord& r : records)
    if (std::find(out.begin(), out.end(), key(r)) == out.end()) out.push_back(key(r));
  return out;
}

// A row of the tables: the scene, and the eye when it is not the scene's own.
std::string sceneOf(const EvalRecord& r) {
  return r.eye == "behind" ? r.scene : r.scene + " (" + r.eye + " eye)";
}
std::string rigOf(const EvalRecord& r) {
  return r.rig;
}
std::string methodOf(const EvalRecord& r) {
  return toString(r.method);
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw FileError(path, "", "could not be written");
}

}  // namespace

std::string evalMarkdown(const std::vector<EvalRecord>& records) {
  const auto scenes = uniqueInOrder(records, sceneOf);
  const auto rigs = uniqueInOrder(records, rigOf);
  const auto methods = uniqueInOrder(records, methodOf);
  std::ostringstream md;
  md << "# Distortion-correction evaluation (paper §4)\n\n"
     << "Dislocation, in pixels of the 1920x1080 observer view, of the projected "
        "checkerboard's corners from where the user should see them, over the corners the "
        "projector can light where the eye sees them (lit): mean (95th percentile, max; "
        "coverage, the lit corners found). A lit corner not found is a miss that counts: "
        "`failed` is a coverage under 95% (found/lit), and its mean is no result. Corners in "
        "the projector's shadow are listed apart below.\n\n| scene |";
  for (const auto& rig : rigs)
    for (const auto& m : methods) md << " " << rig << " " << m << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < rigs.size() * methods.size(); ++i) md << "---:|";
  md << "\n";
  for (const auto& scene : scenes) {
    md << "| " << scene << " |";
    for (const auto& rig : rigs)
      for (const auto& m : methods) {
        const auto it = std::find_if(records.begin(), records.end(), [&](const EvalRecord& r) {
          return sceneOf(r) == scene && r.rig == rig && m == toString(r.method);
        });
        md << " " << (it == records.end() ? std::string("-") : cell(*it)) << " |";
      }
    md << "\n";
  }
  md << "\nMethods: `none` the eye's image shown as it is; `raw` correction on raw depth (the "
        "paper's pipeline); `filled` with hole filling; `fused` with hole filling and views "
        "from other pan angles; `tracked` as filled, the eye from the head tracker.\n";
  // Corners no correction can draw (in the projector's shadow as the eye sees it): apart from
  // the figure, with the share of the board they are.
  bool header = false;
  for (const auto& scene : scenes) {
    const auto it = std::find_if(records.begin(), records.end(),
                                 [&](const EvalRecord& r) { return sceneOf(r) == scene; });
    if (it == records.end() || it->dislocation.corners_shadow == 0) continue;
    if (!header)
      md << "\nCorners in the projector's shadow as the eye sees it (no correction can draw "
            "them; not in the figures):\n";
    header = true;
    md << "- " << scene << ": " << it->dislocation.corners_shadow << " of "
       << it->dislocation.corners_total << " (" << percent(it->dislocation.shadowFraction())
       << " of the board)\n";
  }
  md << evalTargetsMarkdown(records) << evalRankingMarkdown(records);
  return md.str();
}

std::string evalTargetsMarkdown(const std::vector<EvalRecord>& records) {
  const auto isFlatBase = [](const std::string& scene) { return scene == "eval_flat_wall"; };
  std::ostringstream md;
  int rows = 0, met = 0;
  std::vector<std::string> misses;
  for (const EvalRecord& r : records) {
    if (r.method != EvalMethod::Filled) continue;
    ++rows;
    const Dislocation& d = r.dislocation;
    const double mean_target = isFlatBase(r.scene) ? 0.5 : 1.0;
    std::vector<std::string> why;
    if (d.failed) {  // one decimal: a coverage of 94.9% is a miss, not "95%"
      why.push_back("coverage " + fixed(std::floor(1000.0 * d.coverage) / 10.0, 1) + "% (" +
                    std::to_string(d.corners_found) + "/" + std::to_string(d.corners_lit) + ")");
    } else {
      if (d.mean_px > mean_target) why.push_back("mean " + fixed(d.mean_px, 2));
      if (!isFlatBase(r.scene) && d.p95_px > 2.0) why.push_back("p95 " + fixed(d.p95_px, 2));
    }
    // No correction must be failing or 10x worse than filled.
    const auto none = std::find_if(records.begin(), records.end(), [&](const EvalRecord& o) {
      return o.method == EvalMethod::None && o.scene == r.scene && o.eye == r.eye && o.rig == r.rig;
    });
    if (none != records.end() && !d.failed && !none->dislocation.failed &&
        none->dislocation.mean_px < 10.0 * d.mean_px)
      why.push_back("none only " + fixed(none->dislocation.mean_px / d.mean_px, 1) + "x worse");
    if (why.empty()) {
      ++met;
      continue;
    }
    std::string line = "- " + r.rig + " filled, " + sceneOf(r) + ": ";
    for (std::size_t i = 0; i < why.size(); ++i) line += (i ? ", " : "") + why[i];
    misses.push_back(line);
  }
  if (rows == 0) return {};
  md << "\nTargets (filled): mean <= 0.5 px on the flat wall, <= 1.0 px mean and <= 2.0 px 95th "
        "percentile on every obstacle scene, coverage >= 95% of the lit corners, `none` failing "
        "or >= 10x worse. Met by "
     << met << " of " << rows << " rows" << (misses.empty() ? ".\n" : "; missed by:\n");
  for (const std::string& m : misses) md << m << "\n";
  return md.str();
}

std::string evalRankingMarkdown(const std::vector<EvalRecord>& records) {
  // The paper's finding is a ranking on raw depth (rigid and curved obstacles worst): reported
  // here, per rig and eye, by the share of lit corners lost, then the mean.
  std::ostringstream md;
  std::vector<std::pair<std::string, std::string>> groups;  // rig, eye
  for (const EvalRecord& r : records)
    if (r.method == EvalMethod::Raw &&
        std::find(groups.begin(), groups.end(), std::make_pair(r.rig, r.eye)) == groups.end())
      groups.emplace_back(r.rig, r.eye);
  if (groups.empty()) return {};
  md << "\nRanking on raw depth, worst first (lit corners lost, then the mean; the paper found "
        "the rigid and the curved obstacles worst):\n";
  for (const auto& [rig, eye] : groups) {
    std::vector<const EvalRecord*> rows;
    for (const EvalRecord& r : records)
      if (r.method == EvalMethod::Raw && r.rig == rig && r.eye == eye) rows.push_back(&r);
    const auto lost = [](const EvalRecord* r) {
      const Dislocation& d = r->dislocation;
      return d.corners_lit > 0 ? 1.0 - d.coverage : 0.0;
    };
    std::stable_sort(rows.begin(), rows.end(), [&](const EvalRecord* a, const EvalRecord* b) {
      if (lost(a) != lost(b)) return lost(a) > lost(b);
      return a->dislocation.mean_px > b->dislocation.mean_px;
    });
    md << "- " << rig << ", " << eye << " eye:";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      md << (i ? "," : "") << " " << rows[i]->scene << " (" << percent(lost(rows[i])) << " lost";
      if (!rows[i]->dislocation.failed)
        md << ", " << fixed(rows[i]->dislocation.mean_px, 2) << " px";
      md << ")";
    }
    md << "\n";
  }
  return md.str();
}

std::string evalCsv(const std::vector<EvalRecord>& records) {
  std::ostringstream csv;
  csv << "rig,method,scene,eye,mean_px,p95_px,max_px,corners_found,corners_lit,coverage,"
         "corners_shadow,shadow_found,corners_total,failed,eye_error_m\n";
  for (const EvalRecord& r : records) {
    const Dislocation& d = r.dislocation;
    csv << r.rig << "," << toString(r.method) << "," << r.scene << "," << r.eye << ","
        << fixed(d.mean_px, 4) << "," << fixed(d.p95_px, 4) << "," << fixed(d.max_px, 4) << ","
        << d.corners_found << "," << d.corners_lit << "," << fixed(d.coverage, 4) << ","
        << d.corners_shadow << "," << d.shadow_found << "," << d.corners_total << ","
        << (d.failed ? 1 : 0) << "," << fixed(r.eye_error_m, 4) << "\n";
  }
  return csv.str();
}

cv::Mat evalFigure(const std::vector<EvalRecord>& records, const std::string& rig,
                   EvalMethod method) {
  constexpr int kTile = 640, kCols = 3;
  std::vector<cv::Mat> tiles;
  for (const EvalRecord& r : records) {
    if (r.rig != rig || r.method != method || r.observer_view.empty()) continue;
    // The projection region: the base corners' box, grown by two squares.
    const cv::Rect box = cv::boundingRect(r.base);
    const double square =
        r.base.size() > 1 ? cv::norm(r.base[1] - r.base[0]) : 0.1 * r.observer_view.cols;
    const int pad = static_cast<int>(2.0 * square);
    const cv::Rect crop =
        cv::Rect(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad) &
        cv::Rect(0, 0, r.observer_view.cols, r.observer_view.rows);
    cv::Mat tile = r.observer_view(crop).clone();
    const double s = static_cast<double>(kTile) / tile.cols;
    cv::resize(tile, tile, cv::Size(kTile, static_cast<int>(tile.rows * s)), 0, 0, cv::INTER_AREA);
    auto at = [&](cv::Point2f p) {
      return cv::Point(cvRound((static_cast<double>(p.x) - crop.x) * s),
                       cvRound((static_cast<double>(p.y) - crop.y) * s));
    };
    for (const cv::Point2f& b : r.base)
      cv::drawMarker(tile, at(b), cv::Scalar(0, 200, 0), cv::MARKER_CROSS, 9, 1);
    for (std::size_t i = 0; i < r.base.size(); ++i)
      if (r.measured.found[i])
        cv::circle(tile, at(r.measured.points[i]), 4, cv::Scalar(0, 0, 255), cv::FILLED,
                   cv::LINE_AA);
    const std::string caption = sceneOf(r) + ": " + cell(r);
    cv::rectangle(tile, cv::Rect(0, 0, kTile, 26), cv::Scalar(255, 255, 255), cv::FILLED);
    cv::putText(tile, caption, cv::Point(6, 19), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
    tiles.push_back(tile);
  }
  if (tiles.empty()) return {};
  int tile_h = 0;
  for (const cv::Mat& t : tiles) tile_h = std::max(tile_h, t.rows);
  const int rows = (static_cast<int>(tiles.size()) + kCols - 1) / kCols;
  cv::Mat figure(rows * tile_h + 40, kCols * kTile, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(figure,
              "rig: " + rig + ", method: " + toString(method) +
                  "   (red: corners found, green: where they belong)",
              cv::Point(8, 27), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const int r = static_cast<int>(i) / kCols, c = static_cast<int>(i) % kCols;
    tiles[i].copyTo(figure(cv::Rect(c * kTile, 40 + r * tile_h, kTile, tiles[i].rows)));
  }
  return figure;
}

namespace {

struct SeedsRow {
  std::string scene, rig, method;
  std::vector<double> means;  // of the seeds that did not fail
  double worst_p95 = 0.0, worst_max = 0.0, lowest_coverage = 1.0;
  int seeds = 0, failed = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<SeedsRow> seedsRows(const std::vector<SeedRun>& runs) {
  std::vector<SeedsRow> rows;
  for (const SeedRun& run : runs)
    for (const EvalRecord& r : run.records) {
      auto it = std::find_if(rows.begin(), rows.end(), [&](const SeedsRow& row) {
        return row.scene == sceneOf(r) && row.rig == r.rig && row.method == toString(r.method);
      });
      if (it == rows.end()) {
        rows.push_back({sceneOf(r), r.rig, toString(r.method), {}, 0.0, 0.0, 1.0, 0, 0});
        it = rows.end() - 1;
      }
      const Dislocation& d = r.dislocation;
      ++it->seeds;
      it->lowest_coverage = std::min(it->lowest_coverage, d.coverage);
      if (d.failed) {
        ++it->failed;
        continue;
      }
      it->means.push_back(d.mean_px);
      it->worst_p95 = std::max(it->worst_p95, d.p95_px);
      it->worst_max = std::max(it->worst_max, d.max_px);
    }
  return rows;
}

std::string seedList(const std::vector<SeedRun>& runs) {
  std::string out;
  for (const SeedRun& run : runs) out += (out.empty() ? "" : ", ") + std::to_string(run.seed);
  return out;
}

}  // namespace

std::string evalSeedsMarkdown(const std::vector<SeedRun>& runs) {
  std::ostringstream md;
  md << "# Distortion-correction evaluation over seeds " << seedList(runs) << "\n\n"
     << "Per scene, rig and method over the seeds: the mean dislocation over the lit corners, "
        "median / worst, then the worst 95th percentile and max and the lowest coverage (px "
        "of the 1920x1080 observer view). A row where a seed failed (coverage under 95% of the "
        "lit corners) says on how many; a failed view's mean is no result. Each seed's own "
        "report is in seed_N/.\n\n"
     << "| scene | rig | method | mean: median / worst | worst p95 | worst max | lowest coverage "
        "|\n|---|---|---|---:|---:|---:|---:|\n";
  for (const SeedsRow& row : seedsRows(runs)) {
    md << "| " << row.scene << " | " << row.rig << " | " << row.method << " | ";
    if (row.failed > 0) {
      md << "failed on " << row.failed << " of " << row.seeds << " | - | - | "
         << percent(row.lowest_coverage) << " |\n";
      continue;
    }
    md << fixed(median(row.means), 2) << " / "
       << fixed(*std::max_element(row.means.begin(), row.means.end()), 2) << " | "
       << fixed(row.worst_p95, 2) << " | " << fixed(row.worst_max, 2) << " | "
       << percent(row.lowest_coverage) << " |\n";
  }
  return md.str();
}

std::string evalSeedsCsv(const std::vector<SeedRun>& runs) {
  std::ostringstream csv;
  csv << "scene,rig,method,seeds,failed,mean_median_px,mean_worst_px,p95_worst_px,max_worst_px,"
         "coverage_lowest\n";
  for (const SeedsRow& row : seedsRows(runs)) {
    const double worst =
        row.means.empty() ? 0.0 : *std::max_element(row.means.begin(), row.means.end());
    csv << row.scene << "," << row.rig << "," << row.method << "," << row.seeds << "," << row.failed
        << "," << fixed(median(row.means), 4) << "," << fixed(worst, 4) << ","
        << fixed(row.worst_p95, 4) << "," << fixed(row.worst_max, 4) << ","
        << fixed(row.lowest_coverage, 4) << "\n";
  }
  return csv.str();
}

std::vector<std::string> writeEvalReport(const std::vector<EvalRecord>& records,
                                         const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FileError(dir, "", "could not be created (" + ec.message() + ")");
  std::vector<std::string> written;
  const auto path = [&](const std::string& name) { return (fs::path(dir) / name).string(); };
  writeText(path("eval.md"), evalMarkdown(records));
  written.push_back(path("eval.md"));
  writeText(path("eval.csv"), evalCsv(records));
  written.push_back(path("eval.csv"));
  // Each observer view at full resolution, for a closer look at single corners.
  fs::create_directories(fs::path(dir) / "views", ec);
  if (ec) throw FileError(path("views"), "", "could not be created (" + ec.message() + ")");
  for (const EvalRecord& r : records) {
    if (r.observer_view.empty()) continue;
    cv::Mat view = r.observer_view.clone();
    for (std::size_t i = 0; i < r.base.size(); ++i) {
      // Green cross: where the corner belongs; blue X: there, but in the projector's shadow.
      const bool reachable = r.reachable.empty() || r.reachable[i];
      cv::drawMarker(view, r.base[i], reachable ? cv::Scalar(0, 200, 0) : cv::Scalar(255, 60, 0),
                     reachable ? cv::MARKER_CROSS : cv::MARKER_TILTED_CROSS, 11, 1);
      if (r.measured.found[i])
        cv::circle(view, r.measured.points[i], 3, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
    }
    const std::string name =
        "views/" + r.rig + "_" + toString(r.method) + "_" + r.scene + "_" + r.eye + ".png";
    report::savePng(path(name), view);
    written.push_back(path(name));
  }
  const auto scenes = uniqueInOrder(records, sceneOf);
  for (const std::string& rig : uniqueInOrder(records, rigOf)) {
    std::vector<report::Series> series;
    const cv::Scalar colors[] = {
        {60, 60, 200}, {30, 140, 230}, {40, 160, 60}, {200, 120, 40}, {160, 60, 160}};
    int k = 0;
    for (const std::string& m : uniqueInOrder(records, methodOf)) {
      report::Series s;
      s.name = m;
      s.color = colors[k++ % 5];
      for (const std::string& scene : scenes) {
        const auto it = std::find_if(records.begin(), records.end(), [&](const EvalRecord& r) {
          return sceneOf(r) == scene && r.rig == rig && m == toString(r.method);
        });
        s.values.push_back(it == records.end() || it->dislocation.failed ? 0.0
                                                                         : it->dislocation.mean_px);
      }
      series.push_back(s);
      const cv::Mat figure = evalFigure(records, rig, evalMethodFromString(m));
      if (!figure.empty()) {
        std::string name = "eval_";
        name += rig;
        name += "_";
        name += m;
        name += ".png";
        report::savePng(path(name), figure);
        written.push_back(path(name));
      }
    }
    report::savePng(path("eval_chart_" + rig + ".png"),
                    report::barChart("Mean corner dislocation, " + rig + " rig (failed: 0)",
                                     "pixels", scenes, series, 1.0, "1 px"));
    written.push_back(path("eval_chart_" + rig + ".png"));
  }
  return written;
}

}  // namespace air::sim
