// makeContent: each kind gives its scene for the frame (the checker follows the screen, the
// panorama the eye, the layout neither); kinds by name; missing assets are errors.
#include <gtest/gtest.h>

#include <filesystem>

#include "content/make_content.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

Eigen::Vector3d centroid(const ContentMesh& m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : m.positions) c += p.cast<double>();
  return c / static_cast<double>(m.positions.size());
}

TEST(MakeContent, KindsByName) {
  for (const ContentKind k : {ContentKind::Checker, ContentKind::Panorama, ContentKind::Pipes})
    EXPECT_EQ(contentKindFromString(toString(k)), k);
  try {
    contentKindFromString("movie");
    ADD_FAILURE() << "an unknown kind was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("checker, panorama, pipes"), std::string::npos);
  }
  const std::string res = AIR_RESOURCE_DIR_FOR_TESTS;
  EXPECT_TRUE(shippedContentFile(ContentKind::Checker, res).empty());
  for (const ContentKind k : {ContentKind::Panorama, ContentKind::Pipes})
    EXPECT_TRUE(std::filesystem::is_regular_file(shippedContentFile(k, res))) << toString(k);
}

TEST(MakeContent, EachKindFollowsWhatItDependsOn) {
  VirtualScreen a, b;
  b.lower_left += Eigen::Vector3d(0.3, 0, 0.5);
  b.lower_right += Eigen::Vector3d(0.3, 0, 0.5);
  b.upper_left += Eigen::Vector3d(0.3, 0, 0.5);
  const Eigen::Vector3d eye1(0, 0, 0), eye2(0.2, -0.1, -0.4);

  ContentAssets assets;
  assets.panorama.emplace(cv::Mat(8, 16, CV_8UC3, cv::Scalar::all(90)));
  ContentMesh m;
  m.positions = {{0, 0, 2}, {1, 0, 2}, {0, 1, 2}};
  m.triangles = {{0, 1, 2}};
  m.colors.assign(3, Eigen::Vector3f(1, 0, 0));
  assets.layout.meshes.push_back(m);
  const ContentOptions options;

  // Checker: on the screen, whatever the eye.
  const ContentScene c1 = makeContent(ContentKind::Checker, assets, options, eye1, a);
  const ContentScene c2 = makeContent(ContentKind::Checker, assets, options, eye2, b);
  EXPECT_LT((centroid(c1.meshes.at(0)) - a.centre()).norm(), 1e-6);  // the board is centred
  EXPECT_LT((centroid(c2.meshes.at(0)) - b.centre()).norm(), 1e-6);
  EXPECT_EQ(makeCheckerContent(a).scene.meshes[0].positions, c1.meshes[0].positions);

  // Panorama: around the eye, whatever the screen (the pole rows unbalance the centroid, so
  // compare the two frames' offset).
  const ContentScene p1 = makeContent(ContentKind::Panorama, assets, options, eye1, a);
  const ContentScene p2 = makeContent(ContentKind::Panorama, assets, options, eye2, b);
  EXPECT_LT((centroid(p2.meshes.at(0)) - centroid(p1.meshes.at(0)) - (eye2 - eye1)).norm(), 1e-5);
  EXPECT_EQ(p1.textures.size(), 1U);

  // Pipes: the layout as it is.
  const ContentScene l = makeContent(ContentKind::Pipes, assets, options, eye2, b);
  ASSERT_EQ(l.meshes.size(), 1U);
  EXPECT_EQ(l.meshes[0].positions, m.positions);

  const ContentAssets none;
  EXPECT_THROW(makeContent(ContentKind::Panorama, none, options, eye1, a), InvalidInput);
  EXPECT_THROW(makeContent(ContentKind::Pipes, none, options, eye1, a), InvalidInput);
  EXPECT_NO_THROW(makeContent(ContentKind::Checker, none, options, eye1, a));
}

}  // namespace
}  // namespace air
