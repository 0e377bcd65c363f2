// The pipe application's scene from a layout file (io/content_files): the shipped demo's pipes and
// junction box where the file puts them, within the room scene it is made for; placements;
// a broken mesh file named together with the layout's field.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "content/layout_scene.hpp"
#include "content/pipe_layout.hpp"
#include "content/pipe_mesh.hpp"
#include "content_files/content_loader.hpp"
#include "content_files/content_mesh_file.hpp"
#include "content_test_util.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

const std::string kRes = AIR_RESOURCE_DIR_FOR_TESTS;

TEST(LayoutScene, TheShippedDemo) {
  const ContentScene scene = loadLayoutScene(kRes + "/content/pipes_demo.yaml");
  EXPECT_EQ(scene.name, "pipes_demo");
  ASSERT_EQ(scene.meshes.size(), 4U);  // supply, vent, conduit, junction box
  for (const ContentMesh& m : scene.meshes) {
    ASSERT_FALSE(m.triangles.empty());
    EXPECT_EQ(m.colors.size(), m.positions.size());
    EXPECT_EQ(m.normals.size(), m.positions.size());
    EXPECT_EQ(m.texture, -1);
    // Within the `room` scene it is made for: in front of the front wall (z = 2.2), above the
    // floor (y = 1.0), below the ceiling (y = -1.6), between the side walls (x = +-2.5).
    const Eigen::AlignedBox3d b = test::bounds(m);
    EXPECT_LE(b.max().z(), 2.2 + 1e-6);
    EXPECT_LE(b.max().y(), 1.0 + 1e-6);
    EXPECT_GE(b.min().y(), -1.6 - 1e-6);
    EXPECT_GE(b.min().x(), -2.5 - 1e-6);
    EXPECT_LE(b.max().x(), 2.5 + 1e-6);
  }
  // The junction box: 300 x 300 x 100 mm at scale 0.001, its back on the wall at z = 2.2.
  const Eigen::AlignedBox3d box = test::bounds(scene.meshes[3]);
  EXPECT_LT((box.min() - Eigen::Vector3d(-1.5, -0.7, 2.1)).norm(), 1e-6);
  EXPECT_LT((box.max() - Eigen::Vector3d(-1.2, -0.4, 2.2)).norm(), 1e-6);
  EXPECT_LT((scene.meshes[3].colors[0] - Eigen::Vector3f(0.85F, 0.72F, 0.18F)).norm(), 1e-6F);
  // The conduit (no caps) ends inside the box's right side (x = -1.2).
  const PipeLayout layout = loadPipeLayout(kRes + "/content/pipes_demo.yaml");
  const Eigen::Vector3d end = pipeCentreline(layout.pipes.at(2)).back().position;
  EXPECT_NEAR(end.x(), -1.2, 1e-9);
  EXPECT_GT(end.y() - 0.012, box.min().y());
  EXPECT_LT(end.y() + 0.012, box.max().y());
  EXPECT_GT(end.z() - 0.012, box.min().z());
  EXPECT_NEAR(test::bounds(scene.meshes[2]).min().x(), -2.5, 1e-6);  // out of the left wall
}

TEST(LayoutScene, PlacementScalesRotatesAndMoves) {
  const ContentMesh cube = readContentMesh(std::string(AIR_TEST_DATA_DIR) + "/content/cube.obj");
  MeshPlacement p;
  p.scale = 2.0;
  p.world_from_mesh.linear() =
      Eigen::AngleAxisd(0.25 * 3.14159265358979, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.world_from_mesh.translation() = Eigen::Vector3d(1, 0, 3);
  const ContentMesh placed = placeMesh(cube, p);
  ASSERT_EQ(placed.positions.size(), cube.positions.size());
  for (std::size_t i = 0; i < cube.positions.size(); ++i) {
    const Eigen::Vector3d expected = p.world_from_mesh * (2.0 * cube.positions[i].cast<double>());
    EXPECT_LT((placed.positions[i].cast<double>() - expected).norm(), 1e-6);
    EXPECT_LT(
        (placed.normals[i] - p.world_from_mesh.linear().cast<float>() * cube.normals[i]).norm(),
        1e-6F);
    EXPECT_LT((placed.colors[i] - kDefaultMeshColor).norm(), 1e-7F);  // the file has none
  }
  // A cube of side 2 turned 45 degrees about z: sqrt(2) * 2 wide in x and y, 2 deep in z.
  const Eigen::AlignedBox3d b = test::bounds(placed);
  EXPECT_NEAR(b.sizes().x(), 2.0 * std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(b.sizes().z(), 2.0, 1e-5);
  EXPECT_LT((b.center() - Eigen::Vector3d(1, 0, 3)).norm(), 1e-5);
}

TEST(LayoutScene, BrokenMeshFileNamesTheLayoutFieldAndTheFile) {
  const test::TempDir dir("layout_scene");
  dir.write("broken.ply", "this is not a PLY file\n");
  const std::string layout = dir.write("l.yaml",
                                       "name: t\n"
                                       "meshes:\n"
                                       "  - file: " +
                                           dir.file("../nowhere.obj") + "\n");
  const std::string layout2 = dir.write("l2.yaml", "name: t\nmeshes:\n  - file: broken.ply\n");
  for (const auto& [file, mesh] : {std::pair<std::string, std::string>{layout, "nowhere.obj"},
                                   std::pair<std::string, std::string>{layout2, "broken.ply"}}) {
    try {
      loadLayoutScene(file);
      ADD_FAILURE() << file << " was accepted";
    } catch (const FileError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_EQ(e.field(), "meshes[0].file");
      EXPECT_NE(std::string(e.what()).find(mesh), std::string::npos) << e.what();
    }
  }
}

TEST(LayoutScene, ContentAssetsOfEachKind) {
  const ContentAssets pipes = loadContentAssets(ContentKind::Pipes, "", kRes);
  EXPECT_EQ(pipes.layout.meshes.size(), 4U);
  const ContentAssets pano = loadContentAssets(ContentKind::Panorama, "", kRes);
  ASSERT_TRUE(pano.panorama.has_value());
  EXPECT_EQ(pano.panorama->image().cols, 2048);
  EXPECT_NO_THROW(loadContentAssets(ContentKind::Checker, ""));
  EXPECT_THROW(loadContentAssets(ContentKind::Panorama, "/nonexistent/pano.jpg"), FileError);
}

}  // namespace
}  // namespace air
