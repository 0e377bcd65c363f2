// Broken recordings fail on opening with air::FileError naming the file and the field (or line),
// never a crash and never a silently shorter playback.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>

#include "geometry/errors.hpp"
#include "recording/player.hpp"
#include "recording/recorder.hpp"
#include "recording_test_util.hpp"

namespace air::rec {
namespace {

using testing::SyntheticSource;
using testing::TempDir;
namespace fs = std::filesystem;

// A small valid recording: two cameras, 3 frames each, motors, rig.
std::string makeRecording(const TempDir& tmp) {
  const std::string folder = tmp / "rec";
  SyntheticSource front("front src", {16, 12}, {24, 18}, 1, 0, 33'333'333);
  SyntheticSource rear("rear src", {16, 12}, {16, 12}, 2, 5, 33'333'333);
  Recorder rec(folder);
  rec.addCamera("front", front.name(), front.intrinsics());
  rec.addCamera("rear", rear.name(), rear.intrinsics());
  for (int i = 0; i < 3; ++i) {
    rec.write("front", *front.grab());
    rec.write("rear", *rear.grab());
    MotorReading m;
    m.time = i * 33'333'333;
    rec.writeMotors(m);
  }
  rec.finish();
  return folder;
}

std::string manifestOf(const std::string& folder) {
  return (fs::path(folder) / "manifest.yaml").string();
}

// Opens `folder`, expects FileError with this file and field; the message names both.
void expectFileError(const std::string& folder, const std::string& file, const std::string& field) {
  try {
    Player p(folder);
    ADD_FAILURE() << "opened a broken recording";
  } catch (const FileError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

void replaceInFile(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = testing::readBytes(path);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  text.replace(at, from.size(), to);
  testing::writeBytes(path, text);
}

TEST(RecordingErrors, ValidRecordingOpens) {
  TempDir tmp("valid");
  const Player p(makeRecording(tmp));  // the base of every broken case below is sound
  EXPECT_EQ(p.cameraNames().size(), 2u);
}

TEST(RecordingErrors, TruncatedManifest) {
  TempDir tmp("truncated");
  const std::string folder = makeRecording(tmp);
  const std::string path = manifestOf(folder);
  const std::string text = testing::readBytes(path);
  // Cut inside the second camera: its first field after the cut is missing.
  const auto at = text.find("name: \"rear\"");
  ASSERT_NE(at, std::string::npos);
  testing::writeBytes(path, text.substr(0, at + 12));
  expectFileError(folder, path, "cameras[1].source");
  // Cut in the middle of a flow list: a YAML syntax error names its line.
  const auto list = text.find("distortion: [");
  testing::writeBytes(path, text.substr(0, list + 16));
  try {
    Player p(folder);
    ADD_FAILURE();
  } catch (const FileError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_TRUE(std::regex_match(e.field(), std::regex("line [0-9]+"))) << e.what();
  }
  // Cut to nothing.
  testing::writeBytes(path, "");
  expectFileError(folder, path, "format_version");
}

TEST(RecordingErrors, HandBrokenField) {
  TempDir tmp("broken");
  const std::string folder = makeRecording(tmp);
  const std::string path = manifestOf(folder);
  const std::string good = testing::readBytes(path);
  replaceInFile(path, "fx: ", "fx: twelve");
  expectFileError(folder, path, "cameras[0].intrinsics.depth.fx");
  testing::writeBytes(path, good);
  replaceInFile(path, "depth_scale: 5000", "depth_scale: 1000");
  expectFileError(folder, path, "cameras[0].depth_scale");
  testing::writeBytes(path, good);
  replaceInFile(path, "frames: 3", "frames: 4");
  expectFileError(folder, path, "cameras[0].frames");
}

TEST(RecordingErrors, MissingCameraFolder) {
  TempDir tmp("nocam");
  const std::string folder = makeRecording(tmp);
  fs::remove_all(fs::path(folder) / "rear");
  expectFileError(folder, manifestOf(folder), "cameras[1].name");
}

TEST(RecordingErrors, FutureFormatVersion) {
  TempDir tmp("future");
  const std::string folder = makeRecording(tmp);
  replaceInFile(manifestOf(folder), "format_version: 1", "format_version: 99");
  expectFileError(folder, manifestOf(folder), "format_version");
  replaceInFile(manifestOf(folder), "format_version: 99", "");
  expectFileError(folder, manifestOf(folder), "format_version");
}

TEST(RecordingErrors, MissingImageListedInRgbTxt) {
  TempDir tmp("noimage");
  const std::string folder = makeRecording(tmp);
  const fs::path rgb_dir = fs::path(folder) / "front" / "rgb";
  std::vector<fs::path> images{fs::directory_iterator(rgb_dir), fs::directory_iterator()};
  std::sort(images.begin(), images.end());
  fs::remove(images[1]);
  // Line 4: two header lines, then the second image.
  expectFileError(folder, (fs::path(folder) / "front" / "rgb.txt").string(), "line 4");
}

TEST(RecordingErrors, UnknownCameraAndUnfinishedRecording) {
  TempDir tmp("unknown");
  const std::string folder = makeRecording(tmp);
  const Player p(folder);
  try {
    p.camera("side");
    ADD_FAILURE();
  } catch (const FileError& e) {
    EXPECT_EQ(e.field(), "cameras");
    EXPECT_NE(std::string(e.what()).find("front, rear"), std::string::npos) << e.what();
  }
  fs::remove(manifestOf(folder));
  expectFileError(folder, manifestOf(folder), "");
}

TEST(RecordingErrors, HandBrokenIndexAndMotorFiles) {
  TempDir tmp("index");
  const std::string folder = makeRecording(tmp);
  const std::string frames = (fs::path(folder) / "rear" / "frames.txt").string();
  const std::string good = testing::readBytes(frames);
  replaceInFile(frames, "\n1 ", "\n1 x");
  expectFileError(folder, frames, "line 4");
  testing::writeBytes(frames, good);
  const std::string motors = (fs::path(folder) / "motors.txt").string();
  replaceInFile(motors, "\n0.000000000 0 0 0\n", "\n0.000000000 0 0 2\n");
  expectFileError(folder, motors, "line 7");
}

TEST(RecordingErrors, DamagedImageFailsOnGrabNotWithACrash) {
  TempDir tmp("damaged");
  const std::string folder = makeRecording(tmp);
  const fs::path depth_dir = fs::path(folder) / "front" / "depth";
  const fs::path first = *fs::directory_iterator(depth_dir);
  testing::writeBytes(first, "not a png");
  const Player p(folder);  // opening checks presence, not content (that would decode everything)
  auto cam = p.camera("front");
  EXPECT_THROW(
      {
        for (int i = 0; i < 3; ++i) cam->grab();
      },
      FileError);
}

}  // namespace
}  // namespace air::rec
