#pragma once
// The virtual rig's scene (design.md §6): what is in the room, how it moves, and the true rig
// with its deliberate imperfections. Read from YAML by loadScene(); see resources/scenes/README.md
// for the file format.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "rig/rig_calibration.hpp"

namespace air::sim {

struct Material {
  std::string name;
  enum class Pattern { Uniform, Checker, Image };
  Pattern pattern = Pattern::Uniform;
  Eigen::Vector3f albedo{0.7f, 0.7f, 0.7f};      ///< linear RGB in [0, 1]
  Eigen::Vector3f albedo2{0.05f, 0.05f, 0.05f};  ///< second checker colour
  float square = 0.1f;     ///< checker square size, metres (surface uv is in metres)
  std::string image_path;  ///< Image: file, resolved relative to the scene file
  cv::Mat image;           ///< Image: CV_32FC3 linear RGB, loaded by loadScene
  Eigen::Vector2f image_size{1.0f, 1.0f};  ///< Image: metres covered by the whole image
};

/// Time-varying deformation of a Sheet: a travelling wave along the sheet's x, displacing it
/// along its normal: z = amplitude * sin(2 pi (x / wavelength - frequency * t)) * envelope, where
/// envelope = 1, or, when pinned_top, (y + height / 2) / height (0 at the top edge, y is down),
/// like a curtain hanging from a rod. See sheetDisplacement().
struct SheetMotion {
  double amplitude = 0.05;  ///< metres
  double wavelength = 1.0;  ///< metres
  double frequency = 0.2;   ///< Hz
  int resolution = 64;      ///< grid vertices along each side
  bool pinned_top = false;  ///< envelope grows from 0 at the top edge to 1 at the bottom
};

struct Shape {
  enum class Kind { Plane, Box, Cylinder, Sphere, Mesh, Sheet };
  Kind kind = Kind::Plane;
  std::string name;
  /// Object frame: Plane and Sheet lie in their z = 0 plane, centred, facing -z (towards a camera
  /// looking along +z); Box centred; Cylinder's axis is its y, centred; Sphere centred.
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  /// Plane/Sheet: width, height; Box: full extents x y z; Cylinder: radius, height; Sphere: radius.
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  std::string mesh_path;  ///< Mesh: OBJ/STL/PLY, resolved relative to the scene file
  double mesh_scale = 1.0;
  SheetMotion sheet;
  std::string material;  ///< name of a Material
};

/// A person walking along a polyline on the floor, at constant speed, back and forth, facing the
/// rear camera (a user watching the projection faces the rig). The body (sim/tessellation.hpp,
/// tessellatePerson) is an anthropometric one by default: legs and torso, rounded shoulders, arms
/// hanging at the sides, a neck, and a head that is an ellipsoid (longer front to back than across)
/// with a nose; `shaped` false (Imperfections::person_bodies off) gives the first wave's capped
/// cylinder with a sphere on top.
struct Person {
  std::string name;
  std::vector<Eigen::Vector3d> path;  ///< world points on the floor (at least one)
  double speed = 1.0;                 ///< m/s along the path
  double height = 1.75;               ///< metres, floor to top of head
  /// Half the shoulder breadth with the arms (metres; adults' biacromial breadth ~0.36-0.41 m plus
  /// the upper arms); the plain body's cylinder radius.
  double body_radius = 0.2;
  /// The head's size (metres): its half-length front to back; its half-breadth is 0.8 and its
  /// half-height (vertex to chin) 1.15 of it (adults: head length ~19-20 cm, breadth 15-16 cm,
  /// vertex to menton 22-24 cm). The plain body's sphere radius.
  double head_radius = 0.1;
  /// The shaped head's half-breadth and half-height as fractions of head_radius (the adult means
  /// 0.8 and 1.15; people differ by about +-0.04: head breadth SD ~0.6 cm, vertex to menton SD
  /// ~1.1 cm in ANSUR II). Not used by the plain body.
  double head_breadth_ratio = 0.8;
  double head_height_ratio = 1.15;
  /// Where the eyes sit below the top of the head, along up (anthropometric mean ~0.11 m); the
  /// truth for head tracking (personEyePosition).
  double eye_below_top = 0.11;
  /// How far the eyes sit in front of the head's vertical axis (metres, horizontally, towards
  /// what the person faces: the rear camera). Adults: 8-10 cm from the head's centre to the eyes,
  /// about a centimetre behind the brow.
  double eye_forward = 0.09;
  std::string material;
  /// The anthropometric body (true) or the plain one; loadScene sets it from
  /// Imperfections::person_bodies (on by default).
  bool shaped = false;
};

/// A printed chessboard on a rigid plate. Board frame as OpenCV's: origin at the first inner
/// corner, x along the columns, y along the rows, z into the board (its printed face looks -z).
struct Board {
  std::string name;
  int cols = 9;                          ///< inner corners along x
  int rows = 6;                          ///< inner corners along y
  double square = 0.04;                  ///< metres
  double margin = 0.03;                  ///< white border around the squares, metres
  std::vector<Eigen::Isometry3d> poses;  ///< world_from_board, one per placement
  int active_pose = 0;                   ///< -1 hides the board
  double thickness = 0.005;  ///< plate thickness behind the printed face (board +z), metres
  Eigen::Vector3f white{0.85f, 0.85f, 0.85f};  ///< printed white (squares and margin), linear RGB
  Eigen::Vector3f black{0.04f, 0.04f, 0.04f};  ///< printed black, linear RGB

