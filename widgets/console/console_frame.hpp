#pragma once
// What the console shows of one frame, VTK-free so it can be built, tested and timed without a
// window: the world cloud, the rig's frames and frustums, the head and the user's frustum, the
// projected footprint, the content, and the images of the side views.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "content/content_scene.hpp"
#include "rig/rig_calibration.hpp"

namespace air::console {

/// Coloured line segments in world (frames, frustums, axes, footprint), metres.
struct LineSet {
  std::vector<Eigen::Vector3f> points;           ///< two per segment
  std::vector<std::array<std::uint8_t, 3>> rgb;  ///< one per segment
  void add(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::array<std::uint8_t, 3> c);
  size_t segments() const { return rgb.size(); }
};

/// A world point cloud with colours (the front camera's depth frame).
struct WorldCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<std::uint8_t, 3>> rgb;
};

/// One step of the calibration wizard, as the console lists it.
struct WizardStepView {
  std::string title;
  std::string state;  ///< "done", "now", "to do"
};

struct WizardView {
  bool active = false;
  bool automatic = false;  ///< the virtual rig moves its boards itself
  bool graycode = false;   ///< the Gray-code projector wizard (camera = the decoded pose)
  bool finished = false;
  bool solved = false;  ///< the current step waits for accept or redo
  std::vector<WizardStepView> steps;
  int step = 0;
  std::string title;
  std::string instructions;
  int accepted = 0, needed = 0, rejected = 0;
  std::string last_verdict;  ///< "accepted: ..." or "refused: ..."
  bool last_accepted = false;
  cv::Mat camera;           ///< the last capture's camera image with the detection drawn (BGR)
  std::string report_step;  ///< the step the report (and the chart) is of
  std::string report_verdict;
  std::vector<std::pair<std::string, double>> report_figures;
  std::vector<std::pair<std::string, double>> per_capture_px;  ///< for the residual chart
  std::string saved_to;         ///< rig.yaml written at the end, empty until then
  std::string errors_vs_truth;  ///< on the virtual rig: the result against the true rig
};

struct ConsoleFrame {
  std::uint64_t index = 0;  ///< frames the engine produced so far
  WorldCloud cloud;
  LineSet lines;  ///< frames, frustums, motor axes, user frustum, footprint outline
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  bool head_valid = false;
  double head_radius = 0.1;
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  std::shared_ptr<const ContentScene> content;  ///< the content in world (shared between frames)
  std::uint64_t content_version = 0;            ///< changes whenever `content` does
  bool content_inside = false;                  ///< seen from inside (the panorama's sphere)
  cv::Mat projector_image;                      ///< BGR, the projector's size
  cv::Mat preview;     ///< the projector image at most 480 px wide, for the console's preview
  cv::Mat rear_view;   ///< BGR: rear depth, people tinted, head boxed
  std::string status;  ///< the pipeline's status ("" when all is well)
  std::vector<std::pair<std::string, double>> stage_ms;  ///< per stage, this frame
  double loop_fps = 0.0;                                 ///< frame loop rate (last second)
  int dropped_frames = 0;                                ///< sensor frames the loop missed
  std::string device_state;                              ///< e.g. "virtual rig: living_room"
  std::string calibration_state;                         ///< where the rig came from
  PanTilt angles;                                        ///< commanded, radians
  WizardView wizard;
};

/// `v` with `digits` decimals, for the console's texts.
std::string fixedDigits(double v, int digits);

/// The lines of a rig's frames for one platform pose: world axes, the front camera's and the
/// projector's frames and frustums (to `range` metres), the rear camera's, both motor axes.
LineSet rigLines(const RigCalibration& rig, const PanTilt& angles, double range = 1.0);
/// The user's view frustum: the eye to the four corners of the virtual screen (lower left,
/// lower right, upper left given; the fourth follows).
void addUserFrustum(LineSet* lines, const Eigen::Vector3d& eye, const Eigen::Vector3d& lower_left,
                    const Eigen::Vector3d& lower_right, const Eigen::Vector3d& upper_left);

/// The front depth frame in world, the camera's depth correction taken out. Colours come from
/// `color` (BGR, the front colour camera) where given, else from height (a blue-to-yellow ramp).
/// `stride` keeps every n-th pixel.
WorldCloud worldCloud(const cv::Mat& depth, const cv::Mat& color, const RgbdIntrinsics& camera,
                      const Eigen::Isometry3d& world_from_front, const Eigen::Vector3d& world_up,
                      int stride = 1);

/// The projected footprint: the outline of the cloud points the projector lights, found on a
/// coarse grid of the projector image, as line segments (yellow). Also tints the lit points
/// with what the projector shows there when `image` is given.
void addFootprint(LineSet* lines, WorldCloud* cloud, const PinholeCamera& projector,
                  const Eigen::Isometry3d& world_from_projector, const cv::Mat& image);

}  // namespace air::console
