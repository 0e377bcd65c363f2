#include "report/calibration_report.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "geometry/errors.hpp"
#include "report/plot.hpp"

namespace air::report {

namespace fs = std::filesystem;

std::vector<Target> calibrationTargets() {
  const std::string gauge = "offsets are a gauge: the world frame is defined at commanded 0";
  return {{"pan_direction_deg", 0.05, ""},
          {"tilt_direction_deg", 0.05, ""},
          {"pan_point_mm", 1.0, ""},
          {"tilt_point_mm", 1.0, ""},
          {"pan_gain_pct", 0.2, ""},
          {"tilt_gain_pct", 0.2, ""},
          // Where in its dead band a servo stops varies by +-0.2 of half the band from command to
          // command: the mean hysteresis is what a calibration can find.
          {"pan_hysteresis_deg", 0.1, ""},
          {"tilt_hysteresis_deg", 0.1, ""},
          // The lag fitted at full speed absorbs where in the dead band the platform moves
          // (about 1 ms at 300 deg/s): it is the effective lag, a few ms from the servo's own.
          {"pan_lag_ms", 3.0, "effective lag at full speed"},
          {"tilt_lag_ms", 3.0, "effective lag at full speed"},
          {"pan_offset_deg", 0.05, gauge},
          {"tilt_offset_deg", 0.05, gauge},
          {"rear_rotation_deg", 0.1, ""},
          {"rear_translation_mm", 3.0, ""},
          {"projector_fx_pct", 0.5, ""},
          {"projector_fy_pct", 0.5, ""},
          {"projector_cx_px", 2.0, ""},
          {"projector_cy_px", 2.0, ""},
          {"projector_rotation_deg", 0.1, ""},
          {"projector_translation_mm", 2.0, ""},
          // The figures for the joint depth-colour calibration of the front camera.
          {"front_depth_fx_pct", 0.3, ""},
          {"front_depth_fy_pct", 0.3, ""},
          {"front_color_from_depth_rotation_deg", 0.1, ""},
          {"front_color_from_depth_translation_mm", 1.0, ""},
          // The rear Kinect 360 (640x480, a 2 % nominal model to start from) tracks a head, which
          // a few mm do not move: held to looser limits.
          {"rear_color_fx_pct", 0.5, ""},
          {"rear_depth_fx_pct", 0.5, ""},
          {"rear_color_from_depth_rotation_deg", 0.3, ""},
          {"rear_color_from_depth_translation_mm", 3.0, ""},
          {"end_to_end_max_px", 1.0,
           "a wall 2 m ahead, over the sweeps: pan -30..30 deg, tilt -20..20 deg"}};
}

namespace {

/// `v` with `digits` significant digits, or `decimals` fixed decimals when decimals >= 0.
std::string num(double v, int decimals = -1, int digits = 4) {
  char buf[48];
  if (decimals >= 0) {
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  } else {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  }
  return buf;
}

}  // namespace

std::vector<std::string> writeCalibrationReport(const std::string& dir,
                                                const std::vector<StepReport>& steps,
                                                const std::optional<RigErrors>& errors,
                                                cv::Size projector_size, const std::string& title,
                                                const std::vector<ModelRow>& models) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FileError(dir, "", "cannot create the report folder: " + ec.message());
  std::vector<std::string> written;
  std::string md = "# " + title + "\n\n";