  /// How far the printed face bows out of its plane at the centre (metres; > 0 towards the
  /// viewer, -z), its edges in the plane: z = -bow (1 - xi^2)(1 - eta^2), xi and eta running -1 to
  /// 1 over the board's extent (margin included). A printed board on a plate is flat to about a
  /// millimetre (Imperfections::board_warp); calibration assumes it flat.
  double bow = 0.0;

  /// Where the printer put the squares' vertices off their nominal places, in the board's plane
  /// (metres; Imperfections::board_print): (cols + 2) x (rows + 2) offsets, vertex (c, r) for
  /// c = -1..cols and r = -1..rows, row by row (c fastest). Empty: a perfect print.
  std::vector<Eigen::Vector2d> print_offsets;
  /// Which print this board is: the print's errors are drawn from it (default the board's name).
  /// A board held again under another name (a second pose set) names the first: the same print.
  std::string print;

  /// Board points of the inner corners, row by row (x fastest), as OpenCV lists them: the plane
  /// a calibration assumes (z = 0).
  std::vector<Eigen::Vector3d> cornerPoints() const;
  /// Where the print's point (x, y) really is, the bow included (board frame).
  Eigen::Vector3d surfacePoint(double x, double y) const;
  /// The print's offset at (x, y) of the board's plane: bilinear between its squares' vertices'
  /// print_offsets (each square's edges stay straight), zero outside the squares. The printed
  /// pattern's nominal point at (x, y) is, to first order, (x, y) less this.
  Eigen::Vector2d printOffset(double x, double y) const;
  /// The inner corners where the print put them (cornerPoints() plus their offsets).
  std::vector<Eigen::Vector3d> printedCornerPoints() const;
};

enum class DepthModel { KinectV2, Kinect360, Ideal };
const char* toString(DepthModel m);

/// How a colour camera forms its image from the light reaching it (Imperfections::color_imaging):
/// lens defocus and vignetting, motion blur over the exposure while the platform moves, shot and
/// read noise, 8-bit gamma encoding, the Bayer mosaic and the stream's compression
/// (sim/color_imaging.hpp). Sizes and sources in resources/scenes/README.md, "Imperfections".
struct ColorImagingConfig {
  double exposure = 1.0;  ///< gain on the light before the sensor (1: the scene as designed)
  /// Electrons at full scale: shot noise is sqrt(electrons). Small-pixel consumer sensors hold a
  /// few thousand; with the analogue gain of indoor light, fewer reach full scale.
  double full_well = 4000.0;
  double read_noise = 6.0;   ///< electrons rms, per pixel
  double vignetting = 0.3;   ///< fraction of light lost at the image corner (quadratic profile)
  double aperture_mm = 1.6;  ///< lens aperture diameter (defocus: c = A f_px |1/d_f - 1/d|)
  double focus_m = 1.5;      ///< distance in focus, metres
  /// Exposure time (motion blur while the camera turns): 20 ms, indoor auto-exposure at 30 Hz
  /// (10-33 ms). At a hobby servo's full 300 deg/s it smears 6 deg; the servo-lag step moves at
  /// 30 deg/s (ServoLagPlan), 0.6 deg. 0: a frozen instant.
  double exposure_s = 0.02;
  int jpeg_quality = 90;  ///< JPEG round trip at this quality; 0 = an uncompressed stream
  bool bayer = false;     ///< a raw Bayer stream, demosaiced on the host (Kinect 360)
};

struct SensorConfig {
  DepthModel model = DepthModel::KinectV2;
  /// Multiplies every noise figure (0 = noiseless geometry); the systematic depth errors
  /// (DepthErrors) stay.
  double noise_scale = 1.0;
  double rate_hz = 30.0;
  /// The colour camera's image formation; defaults per model (defaultColorImaging) unless the
  /// scene sets `color:` under the sensor.
  ColorImagingConfig color;
};

/// The colour imaging of a device model: Kinect v2 streams JPEG-compressed 1080p colour; the
/// Kinect 360 raw 640x480 Bayer (demosaiced by the host), with a wider depth of field.
ColorImagingConfig defaultColorImaging(DepthModel model);

/// The projector as a light source (sim/projector_light.hpp). Sizes of its imperfections; each
/// is switched by its key in Imperfections (resources/scenes/README.md, "Imperfections").
struct ProjectorConfig {
  double brightness = 1.0;  ///< irradiance of a white pixel relative to ambient 1, at the reference
  double blur_px = 0.5;     ///< blur in focus, Gaussian sigma in projector pixels
  double gamma = 2.2;       ///< projector response: linear = (value/255)^gamma
  /// A black pixel still emits this fraction of white (1 / full on/off contrast;
  /// Imperfections::projector_black_level).
  double black_level = 0.001;
  /// Irradiance falls off as (falloff_reference_m / distance)^2 from the projector's centre, so
  /// `brightness` holds at this distance (metres; 0: no falloff; Imperfections::projector_falloff).
  double falloff_reference_m = 2.0;
  /// Thin-lens defocus (Imperfections::projector_defocus): the lens is focused at this depth along
  /// its axis (metres), its aperture (entrance pupil) is `aperture_mm` across; a point at depth z
  /// is blurred by a circle of confusion aperture * fx * |1/z - 1/focus| pixels across, whose
  /// Gaussian stand-in (a uniform disc's standard deviation per axis, diameter / 4) adds in
  /// quadrature to blur_px. aperture_mm 0: no defocus.
  double focus_distance_m = 2.0;
  double aperture_mm = 5.0;
};

struct ServoConfig {
  double quantization = 0.0017;  ///< radians per command step (0.1 deg)
  double max_speed = 5.2;        ///< rad/s (60 deg per 0.2 s)
  double settle_time = 0.15;     ///< seconds after reaching the target before it holds still
  /// Gear play: on a reversal the output stays put until the motor has taken up this much
  /// (radians, whole play; Imperfections::servo_backlash).
  double backlash = 0.008726646259971648;  ///< 0.5 deg
  /// The servo's control loop stops once within half this of the target (radians; where in the
  /// band it stops is drawn per command).
  double dead_band = 0.013089969389957471;  ///< 0.75 deg
  /// The true platform follows the command this late (seconds; Imperfections::servo_lag).
  double lag_s = 0.06;
  /// Bearing play of each axis (radians; Imperfections::axis_wobble): MotorAxis::wobble.
  double wobble = 0.0008726646259971648;  ///< 0.05 deg
};

/// How far a device's factory model (what it reports through RgbdSource::intrinsics()) is off the
/// truth. Each error is drawn per seed: its size times a factor uniform in [0.5, 1], with a random
/// sign (a random direction for rotations and translations). Sources in resources/scenes/README.md,
/// "Imperfections".
struct FactoryErrors {
  double depth_focal_pct = 0.5;     ///< depth fx and fy, each, per cent
  double depth_principal_px = 1.5;  ///< depth cx and cy, each, pixels
  double depth_k1 = 0.01;           ///< depth radial distortion k1
  double depth_k2 = 0.02;           ///< depth radial distortion k2
  double color_focal_pct = 0.8;     ///< colour fx and fy, each, per cent
  double color_principal_px = 4.0;  ///< colour cx and cy, per 1920 px of width
  double color_k1 = 0.01;
  double color_k2 = 0.02;
  double color_from_depth_deg = 0.2;  ///< rotation of color_from_depth
  double color_from_depth_mm = 2.0;   ///< translation of color_from_depth
  double rear_scale = 4.0;  ///< the rear camera's (a nominal model, no per-unit data) sizes x this
};

/// Sizes of the depth cameras' systematic errors (resources/scenes/README.md, "Imperfections",
/// gives each one's source). The time-of-flight ones apply to a Kinect v2 model, the
/// structured-light ones to a Kinect 360 model, the warm-up drift to both; an ideal depth model
/// has none. They are not noise: SensorConfig::noise_scale leaves them as they are (the correlated
/// part of the structured-light noise excepted, which is part of its σ).
struct DepthErrors {
  // Time of flight (Kinect v2).
  /// "Wiggling": b(z) = wiggling_mm · sin(2π z / wiggling_period_m + φ), φ uniform per unit.
  double wiggling_mm = 2.5;
  /// A quarter of the 80 MHz modulation's unambiguous range c / (2 · 80 MHz) = 1.874 m: the
  /// four-phase demodulation folds the odd harmonics of the modulation onto 4× its frequency.
  double wiggling_period_m = 0.4684;
  double pixel_offset_mm = 1.0;  ///< σ of a per-pixel fixed offset, the same in every frame
  /// Dark surfaces read farther: b = albedo_bias_mm · (1 − albedo), albedo the mean of the linear
  /// RGB albedo (the IR reflectance stands in for it): 4 mm between a board's black and white.
  double albedo_bias_mm = 5.0;
  /// Multipath in concave corners: b = min(multipath_max_mm, multipath_gain · max(0, z − z̄)),
  /// z̄ the mean clean depth of the surface within multipath_window_px (full width) around the
  /// pixel, taken in inverse depth over pairs of neighbours symmetric about it (a plane gets
  /// z̄ = z, whatever its slope); neighbours more than 0.2 m nearer or farther are other objects.
  double multipath_gain = 0.2;
  double multipath_max_mm = 15.0;
  int multipath_window_px = 33;
  // Structured light (Kinect 360).
  /// Fraction of the axial noise's variance drawn as a field correlated over the block matcher's
  /// window (correlation_window_px square, box-averaged white noise); the per-pixel σ is kept.
  double correlated_fraction = 0.5;
  int correlation_window_px = 9;
  /// A pixel within edge_fattening_px (square window) of a surface nearer by more than 5 cm
  /// reads that nearer depth: the foreground grows into the background. 2 px: a 9 px window
  /// centred 2 px off the edge holds the foreground in 2.5 of its 9 columns (28 %), about where
  /// the matcher's correlation peak goes over to the nearer, brighter surface.
  int edge_fattening_px = 2;
  // Both.
  /// Warm-up drift: b(t) = warmup_*_mm · exp(−t / warmup_tau_s), t the time the camera has been
  /// on: warmup_elapsed_s at the rig's simulated time 0 (a rig switched on ten minutes before).
  double warmup_tof_mm = 3.0;
  double warmup_sl_mm = 4.0;
  double warmup_tau_s = 600.0;
  double warmup_elapsed_s = 600.0;

