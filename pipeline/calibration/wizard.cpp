#include "calibration/wizard.hpp"

#include "geometry/errors.hpp"

namespace air {

StepReport CalibrationWizard::solve() {
  if (finished()) throw InvalidInput("calibration: every step is done");
  RigCalibration candidate = rig_;
  StepReport report = current().solve(&candidate);  // throws on refusal, rig_ untouched
  pending_ = std::move(candidate);
  pending_report_ = report;
  return report;
}

void CalibrationWizard::accept() {
  if (!pending_) throw InvalidInput("calibration: solve the step before accepting it");
  rig_ = std::move(*pending_);
  pending_.reset();
  reports_.push_back(pending_report_);
  ++index_;
}

void CalibrationWizard::redo() {
  pending_.reset();
  if (!finished()) current().reset();
}

}  // namespace air
