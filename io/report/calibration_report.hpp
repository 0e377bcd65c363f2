#pragma once
// The calibration report: report.md with residual tables and verdicts, and PNG plots (per-view
// reprojection errors, axis-fit residuals, the projector error map). With a known true rig (the
// virtual rig) it adds each estimated quantity's error against the truth and its target.
#include <optional>
#include <string>
#include <vector>

#include "calibration/rig_comparison.hpp"
#include "calibration/wizard.hpp"

namespace air::report {

struct Target {
  std::string key;   ///< RigErrors::table() name
  double limit;      ///< pass when the error is at most this
  std::string note;  ///< e.g. "gauge: not observable from images"
};

/// The accuracy targets the virtual rig's calibration is held to.
std::vector<Target> calibrationTargets();

/// Writes DIR/report.md and DIR/*.png; returns the files written. Throws air::FileError.
std::vector<std::string> writeCalibrationReport(const std::string& dir,
                                                const std::vector<StepReport>& steps,
                                                const std::optional<RigErrors>& errors,
                                                cv::Size projector_size, const std::string& title,
                                                const std::vector<ModelRow>& models = {});

}  // namespace air::report
