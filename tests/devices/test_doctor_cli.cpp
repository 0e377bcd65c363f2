// `air doctor` and `air devices` as a user runs them on this machine, under Xvfb (one screen):
// what the doctor says is missing must match what discovery finds here, each problem has its
// fix line, and the exit status is non-zero while anything is missing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "devices/device_discovery.hpp"

namespace air::dev {
namespace {

namespace fs = std::filesystem;

struct Result {
  int rc = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool haveXvfb() {
  return std::system("command -v xvfb-run >/dev/null 2>&1") == 0;
}

// Runs `air ARGS` (under xvfb-run when `xvfb`) from a scratch folder without a rig.yaml. The
// status and the streams are `air`'s own, written inside the X session: xvfb-run adds its own
// (a CI run once failed on xvfb-run's "problem while cleaning up temporary directory", exit 5,
// with air's output correct), and neither is what these tests are about.
Result air(const std::string& args, bool xvfb) {
  static const fs::path dir =
      fs::temp_directory_path() / ("air_doctor_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  fs::remove(dir / "rc.txt");
  const std::string inner =
      "'" + std::string(AIR_BINARY) + "' " + args + " >out.txt 2>err.txt; echo $? >rc.txt";
  std::string escaped;  // `inner` inside double quotes for sh -c
  for (const char c : inner) {
    if (c == '"' || c == '$' || c == '\\' || c == '`') escaped += '\\';
    escaped += c;
  }
  const std::string cmd = "cd '" + dir.string() + "' && " + (xvfb ? "xvfb-run -a " : "") +
                          "sh -c \"" + escaped + "\" 2>xvfb_err.txt";
  const int status = std::system(cmd.c_str());
  Result r;
  const std::string rc = slurp(dir / "rc.txt");
  r.rc = rc.empty() ? -1 : std::atoi(rc.c_str());
  if (rc.empty())  // air never ran: say what the wrapper said
    r.err = "no status from air (wrapper status " + std::to_string(status) +
            "): " + slurp(dir / "xvfb_err.txt");
  else
    r.err = slurp(dir / "err.txt");
  r.out = slurp(dir / "out.txt");
  return r;
}

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// The line of `text` that starts with `prefix` (after indentation), and the one after it.
std::pair<std::string, std::string> lineAndNext(const std::string& text,
                                                const std::string& prefix) {
  std::istringstream in(text);
  std::string line, next;
  while (std::getline(in, line))
    if (line.find(prefix) != std::string::npos) {
      std::getline(in, next);
      return {line, next};
    }
  return {};
}

TEST(DoctorCli, NamesWhatIsMissingHereAndExitsNonZero) {
  if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  const Result r = air("doctor --json doctor.json", true);
  SCOPED_TRACE(r.out + r.err);
  const bool cameras = !listCameras().empty();
  bool board = false;
  for (const SerialPortInfo& p : listSerialPorts()) board = board || !p.board.empty();
  if (!cameras) {
    const auto [line, fix] = lineAndNext(r.out, "RGB-D cameras:");
    EXPECT_TRUE(has(line, "[missing] RGB-D cameras: no RGB-D camera found")) << line;
    EXPECT_TRUE(has(fix, "fix: plug the front and rear cameras in")) << fix;
  }
  if (!board) {
    const auto [line, fix] = lineAndNext(r.out, "servo board:");
    EXPECT_TRUE(has(line, "[missing] servo board: no servo board found")) << line;
    EXPECT_TRUE(has(fix, "fix: plug in an Arduino running StandardFirmata")) << fix;
  }
  // Xvfb gives one screen: the projector has no monitor of its own.
  const auto [mon, mon_fix] = lineAndNext(r.out, "monitors:");
  EXPECT_TRUE(has(mon, "[missing] monitors: one monitor")) << mon;
  EXPECT_TRUE(has(mon, "the projector needs a monitor of its own")) << mon;
  EXPECT_TRUE(has(mon_fix, "fix: connect the projector as a second display")) << mon_fix;
  EXPECT_TRUE(has(r.out, "[ok]      OpenGL: ")) << "Mesa under Xvfb offers 3.3 core";
  EXPECT_TRUE(has(r.out, "[missing] rig.yaml: no rig calibration at rig.yaml"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err.rfind("air: doctor: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line on stderr";
  const auto j = nlohmann::json::parse(slurp(
      fs::temp_directory_path() / ("air_doctor_cli_" + std::to_string(getpid())) / "doctor.json"));
  EXPECT_GE(j["problems"].get<int>(), 3);
}

TEST(DoctorCli, WithoutADisplayTheMonitorCheckSaysSo) {
  const Result r = air("doctor", false);
  if (std::getenv("DISPLAY") != nullptr) GTEST_SKIP() << "a display is set";
  const auto [mon, fix] = lineAndNext(r.out, "monitors:");
  EXPECT_TRUE(has(mon, "[missing] monitors: no display")) << r.out;
  EXPECT_TRUE(has(fix, "fix: run in the desktop session")) << fix;
  EXPECT_EQ(r.rc, 1);
}

TEST(DoctorCli, DevicesListsWhatCanBeOpened) {
  if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  const Result r = air("devices --json devices.json", true);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r.out, "RGB-D cameras:\n"));
  EXPECT_TRUE(has(r.out, "Servo boards:\n"));
  EXPECT_TRUE(has(r.out, "Monitors on :"));
  EXPECT_TRUE(has(r.out, "  0: \"")) << r.out;
  if (listCameras().empty()) {
    EXPECT_TRUE(has(r.out, "RGB-D cameras:\n  none\n")) << r.out;
  }
  const auto j = nlohmann::json::parse(slurp(
      fs::temp_directory_path() / ("air_doctor_cli_" + std::to_string(getpid())) / "devices.json"));
  EXPECT_EQ(j["monitors"].size(), 1u);
  EXPECT_EQ(j["cameras"].size(), listCameras().size());
}

}  // namespace
}  // namespace air::dev
