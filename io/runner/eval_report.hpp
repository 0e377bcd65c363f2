#pragma once
// What `air eval` writes for people: a markdown table and a CSV of every record, the paper's
// figure per rig and method (each scene's observer view, cropped to the projection, with the
// detected corners as red dots and where they belong as green crosses), and a bar chart of the
// mean dislocations.
#include <cstdint>
#include <string>
#include <vector>

#include "runner/sim_evaluation.hpp"

namespace air::sim {

/// The markdown table (one row per scene, one column per rig and method).
std::string evalMarkdown(const std::vector<EvalRecord>& records);
/// The targets' section of eval.md: which filled rows miss mean <= 0.5 px (flat wall) / 1.0 px
/// and p95 <= 2.0 px (obstacles), coverage >= 95%, or have `none` less than 10x worse.
std::string evalTargetsMarkdown(const std::vector<EvalRecord>& records);
/// The ranking's section of eval.md: per rig and eye, the scenes on raw depth, worst first
/// (lit corners lost, then the mean). Reported, never asserted (issue 15).
std::string evalRankingMarkdown(const std::vector<EvalRecord>& records);
/// One line per record: rig, method, scene, the figure (mean, p95, max, corners found and lit,
/// coverage, corners in shadow), failed and the tracked eye's error.
std::string evalCsv(const std::vector<EvalRecord>& records);
/// The figure for one rig and method: the scenes side by side (BGR).
cv::Mat evalFigure(const std::vector<EvalRecord>& records, const std::string& rig,
                   EvalMethod method);

/// One seed's records (`air eval --seeds`).
struct SeedRun {
  std::uint64_t seed = 1;
  std::vector<EvalRecord> records;
};
/// Over seeds, per scene and rig and method: the median and the worst of the mean, the worst
/// 95th percentile and max, the lowest coverage, and on how many seeds the view failed (a row
/// with a failed seed shows that, not a figure: a failed view's mean is no result).
std::string evalSeedsMarkdown(const std::vector<SeedRun>& runs);
/// One line per scene, rig and method with those figures.
std::string evalSeedsCsv(const std::vector<SeedRun>& runs);

/// Writes eval.md, eval.csv, eval_<rig>_<method>.png, eval_chart_<rig>.png and
/// views/<rig>_<method>_<scene>.png (each observer view at full size, marked) into `dir`
/// (created). Returns the files written. Throws FileError naming a file it cannot write.
std::vector<std::string> writeEvalReport(const std::vector<EvalRecord>& records,
                                         const std::string& dir);

}  // namespace air::sim
