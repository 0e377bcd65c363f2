// Bad scene files: each gives an air::FileError whose message names the file and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "geometry/errors.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace fs = std::filesystem;
using air::FileError;
using air::sim::loadScene;

namespace {

class SceneErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("air_scene_errors_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text, const std::string& name = "scene.yaml") {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  /// Loads `path`, expecting a FileError; returns it.
  static FileError expectError(const std::string& path) {
    try {
      loadScene(path);
    } catch (const FileError& e) {
      return e;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "wrong exception type: " << e.what();
      return FileError(path, "", "wrong type");
    }
    ADD_FAILURE() << "no error for " << path;
    return FileError(path, "", "no error");
  }

  static void expectNames(const FileError& e, const std::string& path, const std::string& field) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), field);
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(field), std::string::npos) << what;
  }

  fs::path dir_;
};

const char* kGood = R"(name: good
materials:
  - {name: grey, albedo: [0.5, 0.5, 0.5]}
shapes:
  - name: wall
    type: plane
    size: [2.0, 1.5]
    position: [0.0, 0.0, 2.0]
    material: grey
  - name: ball
    type: sphere
    radius: 0.2
    position: [0.0, 0.0, 1.5]
    material: grey
boards:
  - name: b
    cols: 5
    rows: 4
    square: 0.04
    poses:
      - {center: [0, 0, 1.0]}
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

}  // namespace

TEST_F(SceneErrors, TheGoodBaseFileLoads) {
  // The other tests break this file in one place each; it must itself be fine.
  const auto scene = loadScene(write(kGood));
  EXPECT_EQ(scene.shapes.size(), 2u);
  EXPECT_EQ(scene.boards.size(), 1u);
}

TEST_F(SceneErrors, TruncatedFileNamesTheMissingField) {
  // Cut right after the board's `square`: its required `poses` is missing.
  const std::string text = kGood;
  const std::string path = write(text.substr(0, text.find("    poses:")));
  expectNames(expectError(path), path, "boards[0].poses");
}

TEST_F(SceneErrors, TruncatedInsideAListGivesTheLine) {
  // Cut inside a flow sequence: a YAML syntax error, reported with the file and a line.
  const std::string text = kGood;
  const std::string path = write(text.substr(0, text.find("1.5]") + 2));
  const FileError e = expectError(path);
  const std::string what = e.what();
  EXPECT_NE(what.find(path), std::string::npos) << what;
  EXPECT_NE(what.find("line"), std::string::npos) << what;
}

