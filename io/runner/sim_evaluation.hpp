#pragma once
// The paper's evaluation (§4) on the virtual rig (`air eval`): for each scene — the flat wall
// (the base), the tilted rigid box, the curved obstacle, two complex arrangements, the deforming
// sheet — project the checkerboard through the pipeline, render the observer's view at the eye
// (1920x1080, as the paper's images), find the corners with OpenCV and report their mean
// dislocation from the base, by method and by rig.
//
// The base: where the user should see the corners, the checkerboard's corners on the virtual
// screen projected into the observer's camera at the eye. The eye, the screen (fitted once, on
// the flat wall with the true rig) and the platform pose are the same in every scene, so a
// perfect correction shows every scene exactly like the base and the figure is the paper's
// (1/N) sum |P_base - P_i|; on the flat wall it measures the pipeline's own error.
//
// Methods: `none` (the eye's image shown as it is), `raw` (correction on raw depth: the paper's
// pipeline), `filled` (with hole filling), `fused` (hole filling and fusion of views the platform
// took at other pan/tilt angles), `tracked` (as `filled`, with the eye from the head tracker
// watching a person who stands at the eye, instead of the eye given).
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/corner_dislocation.hpp"
#include "live/frame_pipeline.hpp"
#include "rig/rig_calibration.hpp"

namespace air::sim {

enum class EvalMethod { None, Raw, Filled, Fused, Tracked };
const char* toString(EvalMethod m);  ///< "none", "raw", "filled", "fused", "tracked"
/// Throws InvalidInput naming the known methods.
EvalMethod evalMethodFromString(const std::string& name);

/// The pipeline options the evaluation starts from: the defaults, with the checkerboard's margin
/// two squares wide.
FramePipelineOptions evalPipelineOptions();

/// Where the user stands, relative to the scene's eye (the paper's: nearly behind the
/// projector): `side` metres to the right (horizontally, across the view), `down` metres lower
/// and `ahead` metres nearer the scene, looking at the scene's target.
struct EvalEye {
  std::string name;
  double side = 0.0;
  double down = 0.0;
  double ahead = 0.0;
};
/// The eyes users stand at (issue 15): `behind` the projector (the scene's own eye), `right`
/// and `left`, 0.6 m to either side (an obstacle's grazing faces turn to one side or the
/// other), and `seated`, 0.4 m lower and 0.6 m nearer.
std::vector<EvalEye> defaultEvalEyes();
/// Throws InvalidInput naming the known eyes.
EvalEye evalEyeFromString(const std::string& name);

struct EvalOptions {
  /// The paper's six, then the three of real geometry (real Kinect captures).
  std::vector<std::string> scenes = {"eval_flat_wall",  "eval_tilted_box",   "eval_curved",
                                     "eval_complex_1",  "eval_complex_2",    "eval_sheet",
                                     "eval_real_boxes", "eval_real_stacked", "eval_real_cylinders"};
  std::vector<EvalMethod> methods = {EvalMethod::None, EvalMethod::Raw, EvalMethod::Filled,
                                     EvalMethod::Fused, EvalMethod::Tracked};
  /// Every scene is seen from each eye, each with its own base (the screen's corners projected
  /// into that eye); the screen is fitted once, on the flat wall from the first eye.
  std::vector<EvalEye> eyes = defaultEvalEyes();
  /// A calibrated rig (rows `calibrated`); the true rig's rows are always made.
  std::optional<RigCalibration> calibrated;
  /// A second rig evaluated beside it (rows `baseline`), e.g. the same rig calibrated with
  /// `--factory-intrinsics`: the gain of the steps it skipped is the difference of the rows.
  std::optional<RigCalibration> baseline;
  bool true_rig = true;  ///< also the rows with the scene's true rig
  std::uint64_t seed = 1;
  /// Frames through the pipeline before the measured one (the temporal filter settles).
  int warmup_frames = 4;
  /// Fusion: pan angles (degrees) the platform visits before returning to 0.
  std::vector<double> fusion_pans_deg = {-8.0, 8.0};
  /// Frames the tracker watches the person before the measured one (learning + confirmation).
  int tracking_frames = 40;
  int observer_width = 1920;
  int observer_height = 1080;
  /// Base options; each method changes what it is about. The checkerboard leaves two squares of
  /// margin inside the projection (evalPipelineOptions), so that on obstacles nearer than the
  /// wall, where the projection is smaller, every corner is still lit.
  FramePipelineOptions pipeline = evalPipelineOptions();
  CornerSearchOptions corners;
  /// Called when a record is done (progress).
  std::function<void(std::size_t done, std::size_t total, const std::string& what)> on_progress;
};

struct EvalRecord {
  std::string rig;  ///< "calibrated", "baseline" or "true"
  EvalMethod method = EvalMethod::None;
  std::string scene;
  std::string eye = "behind";  ///< EvalEye::name
  Dislocation dislocation;
  cv::Mat observer_view;          ///< the measured view (BGR)
  std::vector<cv::Point2f> base;  ///< base corners in the view
  CornerMeasurement measured;     ///< the corners found
  double eye_error_m = 0.0;       ///< `tracked`: the tracker's eye against the true eye
  std::string status;             ///< the pipeline's status line, when not empty
  /// Per base corner: whether any correction could draw it (reachableCorners): the lit corners
  /// of the figure; the others are reported apart (Dislocation::corners_shadow).
  std::vector<bool> reachable;
  int reachableCount() const;
};

class VirtualRig;

/// Which corners of the base the projector can light where the eye sees them, in the rig's
/// world as it is now: the eye's ray through the corner's pixel, and through every point of the
/// square of half-side `ring_px` about it (where the corner detector looks; sampled every 1.5 px
/// or finer), each meets a surface inside the
/// projector's image with nothing between it and the projector. A corner that fails lies in the
/// projector's shadow as the eye sees it (beside an obstacle, when the eye is not where the
/// projector is): no correction can draw it. Tells a fair evaluation scene from an unfair one.
std::vector<bool> reachableCorners(VirtualRig& rig, const Eigen::Isometry3d& world_from_eye,
                                   const PinholeCamera& eye_camera,
                                   const std::vector<cv::Point2f>& base, double ring_px);

/// Runs every scene x eye x method x rig. Throws InvalidInput / FileError for a missing scene or
/// bad options, naming them.
std::vector<EvalRecord> runEvaluation(const EvalOptions& options);

}  // namespace air::sim