  /// All sizes zero: no systematic error.
  static DepthErrors none();
};

/// The virtual rig's imperfections beyond the true rig's own geometry, each on by default in every
/// scene and each turned off by its key (resources/scenes/README.md, "Imperfections").
struct Imperfections {
  /// The RGB-D cameras report factory models off the truth by `factory` (else the truth).
  bool factory_models = true;
  FactoryErrors factory;
  /// Hobby servos: backlash and a dead band (ServoConfig), so the platform stops short of the
  /// command by an amount that depends on the direction it came from.
  bool servo_backlash = true;
  /// The true platform lags the command by ServoConfig::lag_s (the servo's control loop).
  bool servo_lag = true;
  /// The RGB-D cameras' colour images go through a real camera's image formation
  /// (SensorConfig::color); else an ideal camera with `color_noise` grey levels of noise.
  bool color_imaging = true;
  /// Model mismatch on purpose: every true lens (both RGB-D cameras' depth and colour, the
  /// projector) has thin-prism distortion s1..s4 of up to `thin_prism` (weights per lens), which
  /// the factory models (5 coefficients) lack (loadScene adds it to the truth). AIR's colour
  /// intrinsics fit the terms (under a prior); its projector models hold them at zero (from a
  /// projector's lens-shifted image they are not observable): resources/scenes/README.md.
  bool lens_mismatch = true;
  /// The true motor axes wobble with angle (ServoConfig::wobble, MotorAxis::wobble): not lines,
  /// which is all AIR's motor-axis estimator fits.
  bool axis_wobble = true;
  double thin_prism = 1e-3;
  /// The depth cameras' systematic errors (DepthErrors), each turned off by its own key
  /// (resources/scenes/README.md). The wiggling is estimated as the depth correction; the
  /// structured light's correlated noise and edge fattening are what the head tracker's learned
  /// head shape and silhouette margin withstand.
  bool depth_wiggling = true;
  bool depth_pixel_offsets = true;
  bool depth_albedo_bias = true;
  bool depth_multipath = true;
  bool depth_correlated_noise = true;
  bool depth_edge_fattening = true;
  bool depth_warmup_drift = true;
  DepthErrors depth;

