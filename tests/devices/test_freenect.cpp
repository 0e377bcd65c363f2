// FreenectSource through libfreenect as far as this machine allows. With no Kinect plugged in,
// the real libfreenect must say so by name. Then through fakenect, libfreenect's own drop-in
// player library (Debian's libfreenect0.5 ships it in <libdir>/fakenect; it replays a session
// recorded by libfreenect's `record` tool through libfreenect's API): the source starts
// libfreenect, finds and opens the device, looks the depth modes up — and Debian's fakenect
// (0.5.3) offers only raw 11-bit disparity, no millimetres and no registration, so the source
// must refuse with that reason instead of delivering misread depth. Registered depth, the
// factory calibration, the callbacks and the RGB path need a Kinect (see the report).
//
// The fakenect part runs in a child process of this binary (FakenectChild, disabled unless asked
// for) with LD_LIBRARY_PATH pointing at fakenect and FAKENECT_PATH at a session the test writes.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "devices/freenect_source.hpp"
#include "geometry/errors.hpp"

namespace air::dev {
namespace {

namespace fs = std::filesystem;

fs::path writeSession() {
  const fs::path dir = fs::temp_directory_path() / ("air_fakenect_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream index(dir / "INDEX.txt");
  {
    std::ofstream f(dir / "d-1000.000000-2000000.pgm", std::ios::binary);
    f << "P5 640 480 65535\n";
    const std::vector<std::uint16_t> raw(640 * 480, 700);
    f.write(reinterpret_cast<const char*>(raw.data()),
            static_cast<std::streamsize>(raw.size() * 2));
  }
  index << "d-1000.000000-2000000.pgm\n";
  return dir;
}

TEST(Freenect, TheRealLibrarySaysNoKinectIsPlugged) {
  try {
    FreenectSource source;
    GTEST_SKIP() << "a Kinect is plugged in: " << source.name();
  } catch (const DeviceError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("Kinect 360"), std::string::npos) << what;
    EXPECT_TRUE(what.find("no Kinect 360 found (USB 045e:02ae)") != std::string::npos ||
                what.find("libfreenect cannot start") != std::string::npos)
        << what;
  }
  EXPECT_TRUE(FreenectSource::listSerials().empty());
}

TEST(Freenect, ThroughFakenectTheSourceRefusesRawDisparity) {
  const fs::path session = writeSession();
  const fs::path self = fs::read_symlink("/proc/self/exe");
  const fs::path log = session / "child.txt";
  const std::string cmd = "LD_LIBRARY_PATH='" + std::string(AIR_FAKENECT_DIR) +
                          "' FAKENECT_PATH='" + session.string() + "' '" + self.string() +
                          "' --gtest_also_run_disabled_tests --gtest_filter='FakenectChild.*' >'" +
                          log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  const std::string out = text.str();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  EXPECT_NE(out.find("[  PASSED  ] 1 test."), std::string::npos) << out;
  fs::remove_all(session);
}

// Runs only in the child above, with fakenect loaded instead of libfreenect.
TEST(FakenectChild, DISABLED_RefusesWithTheReason) {
  ASSERT_EQ(dlsym(RTLD_DEFAULT, "freenect_copy_registration"), nullptr)
      << "this is the real libfreenect, not fakenect";
  ASSERT_NE(std::getenv("FAKENECT_PATH"), nullptr);
  for (const bool registered : {true, false}) {
    FreenectOptions o;
    o.registered = registered;
    try {
      FreenectSource source(o);
      FAIL() << "fakenect 0.5.3 cannot deliver millimetres; nothing should open";
    } catch (const DeviceError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("Kinect 360 (libfreenect) #0: this libfreenect offers no 640x480 depth"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find(registered ? "registered to RGB" : "in millimetres"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace air::dev