TEST_F(SceneErrors, EveryTruncationOfAShippedSceneFailsCleanlyOrLoads) {
  // Cut living_room.yaml at many byte positions, mid-token included: loading must either succeed
  // (a shorter valid scene) or throw a FileError naming the file; never crash or throw another
  // type.
  std::ifstream in(air::sim::resourceDir() + "/scenes/living_room.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  ASSERT_GT(text.size(), 1000u);
  int errors = 0;
  for (std::size_t cut = 0; cut < text.size(); cut += 97) {
    const std::string path = write(text.substr(0, cut), "cut.yaml");
    try {
      loadScene(path);
    } catch (const FileError& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(errors, 0);
}

TEST_F(SceneErrors, WrongTypeNamesTheElement) {
  const std::string path = write(replaced(kGood, "size: [2.0, 1.5]", "size: [2.0, wide]"));
  expectNames(expectError(path), path, "shapes[0].size[1]");
}

TEST_F(SceneErrors, ScalarWhereAMapBelongs) {
  const std::string path = write(replaced(kGood, "boards:\n", "boards: 3\nxboards:\n"));
  const FileError e = expectError(path);
  EXPECT_EQ(e.file(), path);
  EXPECT_FALSE(e.field().empty());
}

TEST_F(SceneErrors, UnknownMaterialNamesTheShape) {
  const std::string path =
      write(replaced(kGood, "radius: 0.2\n    position: [0.0, 0.0, 1.5]\n    material: grey",
                     "radius: 0.2\n    position: [0.0, 0.0, 1.5]\n    material: gold"));
  const FileError e = expectError(path);
  expectNames(e, path, "shapes[1].material");
  EXPECT_NE(std::string(e.what()).find("gold"), std::string::npos);
}

TEST_F(SceneErrors, NegativeSizeNamesTheField) {
  const std::string path = write(replaced(kGood, "size: [2.0, 1.5]", "size: [-2.0, 1.5]"));
  expectNames(expectError(path), path, "shapes[0].size");
}

TEST_F(SceneErrors, NegativeRadiusNamesTheField) {
  const std::string path = write(replaced(kGood, "radius: 0.2", "radius: -0.2"));
  expectNames(expectError(path), path, "shapes[1].radius");
}

TEST_F(SceneErrors, MissingFieldNamesIt) {
  const std::string path = write(replaced(kGood, "    square: 0.04\n", ""));
  expectNames(expectError(path), path, "boards[0].square");
}

// A board that names another's print is the same sheet: a different grid is an error, named.
TEST_F(SceneErrors, APrintSharedByBoardsOfAnotherGridNamesTheField) {
  const std::string second =
      "  - name: c\n    print: b\n    cols: 6\n    rows: 4\n    square: 0.04\n    poses:\n"
      "      - {center: [0, 0, 1.2]}\n";
  const std::string path = write(std::string(kGood) + second);
  const FileError e = expectError(path);
  expectNames(e, path, "boards[1].print");
  EXPECT_NE(std::string(e.what()).find("'b'"), std::string::npos) << e.what();
  // The same grid is fine, and shares the print's errors.
  const auto scene =
      loadScene(write(replaced(std::string(kGood) + second, "cols: 6", "cols: 5"), "same.yaml"));
  ASSERT_EQ(scene.boards.size(), 2u);
  EXPECT_EQ(scene.boards[1].print_offsets, scene.boards[0].print_offsets);
  EXPECT_FALSE(scene.boards[1].print_offsets.empty());
}

TEST_F(SceneErrors, UnknownKeyIsRejected) {
  // A key without its unit suffix (rotation instead of rotation_deg) must not be ignored.
  const std::string path = write(replaced(kGood, "position: [0.0, 0.0, 2.0]",
                                          "position: [0.0, 0.0, 2.0]\n    rotation: [0, 10, 0]"));
  expectNames(expectError(path), path, "shapes[0].rotation");
}

TEST_F(SceneErrors, NonUnitAxisIsRejected) {
  const std::string path =
      write(std::string(kGood) + "rig:\n  pan: {direction: [0.0, -2.0, 0.0]}\n");
  expectNames(expectError(path), path, "rig.pan.direction");
}

TEST_F(SceneErrors, BoardWithoutPosesIsRejected) {
  const std::string path =
      write(replaced(kGood, "    poses:\n      - {center: [0, 0, 1.0]}\n", "    poses: []\n"));
  expectNames(expectError(path), path, "boards[0].poses");
}

TEST_F(SceneErrors, ErrorsGiveTheLine) {
  const std::string path = write(replaced(kGood, "size: [2.0, 1.5]", "size: [-2.0, 1.5]"));
  // The size is on line 7 of the file.
  EXPECT_NE(std::string(expectError(path).what()).find("line 7"), std::string::npos);
}

TEST_F(SceneErrors, MissingSceneNamesTheShippedOnes) {
  const FileError e = expectError("no_such_scene");
  EXPECT_NE(std::string(e.what()).find("living_room"), std::string::npos) << e.what();
}

TEST_F(SceneErrors, UnreadableMeshNamesTheMeshFile) {
  // A mesh file that exists but holds garbage: the World (which reads it) names that file.
  write("this is not a PLY file\n", "broken.ply");
  const std::string path = write(replaced(kGood, "boards:", R"(  - name: thing
    type: mesh
    file: broken.ply
    material: grey
boards:)"));
  try {
    const auto scene = loadScene(path);
    air::sim::World world(scene);
    ADD_FAILURE() << "a broken mesh file was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.ply"), std::string::npos) << e.what();
  }
}
