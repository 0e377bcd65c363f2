// Mesh files through VTK (io/content_files): tiny OBJ, STL, PLY and glTF files in
// tests/data/content load with the right vertex and triangle counts, bounds, normals and colours;
// broken ones are FileErrors naming the file, and nothing prints.
#include <gtest/gtest.h>

#include "content_files/content_mesh_file.hpp"
#include "content_test_util.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

const std::string kData = std::string(AIR_TEST_DATA_DIR) + "/content/";

void expectBounds(const ContentMesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::AlignedBox3d b = test::bounds(m);
  // The files hold a few decimals; float storage is exact to ~1e-7 at these sizes.
  EXPECT_LT((b.min() - lo).norm(), 1e-6) << b.min().transpose();
  EXPECT_LT((b.max() - hi).norm(), 1e-6) << b.max().transpose();
}

/// Every triangle's normal agrees with its vertices' normals and points away from `inside`.
void expectOutwardNormals(const ContentMesh& m, const Eigen::Vector3d& inside) {
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d face = test::faceNormal(m, t).normalized();
    const Eigen::Vector3d c =
        (test::vertex(m, t[0]) + test::vertex(m, t[1]) + test::vertex(m, t[2])) / 3.0;
    EXPECT_GT(face.dot(c - inside), 0.0);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d n = m.normals[static_cast<std::size_t>(t[k])].cast<double>();
      EXPECT_NEAR(n.norm(), 1.0, 1e-5);
      // Flat faces of a box split at its 90-degree edges: vertex normals equal face normals.
      EXPECT_GT(n.dot(face), 0.9999);
    }
  }
}

TEST(MeshFiles, ObjCube) {
  MeshFileOptions plain;
  plain.normals = false;
  const ContentMesh raw = readContentMesh(kData + "cube.obj", plain);
  EXPECT_EQ(raw.positions.size(), 8U);
  EXPECT_EQ(raw.triangles.size(), 12U);  // six quads, triangulated
  EXPECT_TRUE(raw.normals.empty());
  EXPECT_TRUE(raw.colors.empty());
  expectBounds(raw, Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5));

  const ContentMesh lit = readContentMesh(kData + "cube.obj");
  EXPECT_EQ(lit.positions.size(), 24U);  // each corner split into its three faces
  EXPECT_EQ(lit.triangles.size(), 12U);
  expectOutwardNormals(lit, Eigen::Vector3d::Zero());
  double area = 0.0;
  for (const auto& t : lit.triangles) area += 0.5 * test::faceNormal(lit, t).norm();
  EXPECT_NEAR(area, 6.0, 1e-6);
}

TEST(MeshFiles, StlTetrahedron) {
  const ContentMesh m = readContentMesh(kData + "tetra.stl");
  EXPECT_EQ(m.triangles.size(), 4U);
  // STL repeats each corner per facet; VTK merges them (4), normals split them again (12:
  // every edge of a tetrahedron is sharper than 30 degrees).
  EXPECT_EQ(readContentMesh(kData + "tetra.stl", {false, 30.0}).positions.size(), 4U);
  EXPECT_EQ(m.positions.size(), 12U);
  expectBounds(m, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, 0.2, 0.1));
  expectOutwardNormals(m, Eigen::Vector3d(0.05, 0.05, 0.02));
}

TEST(MeshFiles, PlyBoxWithColours) {
  const ContentMesh raw = readContentMesh(kData + "box.ply", {false, 30.0});
  EXPECT_EQ(raw.positions.size(), 8U);
  EXPECT_EQ(raw.triangles.size(), 12U);
  expectBounds(raw, Eigen::Vector3d(-0.1, -0.05, -0.2), Eigen::Vector3d(0.1, 0.05, 0.2));
  ASSERT_EQ(raw.colors.size(), 8U);
  // Red bytes on the z = -0.2 face, blue on z = +0.2; 255 is 1.0 in linear RGB as in sRGB.
  for (std::size_t i = 0; i < 8; ++i) {
    const Eigen::Vector3f expected =
        raw.positions[i].z() < 0 ? Eigen::Vector3f(1, 0, 0) : Eigen::Vector3f(0, 0, 1);
    EXPECT_LT((raw.colors[i] - expected).norm(), 1e-6F) << i;
  }
  const ContentMesh lit = readContentMesh(kData + "box.ply");
  EXPECT_EQ(lit.positions.size(), 24U);
  EXPECT_EQ(lit.colors.size(), 24U);  // colours follow the split vertices
  expectOutwardNormals(lit, Eigen::Vector3d::Zero());
}

TEST(MeshFiles, GltfTetrahedronWithItsNodeTransform) {
  // The file's node moves the tetrahedron by (1, 2, 3) and scales it by 2.
  const ContentMesh m = readContentMesh(kData + "tetra.gltf", {false, 30.0});
  EXPECT_EQ(m.positions.size(), 4U);
  EXPECT_EQ(m.triangles.size(), 4U);
  expectBounds(m, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1.6, 2.4, 3.2));
  const ContentMesh lit = readContentMesh(kData + "tetra.gltf");
  expectOutwardNormals(lit, Eigen::Vector3d(1.1, 2.1, 3.04));
}

TEST(MeshFiles, BrokenFilesNameTheFileAndPrintNothing) {
  const test::TempDir dir("meshes");
  const std::vector<std::string> files = {
      dir.file("missing.obj"),
      dir.write("unknown.xyz", "1 2 3\n"),
      dir.write("garbage.ply", "this is not a PLY file\n"),
      dir.write("empty.obj", "# nothing here\n"),
      dir.write("lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n"),
      dir.write("garbage.gltf", "{ this is not json"),
      dir.write("nomesh.gltf",
                "{\"asset\": {\"version\": \"2.0\"}, \"scenes\": [{}], \"scene\": 0}"),
      dir.write("garbage.stl", "solid x\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0\n"),
      dir.write("nan.ply",
                "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                "end_header\n0 0 nan\n1 0 0\n0 1 0\n3 0 1 2\n"),
      dir.write("truncated.glb", "glTF\x02"),
  };
  for (const std::string& f : files) {
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    try {
      readContentMesh(f);
      ADD_FAILURE() << f << " was accepted";
    } catch (const FileError& e) {
      EXPECT_EQ(e.file(), f);
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
    const std::string err = testing::internal::GetCapturedStderr();
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_TRUE(err.empty()) << f << " printed: " << err;
    EXPECT_TRUE(out.empty()) << f << " printed: " << out;
  }
}

}  // namespace
}  // namespace air
