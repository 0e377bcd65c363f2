#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "rig/rig_calibration.hpp"

namespace air {
namespace {

namespace fs = std::filesystem;

RigCalibration sampleRig() {
  RigCalibration rig;
  rig.front.depth = PinholeCamera::fromFov(512, 424, 70.6);
  rig.front.color = PinholeCamera::fromFov(1920, 1080, 84.1);
  rig.front.color.dist = {0.05, -0.1, 0.001, -0.0005, 0.02};
  rig.front.color_from_depth.translation() = Eigen::Vector3d(0.052, 0.001, -0.002);
  rig.rear.depth = PinholeCamera::fromFov(640, 480, 58.5);
  rig.rear.color = PinholeCamera::fromFov(640, 480, 62.0);
  rig.projector = PinholeCamera::fromFov(1280, 800, 40.0);
  rig.projector.cy = 790.0;
  rig.motors.pan.direction = Eigen::Vector3d(0.02, -1.0, 0.01).normalized();
  rig.motors.pan.point = Eigen::Vector3d(0.03, 0.05, -0.04);
  rig.motors.pan.gain = 1.02;
  rig.motors.pan.offset = 0.021;
  rig.motors.tilt.gain = 0.97;
  rig.front_from_projector = poseFromRotationVector({0.01, -0.02, 0.005}, {0.1, -0.05, 0.01});
  rig.world_from_rear = poseFromRotationVector({0.0, kPi, 0.0}, {0.0, 0.2, -0.1});
  rig.residuals["projector_rms_px"] = 0.21;
  rig.source = "unit test";
  return rig;
}

class RigFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("air_rig_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!getenv("AIR_KEEP_TEST_FILES")) fs::remove_all(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string read(const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void write(const std::string& p, const std::string& text) { std::ofstream(p) << text; }

  // Loading must fail with a FileError that names the file and `field`.
  void expectFieldError(const std::string& file, const std::string& field) {
    try {
      RigCalibration::load(file);
      FAIL() << "loading " << file << " should fail naming " << field;
    } catch (const FileError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
};

TEST_F(RigFileTest, SaveAndLoadRoundTrip) {
  const RigCalibration rig = sampleRig();
  rig.save(path("rig.yaml"));
  const RigCalibration back = RigCalibration::load(path("rig.yaml"));
  EXPECT_EQ(back.front.color.dist, rig.front.color.dist);
  EXPECT_DOUBLE_EQ(back.projector.cy, rig.projector.cy);
  EXPECT_EQ(back.rear.depth.width, 640);
  EXPECT_LT((back.front_from_projector.matrix() - rig.front_from_projector.matrix()).norm(), 1e-12);
  EXPECT_LT((back.world_from_rear.matrix() - rig.world_from_rear.matrix()).norm(), 1e-12);
  EXPECT_LT((back.motors.pan.direction - rig.motors.pan.direction).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(back.motors.tilt.gain, 0.97);
  EXPECT_EQ(back.motors.order, ChainOrder::PanOuter);
  EXPECT_DOUBLE_EQ(back.residuals.at("projector_rms_px"), 0.21);
  EXPECT_EQ(back.source, "unit test");
  EXPECT_EQ(back.motors.pan.hysteresis, 0.0);  // sampleRig has no servo model
  // The servo model survives the file too; a file written before it had none reads as none.
  RigCalibration servo = rig;
  servo.motors.pan.hysteresis = 0.0191;
  servo.motors.tilt.lag_s = 0.058;
  servo.motors.tilt.wobble = 0.00087;     // a true rig's (the virtual rig's axis_wobble)
  servo.motors.tilt.wobble_phase = -0.7;  // as the motor-axis fit estimates it
  servo.save(path("servo.yaml"));
  const RigCalibration servo_back = RigCalibration::load(path("servo.yaml"));
  EXPECT_DOUBLE_EQ(servo_back.motors.pan.hysteresis, 0.0191);
  EXPECT_DOUBLE_EQ(servo_back.motors.tilt.lag_s, 0.058);
  EXPECT_DOUBLE_EQ(servo_back.motors.tilt.wobble, 0.00087);
  EXPECT_DOUBLE_EQ(servo_back.motors.tilt.wobble_phase, -0.7);
  EXPECT_EQ(servo_back.motors.pan.wobble, 0.0);
  // The kinematics survive the file: same pose at an arbitrary pan/tilt.
  EXPECT_LT(
      (back.worldFromProjector(0.4, -0.2).matrix() - rig.worldFromProjector(0.4, -0.2).matrix())
          .norm(),
      1e-12);
}

TEST_F(RigFileTest, SavingKeepsTheOldFileAsBackup) {
  RigCalibration rig = sampleRig();
  rig.save(path("rig.yaml"));
  const std::string first = read(path("rig.yaml"));
  rig.source = "second";
  rig.save(path("rig.yaml"));
  EXPECT_EQ(read(path("rig.yaml.bak")), first);
  EXPECT_EQ(RigCalibration::load(path("rig.yaml")).source, "second");
  EXPECT_FALSE(fs::exists(path("rig.yaml.tmp")));
}

TEST_F(RigFileTest, InvalidCalibrationNeverOverwritesAGoodFile) {
  sampleRig().save(path("rig.yaml"));
  const std::string good = read(path("rig.yaml"));
  RigCalibration bad = sampleRig();
  bad.projector.fx = 0.0;
  EXPECT_THROW(bad.save(path("rig.yaml")), InvalidInput);
  EXPECT_EQ(read(path("rig.yaml")), good);
}

TEST_F(RigFileTest, MissingFileIsNamed) {
  expectFieldError(path("nope.yaml"), "not found");
}

TEST_F(RigFileTest, TruncatedFileNamesTheMissingField) {
  sampleRig().save(path("rig.yaml"));
  const std::string text = read(path("rig.yaml"));
  // Cut inside the projector section: everything after it is gone.
  write(path("cut.yaml"), text.substr(0, text.find("motors:")));
  expectFieldError(path("cut.yaml"), "motors");
}

TEST_F(RigFileTest, TruncatedMidTokenNeverCrashes) {
  sampleRig().save(path("rig.yaml"));
  const std::string text = read(path("rig.yaml"));
  // Cuts up to the residuals: a cut inside the last number can leave a shorter valid number.
  const size_t end = text.find("residuals:");
  for (size_t cut = 10; cut < end; cut += end / 41) {
    write(path("cut.yaml"), text.substr(0, cut));
    EXPECT_THROW(RigCalibration::load(path("cut.yaml")), FileError) << "cut at " << cut;
  }
}

// The front depth camera's range bias survives the file; a file written before it has none.
TEST_F(RigFileTest, TheDepthCorrectionRoundTripsAndABrokenOneIsNamed) {
  RigCalibration rig = sampleRig();
  rig.front.depth_correction.period_m = 0.4684;
  rig.front.depth_correction.harmonics_mm = {0.65, 2.43, -0.02, 0.11};
  rig.front.depth_correction.z_min = 0.69;
  rig.front.depth_correction.z_max = 2.39;
  rig.save(path("rig.yaml"));
  const RigCalibration back = RigCalibration::load(path("rig.yaml"));
  EXPECT_EQ(back.front.depth_correction.harmonics_mm, rig.front.depth_correction.harmonics_mm);
  EXPECT_DOUBLE_EQ(back.front.depth_correction.period_m, 0.4684);
  EXPECT_DOUBLE_EQ(back.front.depth_correction.z_min, 0.69);
  EXPECT_DOUBLE_EQ(back.front.depth_correction.z_max, 2.39);
  EXPECT_DOUBLE_EQ(back.front.depth_correction.biasAt(1.3), rig.front.depth_correction.biasAt(1.3));
  EXPECT_TRUE(back.rear.depth_correction.empty());
  sampleRig().save(path("plain.yaml"));
  EXPECT_EQ(read(path("plain.yaml")).find("depth_correction"), std::string::npos);

  // An odd count of coefficients (a sine without its cosine) is named, and nothing crashes.
  std::string text = read(path("rig.yaml"));
  const size_t at = text.find("harmonics_mm");
  ASSERT_NE(at, std::string::npos);
  const size_t cols = text.find("cols: 4", at);
  ASSERT_NE(cols, std::string::npos);
  text.replace(cols, 7, "cols: 3");
  const size_t data = text.find("data: [", at);
  const size_t last = text.find(',', text.find(',', text.find(',', data) + 1) + 1);
  text.replace(last, text.find(']', last) - last, "");
  write(path("broken.yaml"), text);
  expectFieldError(path("broken.yaml"), "front.depth_correction");
  // A period of zero is named too.
  text = read(path("rig.yaml"));
  const size_t period = text.find("period_m:");
  text.replace(period, text.find('\n', period) - period, "period_m: 0.");
  write(path("zero.yaml"), text);
  expectFieldError(path("zero.yaml"), "front.depth_correction");
}

TEST_F(RigFileTest, HandBrokenMatrixIsNamed) {
  sampleRig().save(path("rig.yaml"));
  std::string text = read(path("rig.yaml"));
  // Replace the projector's gain-free camera matrix rows with a wrong shape (2x2).
  const size_t proj = text.find("projector:");
  const size_t rows = text.find("rows: 3", proj);
  const size_t cols = text.find("cols: 3", proj);
  text.replace(cols, 7, "cols: 1");
  text.replace(rows, 7, "rows: 9");
  write(path("broken.yaml"), text);
  expectFieldError(path("broken.yaml"), "projector.camera_matrix");
}

TEST_F(RigFileTest, WrongTypeIsNamed) {
  sampleRig().save(path("rig.yaml"));
  std::string text = read(path("rig.yaml"));
  const size_t gain = text.find("gain:");
  text.replace(gain, text.find('\n', gain) - gain, "gain: fast");
  write(path("broken.yaml"), text);
  expectFieldError(path("broken.yaml"), "motors.pan.gain");
}

TEST_F(RigFileTest, NonUnitAxisIsNamed) {
  sampleRig().save(path("rig.yaml"));
  std::string text = read(path("rig.yaml"));
  const size_t tilt = text.find("tilt:");
  const size_t data = text.find("data: [ 1., 0., 0. ]", tilt);
  ASSERT_NE(data, std::string::npos);
  text.replace(data, 20, "data: [ 1., 0.5, 0. ]");  // no longer unit length
  write(path("broken.yaml"), text);
  expectFieldError(path("broken.yaml"), "motors.tilt");
}

TEST_F(RigFileTest, NewerFormatVersionIsRefused) {
  sampleRig().save(path("rig.yaml"));
  std::string text = read(path("rig.yaml"));
  const size_t v = text.find("format_version: 1");
  text.replace(v, 17, "format_version: 99");
  write(path("future.yaml"), text);
  expectFieldError(path("future.yaml"), "format_version");
}

TEST_F(RigFileTest, GarbageIsAFileErrorNotACrash) {
  write(path("garbage.yaml"), "%YAML:1.0\n{[}:: \x01\x02 not yaml at all\n  - [");
  EXPECT_THROW(RigCalibration::load(path("garbage.yaml")), FileError);
  write(path("empty.yaml"), "");
  EXPECT_THROW(RigCalibration::load(path("empty.yaml")), FileError);
}

}  // namespace
}  // namespace air