  for (const StepReport& s : steps) {
    md += "## " + s.step + "\n\n" + s.verdict + (s.passed ? "" : " **(not passed)**") + "\n\n";
    md += "| figure | value |\n| --- | --- |\n";
    for (const auto& [name, value] : s.figures) md += "| " + name + " | " + num(value) + " |\n";
    md += "\n";
    if (!s.per_capture_px.empty()) {
      std::vector<std::string> labels;
      // The depth steps' per-capture figure is the depth's distance to the board plane.
      const bool depth = s.step.find("_depth") != std::string::npos;
      const std::string unit = depth ? "mm" : "px";
      Series rms{
          depth ? "depth plane RMS (mm)" : "reprojection RMS (px)", {}, cv::Scalar(200, 110, 40)};
      for (const auto& [label, v] : s.per_capture_px) {
        labels.push_back(label);
        rms.values.push_back(v);
      }
      std::vector<Series> all = {rms};
      for (const auto& [name, values] : s.series)
        if (name.find("per-capture RMS") != std::string::npos && values.size() == labels.size())
          all.push_back({name, values, cv::Scalar(60, 60, 220)});
      const std::string png = s.step + "_per_view.png";
      savePng((fs::path(dir) / png).string(),
              barChart(s.step + (depth ? ": depth plane error per capture"
                                       : ": reprojection error per capture"),
                       unit, labels, all));
      written.push_back(png);
      md += "![per-capture reprojection error](" + png + ")\n\n";
      md += "| capture | RMS (" + unit + ") |\n| --- | --- |\n";
      for (const auto& [label, v] : s.per_capture_px)
        md += "| " + label + " | " + num(v, 3) + " |\n";
      md += "\n";
    }
    // The depth camera's depth against range and the correction fitted to it.
    {
      const std::vector<double>* z = nullptr;
      const std::vector<double>* measured = nullptr;
      const std::vector<double>* correction = nullptr;
      for (const auto& [name, values] : s.series) {
        if (name == "depth against range: bin centre (m)") z = &values;
        if (name == "depth against range: measured minus board (mm)") measured = &values;
        if (name == "depth against range: correction (mm)") correction = &values;
      }
      if (z && measured && correction && !z->empty()) {
        const std::string png = s.step + "_range_bias.png";
        savePng((fs::path(dir) / png).string(),
                xyChart(s.step + ": depth on the boards against range", "depth (m)",
                        "measured minus board (mm)", *z,
                        {{"boards' depth, mean per 5 cm", *measured, cv::Scalar(200, 110, 40)},
                         {"depth correction", *correction, cv::Scalar(40, 40, 220)}}));
        written.push_back(png);
        md += "![depth against range](" + png + ")\n\n";
      }
    }
    for (const auto& [name, values] : s.series) {
      if (name.find("axis residual") == std::string::npos || values.empty()) continue;
      std::vector<std::string> labels;
      for (size_t i = 0; i < values.size(); ++i)
        labels.push_back("capture " + std::to_string(i + 1));
      const std::string png =
          s.step + "_" + (name.find("pan") == 0 ? "pan" : "tilt") + "_axis_fit.png";
      savePng((fs::path(dir) / png).string(),
              barChart(name + ": angle between each capture's rotation axis and the fit", "deg",
                       labels, {{name, values, cv::Scalar(40, 150, 60)}}));
      written.push_back(png);
      md += "![" + name + "](" + png + ")\n\n";
    }
    if (!s.error_at.empty()) {
      const std::string png = s.step + "_error_map.png";
      savePng((fs::path(dir) / png).string(),
              vectorMap(s.step + ": reprojection residuals over the projector image",
                        projector_size, s.error_at, s.error_vec, 100.0));
      written.push_back(png);
      md += "![projector error map](" + png + ")\n\n";
    }
  }

  if (!models.empty()) {
    md +=
        "## Camera models: factory, estimate, truth\n\nWhat each RGB-D camera reported before "
        "calibrating (its factory model), what the calibration found, and (on the virtual rig) "
        "the truth.\n\n| quantity | factory | estimate | truth | factory error | estimate error "
        "|\n| --- | --- | --- | --- | --- | --- |\n";
    for (const ModelRow& r : models)
      md += "| " + r.name + " | " + num(r.factory, -1, 7) + " | " + num(r.estimate, -1, 7) + " | " +
            num(r.truth, -1, 7) + " | " + num(r.factory - r.truth, -1, 3) + " | " +
            num(r.estimate - r.truth, -1, 3) + " |\n";
    md += "\n";
  }
  if (errors) {
    md +=
        "## Against the true rig\n\nThe scene's true rig, re-expressed in the calibration's "
        "gauge (world = front camera at commanded pan = tilt = 0).\n\n";
    md += "| quantity | error | target | |\n| --- | --- | --- | --- |\n";
    const auto table = errors->table();
    int failed = 0;
    for (const Target& t : calibrationTargets()) {
      for (const auto& [key, value] : table) {
        if (key != t.key) continue;
        const bool ok = value <= t.limit;
        if (!ok) ++failed;
        md += "| " + key + " | " + num(value, 4) + " | <= " + num(t.limit) + " | " +
              (ok ? "ok" : "**over**") + (t.note.empty() ? "" : " (" + t.note + ")") + " |\n";
      }
    }
    md += "\n" +
          std::string(failed == 0 ? "Every target met."
                                  : std::to_string(failed) + " targets missed.") +
          "\n";
  }
  const std::string path = (fs::path(dir) / "report.md").string();
  std::ofstream out(path);
  out << md;
  if (!out) throw FileError(path, "", "cannot be written");
  written.insert(written.begin(), "report.md");
  return written;
}

}  // namespace air::report