  /// `depth` with the sizes of the errors turned off set to zero: what the depth cameras apply.
  DepthErrors activeDepthErrors() const;
  /// The true projector's lens distortion (rig.projector.dist; false clears it at load, and with
  /// it the projector's thin prism). On by default since session 21 (it had been off while the
  /// evaluation's corner search broke on eval_curved's silhouette; resources/scenes/README.md).
  bool projector_distortion = true;
  /// The projector's black pixels emit ProjectorConfig::black_level of white.
  bool projector_black_level = true;
  /// The projector's irradiance falls off with the inverse square of the distance.
  bool projector_falloff = true;
  /// The projector's blur grows away from its focus distance (thin-lens circle of confusion).
  bool projector_defocus = true;
  /// Boards are not flat: each board's printed face bows by its `bow_mm` (Board::bow); off: flat.
  bool board_warp = true;
  /// Boards are not printed exactly: each vertex of the squares sits off its nominal place by a
  /// Gaussian offset of `print_error_mm` per axis in the board's plane (Board::print_offsets),
  /// drawn from the board's print (Board::print: one set of errors per print, the same for every
  /// seed). AIR estimates each board's print with its poses (calibration/board_geometry.hpp).
  bool board_print = true;
  double print_error_mm = 0.1;
  /// People have bodies with shoulders, arms, a neck and a head with a nose, turned to face the
  /// rear camera (Person::shaped); off: a cylinder with a sphere on top (the first wave's).
  bool person_bodies = true;
};

struct ObserverConfig {
  Eigen::Vector3d eye{0.0, -0.2, -1.5};   ///< world
  Eigen::Vector3d target{0.0, 0.0, 2.0};  ///< world
  PinholeCamera camera = PinholeCamera::fromFov(1920, 1080, 60.0);
};

struct SceneDescription {
  std::string name;
  std::string file;  ///< path it was loaded from
  std::string description;
  double ambient = 0.3;  ///< ambient irradiance (white projector pixel adds `brightness`)
  /// Colour camera noise, sigma in grey levels, when Imperfections::color_imaging is off (with
  /// it on, the noise is the sensor's shot and read noise, SensorConfig::color).
  double color_noise = 2.0;
  std::vector<Material> materials;
  std::vector<Shape> shapes;
  std::vector<Person> people;
  std::vector<Board> boards;
  RigCalibration truth;  ///< the true rig, deliberately imperfect
  SensorConfig front_sensor;
  SensorConfig rear_sensor{DepthModel::Kinect360, 1.0, 30.0,
                           defaultColorImaging(DepthModel::Kinect360)};
  ProjectorConfig projector;
  ServoConfig servos;
  ObserverConfig observer;
  Imperfections imperfections;
  double initial_pan = 0.0;  ///< commanded, radians
  double initial_tilt = 0.0;

