#pragma once
// What `air eval` writes for people: a markdown table and a CSV of every record, the paper's
// figure per rig and method (each scene's observer view, cropped to the projection, with the
// detected corners as red dots and where they belong as green crosses), and a bar chart of the
// mean dislocations.
#include <string>
#include <vector>

#include "runner/sim_evaluation.hpp"

namespace air::sim {

/// The markdown table (one row per scene, one column per rig and method).
std::string evalMarkdown(const std::vector<EvalRecord>& records);
/// One line per record: rig,method,scene,mean_px,max_px,corners_found,corners_total,failed.
std::string evalCsv(const std::vector<EvalRecord>& records);
/// The figure for one rig and method: the scenes side by side (BGR).
cv::Mat evalFigure(const std::vector<EvalRecord>& records, const std::string& rig,
                   EvalMethod method);

/// Writes eval.md, eval.csv, eval_<rig>_<method>.png, eval_chart_<rig>.png and
/// views/<rig>_<method>_<scene>.png (each observer view at full size, marked) into `dir`
/// (created). Returns the files written. Throws FileError naming a file it cannot write.
std::vector<std::string> writeEvalReport(const std::vector<EvalRecord>& records,
                                         const std::string& dir);

}  // namespace air::sim
