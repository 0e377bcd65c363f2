// The pipe layout YAML: the shipped demo parses to what it says; every error names the file,
// the field path and the line.
#include <gtest/gtest.h>

#include <filesystem>

#include "content/pipe_layout.hpp"
#include "content/pipe_mesh.hpp"
#include "content_test_util.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {
namespace {

const std::string kDemo = std::string(AIR_RESOURCE_DIR_FOR_TESTS) + "/content/pipes_demo.yaml";

TEST(PipeLayoutFile, TheShippedDemoParses) {
  const PipeLayout layout = loadPipeLayout(kDemo);
  EXPECT_EQ(layout.name, "pipes_demo");
  ASSERT_EQ(layout.pipes.size(), 3U);
  const PipeSpec& supply = layout.pipes[0];
  EXPECT_EQ(supply.name, "supply");
  EXPECT_DOUBLE_EQ(supply.radius_m, 0.025);
  EXPECT_LT((supply.start - Eigen::Vector3d(-1.4, 1.0, 2.12)).norm(), 1e-12);
  EXPECT_LT((supply.direction - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
  ASSERT_EQ(supply.segments.size(), 7U);
  EXPECT_EQ(supply.segments[1].kind, PipeSegment::Kind::Bend);
  EXPECT_NEAR(supply.segments[1].angle_rad, 0.5 * kPi, 1e-12);  // degrees in the file
  EXPECT_DOUBLE_EQ(supply.segments[1].bend_radius_m, 0.12);
  EXPECT_TRUE(layout.pipes[1].segments[3].turn_is_axis);
  EXPECT_FALSE(layout.pipes[2].caps);
  ASSERT_EQ(layout.meshes.size(), 1U);
  // Relative to the layout file.
  EXPECT_TRUE(std::filesystem::is_regular_file(layout.meshes[0].file)) << layout.meshes[0].file;
  EXPECT_DOUBLE_EQ(layout.meshes[0].scale, 0.001);
  ASSERT_TRUE(layout.meshes[0].color.has_value());
  // Every pipe sweeps, and each ends where its segments, summed by hand in the file's
  // comments' terms, say: the supply rises 1 m minus its first bend's 0.12 m, ...
  for (const PipeSpec& p : layout.pipes) EXPECT_NO_THROW(makePipeMesh(p)) << p.name;
  const CentrelinePoint end = pipeCentreline(supply).back();
  // x: -1.4 + 0.12 + 1.3 + 0.12 = 0.14; y: 1.0 - 1.0 - 0.12 + 0.12 + 0.45 = 0.45;
  // z: 2.12 - 0.12 - 0.35 - 0.12 = 1.53.
  EXPECT_LT((end.position - Eigen::Vector3d(0.14, 0.45, 1.53)).norm(), 1e-9);
}

struct BadCase {
  const char* what;
  const char* yaml;
  const char* field;  ///< expected in the message
  int line;           ///< expected "(line N)", or 0
};

TEST(PipeLayoutFile, ErrorsNameTheFileTheFieldAndTheLine) {
  const std::vector<BadCase> cases = {
      {"an unknown key", "name: t\npipes:\n  - radious: 0.05\n", "pipes[0].radious", 3},
      {"a missing radius",
       "name: t\npipes:\n  - start: [0, 0, 0]\n    direction: [1, 0, 0]\n    segments: []\n",
       "pipes[0].radius", 3},
      {"a bend tighter than the pipe",
       "name: t\npipes:\n  - radius: 0.05\n    start: [0, 0, 2]\n    direction: [1, 0, 0]\n"
       "    segments:\n      - straight: {length: 1}\n"
       "      - bend: {radius: 0.04, angle_deg: 90, toward: [0, -1, 0]}\n",
       "pipes[0].segments[1].bend.radius", 8},
      {"a turn along the pipe",
       "name: t\npipes:\n  - radius: 0.05\n    start: [0, 0, 2]\n    direction: [1, 0, 0]\n"
       "    segments:\n      - bend: {radius: 0.2, angle_deg: 90, toward: [2, 0, 0]}\n",
       "pipes[0].segments[0].bend.toward", 7},
      {"an angle over 360",
       "name: t\npipes:\n  - radius: 0.05\n    start: [0, 0, 2]\n    direction: [1, 0, 0]\n"
       "    segments:\n      - bend: {radius: 0.2, angle_deg: 400, toward: [0, 1, 0]}\n",
       "pipes[0].segments[0].bend.angle_deg", 7},
      {"both straight and bend",
       "name: t\npipes:\n  - radius: 0.05\n    start: [0, 0, 2]\n    direction: [1, 0, 0]\n"
       "    segments:\n      - {straight: {length: 1}, bend: {radius: 1, angle_deg: 9, "
       "toward: [0, 1, 0]}}\n",
       "pipes[0].segments[0]", 7},
      {"an angle without its unit",
       "name: t\npipes:\n  - radius: 0.05\n    start: [0, 0, 2]\n    direction: [1, 0, 0]\n"
       "    segments:\n      - bend: {radius: 0.2, angle: 90, toward: [0, 1, 0]}\n",
       "pipes[0].segments[0].bend.angle", 7},
      {"a colour out of range",
       "name: t\npipes:\n  - radius: 0.05\n    color: [0.5, 2, 0]\n    start: [0, 0, 2]\n"
       "    direction: [1, 0, 0]\n    segments:\n      - straight: {length: 1}\n",
       "pipes[0].color[1]", 4},
      {"a zero direction",
       "name: t\npipes:\n  - radius: 0.05\n    start: [0, 0, 2]\n    direction: [0, 0, 0]\n"
       "    segments:\n      - straight: {length: 1}\n",
       "pipes[0].direction", 5},
      {"a negative length",
       "name: t\npipes:\n  - radius: 0.05\n    start: [0, 0, 2]\n    direction: [1, 0, 0]\n"
       "    segments:\n      - straight: {length: -1}\n",
       "pipes[0].segments[0].straight.length", 7},
      {"a bad mesh scale", "name: t\nmeshes:\n  - file: box.obj\n    scale: -2\n",
       "meshes[0].scale", 4},
      {"a mesh without a file", "name: t\nmeshes:\n  - position: [0, 0, 1]\n", "meshes[0].file", 3},
      {"no name", "pipes: []\n", "name", 0},
      {"nothing to show", "name: t\n", "", 0},
      {"a YAML syntax error", "name: t\npipes:\n  - radius: [0.05\n", "", 0},
  };
  const test::TempDir dir("layout");
  for (const BadCase& c : cases) {
    const std::string file = dir.write("bad.yaml", c.yaml);
    try {
      loadPipeLayout(file);
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const FileError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.file(), file) << c.what;
      EXPECT_EQ(msg.rfind(file, 0), 0U) << c.what << ": " << msg;
      if (c.field[0] != '\0') {
        EXPECT_EQ(e.field(), c.field) << c.what << ": " << msg;
      }
      if (c.line > 0) {
        EXPECT_NE(msg.find("(line " + std::to_string(c.line) + ")"), std::string::npos)
            << c.what << ": " << msg;
      }
    }
  }
  // YAML syntax errors report their line too.
  try {
    loadPipeLayout(dir.write("syntax.yaml", "name: t\npipes:\n  - radius: [0.05\n"));
    ADD_FAILURE() << "a syntax error was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
  }
  const std::string missing = dir.file("missing.yaml");
  try {
    loadPipeLayout(missing);
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const FileError& e) {
    EXPECT_EQ(e.file(), missing);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

TEST(PipeLayoutFile, MeshPlacementsAndDefaults) {
  const test::TempDir dir("placement");
  const std::string file = dir.write("l.yaml",
                                     "name: t\n"
                                     "pipes:\n"
                                     "  - radius: 0.05\n"
                                     "    start: [0, 0, 2]\n"
                                     "    direction: [0, 3, 4]\n"
                                     "    segments: [{straight: {length: 1}}]\n"
                                     "meshes:\n"
                                     "  - file: sub/box.obj\n"
                                     "    position: [1, 2, 3]\n"
                                     "    rotation_deg: [0, 0, 90]\n"
                                     "  - file: /abs/other.stl\n");
  const PipeLayout l = loadPipeLayout(file);
  ASSERT_EQ(l.pipes.size(), 1U);
  EXPECT_EQ(l.pipes[0].name, "pipe 0");
  EXPECT_TRUE(l.pipes[0].caps);
  EXPECT_LT((l.pipes[0].direction - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 1e-12);
  ASSERT_EQ(l.meshes.size(), 2U);
  EXPECT_EQ(l.meshes[0].file, (std::filesystem::path(file).parent_path() / "sub/box.obj").string());
  EXPECT_EQ(l.meshes[1].file, "/abs/other.stl");
  EXPECT_DOUBLE_EQ(l.meshes[0].scale, 1.0);
  EXPECT_FALSE(l.meshes[0].color.has_value());
  EXPECT_LT(
      (l.meshes[0].world_from_mesh * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 3, 3)).norm(),
      1e-12);  // +x turned 90 deg about z is +y, then moved
}

}  // namespace
}  // namespace air