  const Material* findMaterial(const std::string& name) const;
};

/// Where a person stands at time `t` (seconds): a floor point (world) moving at `speed` along the
/// path and back again, starting at path[0] at t = 0.
Eigen::Vector3d personFloorPosition(const Person& person, double t);
/// Centre of the person's head at time `t`: the floor point raised along `world_up` by the height
/// less the head's half-height (head_height_ratio x head_radius shaped, head_radius plain).
Eigen::Vector3d personHeadCentre(const Person& person, double t, const Eigen::Vector3d& world_up);
/// The person's pose at time `t` for its rest mesh (tessellatePerson): a turn about `world_up` that
/// takes the rest forward (personRestForward) to face `faces` horizontally, then the floor point.
Eigen::Isometry3d personPose(const Person& person, double t, const Eigen::Vector3d& world_up,
                             const Eigen::Vector3d& faces);
/// The horizontal direction the rest mesh of tessellatePerson faces.
Eigen::Vector3d personRestForward(const Eigen::Vector3d& world_up);
/// The person's eye point at time `t` (what head tracking estimates): eye_below_top below the top
/// of the head along `world_up`, eye_forward in front of the head's vertical axis horizontally
/// towards `faces` (a world point the person faces: the rear camera, for a user watching the
/// projection over the rig).
Eigen::Vector3d personEyePosition(const Person& person, double t, const Eigen::Vector3d& world_up,
                                  const Eigen::Vector3d& faces);
/// Displacement of a Sheet along its object z at object point (x, y) and time t (SheetMotion).
double sheetDisplacement(const Shape& sheet, double x, double y, double t);

/// Loads a scene file. `name_or_path` is a path to a .yaml file or the name of a scene shipped in
/// resources/scenes (e.g. "living_room"). Throws air::FileError naming the file and the field.
SceneDescription loadScene(const std::string& name_or_path);

/// Names of the scenes shipped in resources/scenes.
std::vector<std::string> shippedScenes();

/// The folder of shipped resources: $AIR_RESOURCE_DIR, else the installed share/air, else the
/// source tree's resources/.
std::string resourceDir();

}  // namespace air::sim
