// The Gray-code capture folder (one sub-folder per pose, images numbered in projection order),
// and the calibration file and summary.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calibration/graycode_calibration.hpp"
#include "calibration/graycode_decoder.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "graycode_synth.hpp"

namespace air {
namespace {

namespace fs = std::filesystem;

/// A fresh folder under the system temp folder, removed afterwards.
class TempFolder {
 public:
  explicit TempFolder(const std::string& name)
      : path_(fs::temp_directory_path() /
              (name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
               "_" + std::to_string(reinterpret_cast<std::uintptr_t>(this)))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A 4x4 projector needs 2 + 2 bits: 8 patterns, white and black, 10 images per pose.
const cv::Size kTinyProjector(4, 4);

std::string indexName(int i) {
  char name[16];
  std::snprintf(name, sizeof(name), "%03d.png", i);
  return name;
}

/// Pose folders whose images are named `name(i)` for i = 0 .. count-1.
template <typename Name>
void writeNamedCapture(const fs::path& dir, const std::vector<std::string>& poses, int count,
                       Name name) {
  const cv::Mat image(6, 8, CV_8UC1, cv::Scalar(128));
  for (const std::string& p : poses) {
    fs::create_directories(dir / p);
    for (int i = 0; i < count; ++i)
      ASSERT_TRUE(cv::imwrite((dir / p / name(i)).string(), image + i));  // image i holds i
  }
}

/// Pose folders of tiny 8x6 images named 000.png, 001.png, ..., `count` each.
void writeTinyCapture(const fs::path& dir, const std::vector<std::string>& poses, int count) {
  writeNamedCapture(dir, poses, count, indexName);
}

/// Runs `f`, which must throw FileError; returns it.
template <typename F>
FileError fileErrorOf(F f) {
  try {
    f();
  } catch (const FileError& e) {
    return e;
  }
  ADD_FAILURE() << "no FileError";
  return FileError("", "", "");
}

TEST(GrayCodeCapture, ScansAValidFolderInPoseAndProjectionOrder) {
  TempFolder tmp("graycode_scan");
  writeTinyCapture(tmp.path(), {"pose_b", "pose_a", "pose_c"}, 10);
  std::ofstream(tmp.path() / "pose_a" / "notes.txt") << "not an image, ignored";
  const GrayCodeCaptureFolder c = scanGrayCodeCapture(tmp.path().string(), kTinyProjector);
  ASSERT_EQ(c.poses.size(), 3u);
  EXPECT_EQ(c.poses[0].name, "pose_a");
  EXPECT_EQ(c.poses[2].name, "pose_c");
  ASSERT_EQ(c.poses[1].files.size(), 10u);
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(fs::path(c.poses[1].files[static_cast<size_t>(i)]).filename().string(), indexName(i));
  const GrayCodePose p = loadGrayCodePose(c.poses[1]);
  EXPECT_EQ(p.name, "pose_b");
  ASSERT_EQ(p.images.size(), 10u);
  EXPECT_EQ(p.images[3].type(), CV_8UC1);
}

TEST(GrayCodeCapture, AMissingImageNamesTheFolderAndTheFile) {
  TempFolder tmp("graycode_missing");
  writeTinyCapture(tmp.path(), {"pose_a", "pose_b"}, 10);
  fs::remove(tmp.path() / "pose_b" / "007.png");
  const FileError e =
      fileErrorOf([&] { scanGrayCodeCapture(tmp.path().string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "pose_b" / "007.png").string());
  const std::string what = e.what();
  EXPECT_NE(what.find("pose_b/007.png"), std::string::npos) << what;
  EXPECT_NE(what.find("is missing: pose folder pose_b holds 9 images, 10 expected for a 4x4 "
                      "projector (8 Gray-code patterns, then white, then black)"),
            std::string::npos)
      << what;
}

TEST(GrayCodeCapture, AWrongCountNamesTheFolderAndTheFile) {
  TempFolder tmp("graycode_count");
  // Too few: the sequence stops early, so the first absent index is named.
  writeTinyCapture(tmp.path() / "short", {"pose_a"}, 8);
  FileError e =
      fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "short").string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "short" / "pose_a" / "008.png").string()) << e.what();
  EXPECT_NE(std::string(e.what()).find("holds 8 images, 10 expected"), std::string::npos)
      << e.what();
  // Too many: the image beyond the sequence is named.
  writeTinyCapture(tmp.path() / "long", {"pose_a"}, 11);
  e = fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "long").string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "long" / "pose_a" / "010.png").string()) << e.what();
  EXPECT_NE(std::string(e.what()).find("beyond the sequence: pose folder pose_a holds 11 images"),
            std::string::npos)
      << e.what();
  // A capture for another projector: 10 images where a 1280x800 projector needs 44.
  writeTinyCapture(tmp.path() / "other", {"pose_a"}, 10);
  e = fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "other").string(), {1280, 800}); });
  EXPECT_NE(std::string(e.what()).find("holds 10 images, 44 expected for a 1280x800 projector"),
            std::string::npos)
      << e.what();
}

TEST(GrayCodeCapture, MisnamedAndDuplicatedImagesAreNamed) {
  TempFolder tmp("graycode_names");
  writeTinyCapture(tmp.path() / "a", {"pose_a"}, 10);
  cv::imwrite((tmp.path() / "a" / "pose_a" / "white.png").string(), cv::Mat(6, 8, CV_8UC1));
  FileError e =
      fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "a").string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "a" / "pose_a" / "white.png").string());
  EXPECT_NE(std::string(e.what()).find("is not named by its projection index"), std::string::npos);
  writeTinyCapture(tmp.path() / "b", {"pose_a"}, 10);
  cv::imwrite((tmp.path() / "b" / "pose_a" / "3.png").string(), cv::Mat(6, 8, CV_8UC1));
  e = fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "b").string(), kTinyProjector); });
  EXPECT_NE(std::string(e.what()).find("same projection index as"), std::string::npos) << e.what();
}

/// prefix + i zero-padded to `digits` + ext: numbered("img_", 4, ".jpg")(7) is img_0007.jpg.
auto numbered(std::string prefix, std::size_t digits, std::string ext) {
  return [=](int i) {
    std::string n = std::to_string(i);
    if (n.size() < digits) n.insert(0, digits - n.size(), '0');
    return prefix + n + ext;
  };
}

// The layouts capture tools write: the Python procam tools' graycode_00.png, bare 00.png,
// img_0001.jpg counting from 1, unpadded 0.png ... 9.png (sorted by number, not by name).
TEST(GrayCodeCapture, AnyNumberedNamingIsReadInNumberOrder) {
  TempFolder tmp("graycode_naming");
  struct Case {
    const char* prefix;
    std::size_t digits;
    const char* ext;
    int first;
    const char* described;
  };
  const Case cases[] = {
      {"graycode_", 2, ".png", 0, "graycode_00.png ... graycode_09.png"},
      {"", 2, ".png", 0, "00.png ... 09.png"},
      {"img_", 4, ".png", 1, "img_0001.png ... img_0010.png"},
      {"", 1, ".tif", 0, "0.tif ... 9.tif"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.described);
    const fs::path dir = tmp.path() / std::to_string(&c - cases);
    const auto name = numbered(c.prefix, c.digits, c.ext);
    writeNamedCapture(dir, {"pose_10", "pose_2", "pose_1"}, 10,
                      [&](int i) { return name(i + c.first); });
    const GrayCodeCaptureFolder scan = scanGrayCodeCapture(dir.string(), kTinyProjector);
    ASSERT_EQ(scan.poses.size(), 3u);
    // Natural order of the pose folders, the images by number.
    EXPECT_EQ(scan.poses[0].name, "pose_1");
    EXPECT_EQ(scan.poses[1].name, "pose_2");
    EXPECT_EQ(scan.poses[2].name, "pose_10");
    EXPECT_EQ(scan.poses[1].naming.first, c.first);
    const GrayCodePose pose = loadGrayCodePose(scan.poses[1]);
    ASSERT_EQ(pose.images.size(), 10u);
    for (int i = 0; i < 10; ++i)
      EXPECT_EQ(pose.images[static_cast<size_t>(i)].at<unsigned char>(0, 0), 128 + i) << i;
    EXPECT_EQ(describeGrayCodeCapture(scan),
              "3 pose folders (pose_1 ... pose_10), 10 images each "
              "named " +
                  std::string(c.described) + ", in number order");
  }
}

TEST(GrayCodeCapture, AFolderThatDoesNotFitSaysWhichFileAndWhy) {
  TempFolder tmp("graycode_misfit");
  // Two namings in one pose folder.
  writeNamedCapture(tmp.path() / "mixed", {"pose_a"}, 10, numbered("graycode_", 2, ".png"));
  cv::imwrite((tmp.path() / "mixed" / "pose_a" / "frame_03.png").string(), cv::Mat(6, 8, CV_8UC1));
  FileError e =
      fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "mixed").string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "mixed" / "pose_a" / "graycode_00.png").string()) << e.what();
  EXPECT_NE(std::string(e.what()).find("is named 'graycode_N.png', the pose folder's first image "
                                       "frame_03.png 'frame_N.png': one naming per pose folder"),
            std::string::npos)
      << e.what();
  // A sequence that starts past 1 (a truncated copy).
  writeNamedCapture(tmp.path() / "late", {"pose_a"}, 10,
                    [](int i) { return numbered("img_", 4, ".png")(i + 5); });
  e = fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "late").string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "late" / "pose_a" / "img_0005.png").string());
  EXPECT_NE(std::string(e.what()).find("starts the sequence at 5: the first projection is "
                                       "numbered 0 or 1"),
            std::string::npos)
      << e.what();
  // A gap in a 1-based sequence names the missing file in the folder's own style.
  writeNamedCapture(tmp.path() / "gap", {"pose_a"}, 10,
                    [](int i) { return numbered("img_", 4, ".jpg")(i + 1); });
  fs::remove(tmp.path() / "gap" / "pose_a" / "img_0004.jpg");
  e = fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "gap").string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "gap" / "pose_a" / "img_0004.jpg").string()) << e.what();
  // A pose folder without images.
  fs::create_directories(tmp.path() / "empty" / "pose_a");
  std::ofstream(tmp.path() / "empty" / "pose_a" / "notes.txt") << "no images";
  e = fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "empty").string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "empty" / "pose_a").string());
  EXPECT_NE(std::string(e.what()).find("holds no images: 10 expected"), std::string::npos)
      << e.what();
}

// A file no camera image can be (a copy gone wrong, a disk image under a .png name) is refused by
// its size before anything is read into memory: a sparse 300 MiB file, no disk used.
TEST(GrayCodeCapture, AnOversizedImageIsRefusedBeforeItIsRead) {
  TempFolder tmp("graycode_huge");
  const fs::path huge = tmp.path() / "000.png";
  std::ofstream(huge) << "x";
  fs::resize_file(huge, std::uintmax_t{300} << 20);
  const FileError e = fileErrorOf([&] { readGreyImage(huge.string()); });
  EXPECT_EQ(e.file(), huge.string());
  EXPECT_NE(std::string(e.what()).find("is 300 MiB, more than an image of a capture can be (256 "
                                       "MiB)"),
            std::string::npos)
      << e.what();
}

TEST(GrayCodeCapture, NoFolderOrNoPosesIsRefused) {
  TempFolder tmp("graycode_nofolder");
  FileError e =
      fileErrorOf([&] { scanGrayCodeCapture((tmp.path() / "absent").string(), kTinyProjector); });
  EXPECT_EQ(e.file(), (tmp.path() / "absent").string());
  EXPECT_NE(std::string(e.what()).find("is not a folder"), std::string::npos);
  e = fileErrorOf([&] { scanGrayCodeCapture(tmp.path().string(), kTinyProjector); });
  EXPECT_NE(std::string(e.what()).find("holds no pose folders"), std::string::npos);
}

TEST(GrayCodeCapture, UnreadableOrMismatchedImagesAreNamedOnLoad) {
  TempFolder tmp("graycode_load");
  writeTinyCapture(tmp.path(), {"pose_a"}, 10);
  std::ofstream(tmp.path() / "pose_a" / "003.png", std::ios::trunc) << "not a png";
  cv::imwrite((tmp.path() / "pose_a" / "005.png").string(), cv::Mat(7, 8, CV_8UC1, cv::Scalar(1)));
  const GrayCodeCaptureFolder c = scanGrayCodeCapture(tmp.path().string(), kTinyProjector);
  FileError e = fileErrorOf([&] { loadGrayCodePose(c.poses[0]); });
  EXPECT_EQ(e.file(), (tmp.path() / "pose_a" / "003.png").string());
  EXPECT_NE(std::string(e.what()).find("cannot be read as an image"), std::string::npos);
  cv::imwrite((tmp.path() / "pose_a" / "003.png").string(), cv::Mat(6, 8, CV_8UC1));
  e = fileErrorOf([&] { loadGrayCodePose(c.poses[0]); });
  EXPECT_EQ(e.file(), (tmp.path() / "pose_a" / "005.png").string());
  EXPECT_NE(std::string(e.what()).find("is 8x7, the sequence's first image is 8x6"),
            std::string::npos)
      << e.what();
}

TEST(GrayCodeCapture, AFolderCalibratesAsTheSameImagesInMemory) {
  const testing::GrayCodeScene scene = testing::airLikeGrayCodeScene({640, 512}, {1280, 800});
  const testing::GrayCodeRenderer renderer(scene);
  const std::vector<Eigen::Isometry3d> truth = testing::graycodeBoardPoses(scene, 4);
  TempFolder tmp("graycode_folder");
  std::vector<GrayCodePose> poses;
  for (size_t i = 0; i < truth.size(); ++i) {
    GrayCodePose p =
        renderer.render(truth[i], "pose_" + std::to_string(i), 40u + static_cast<unsigned>(i)).pose;
    fs::create_directories(tmp.path() / p.name);
    for (size_t k = 0; k < p.images.size(); ++k)
      ASSERT_TRUE(cv::imwrite((tmp.path() / p.name / indexName(static_cast<int>(k))).string(),
                              p.images[k]));
    poses.push_back(std::move(p));
  }
  GrayCodeCalibrationOptions options;
  options.board = scene.board;
  options.projector = scene.projector.size();
  const GrayCodeCalibration from_folder = calibrateGrayCodeCapture(tmp.path().string(), options);
  const GrayCodeCalibration in_memory = calibrateGrayCode(poses, options);
  // PNG is lossless: the same pixels, so the same numbers.
  EXPECT_DOUBLE_EQ(from_folder.projector.fx, in_memory.projector.fx);
  EXPECT_DOUBLE_EQ(from_folder.projector.cy, in_memory.projector.cy);
  EXPECT_DOUBLE_EQ(from_folder.stereo_rms, in_memory.stereo_rms);
  EXPECT_TRUE(from_folder.camera_from_projector.isApprox(in_memory.camera_from_projector, 1e-12));
  ASSERT_EQ(from_folder.poses.size(), 4u);
  EXPECT_EQ(from_folder.poses[3].name, "pose_3");
  EXPECT_TRUE(from_folder.poses[3].used) << from_folder.poses[3].reason;
  // A quarter-size camera sees coarser corners; still a projector within 1 % (a sanity bound
  // for the folder path: the accuracy targets are tested at full size).
  EXPECT_NEAR(from_folder.projector.fx, scene.projector.fx, 0.01 * scene.projector.fx);
}

// The windows' bits decoded as the images arrive (GrayCodeBits, the folder path) against OpenCV's
// getProjPixel over all images at once (decodePixels, the in-memory path): the same pixels, the
// same projector coordinates, bit for bit, on a rendered pose whose stripe edges leave some pixels
// ambiguous. A second decoder threshold (white_threshold 12) makes more of them so.
TEST(GrayCodeBits, DecodeTheWindowsAsOpenCvDoesFromAllImages) {
  const testing::GrayCodeScene scene = testing::airLikeGrayCodeScene({640, 512}, {1280, 800});
  const testing::GrayCodeRenderer renderer(scene);
  const std::vector<Eigen::Isometry3d> truth = testing::graycodeBoardPoses(scene, 2);
  const GrayCodePose pose = renderer.render(truth[1], "pose_1", 7u).pose;
  for (const int threshold : {4, 12}) {
    SCOPED_TRACE(threshold);
    GrayCodeDecodeOptions o;
    o.white_threshold = threshold;
    const GrayCodeDecoder decoder(scene.projector.size(), o);
    const GrayCodeLayout& layout = decoder.layout();
    GrayCodeWindows w = decoder.windows(pose.name, pose.images[layout.white_index],
                                        pose.images[layout.black_index], scene.board);
    ASSERT_TRUE(w.corners.reason.empty()) << w.corners.reason;
    const cv::Mat all = decoder.decodePixels(pose.images, w.mask);
    GrayCodeBits bits(decoder, w);
    for (int i = 0; i < layout.pattern_images; ++i)
      bits.add(i, pose.images[static_cast<size_t>(i)].clone());  // each image its own buffer
    const cv::Mat streamed = bits.decoded();
    ASSERT_EQ(streamed.size(), all.size());
    int decoded = 0;
    int lit = cv::countNonZero(w.mask);
    int differ = 0;
    for (int y = 0; y < all.rows; ++y)
      for (int x = 0; x < all.cols; ++x) {
        const cv::Vec2i a = all.at<cv::Vec2i>(y, x);
        const cv::Vec2i b = streamed.at<cv::Vec2i>(y, x);
        differ += a != b ? 1 : 0;
        decoded += a[0] >= 0 ? 1 : 0;
      }
    EXPECT_EQ(differ, 0);
    EXPECT_GT(decoded, lit / 2);  // most of the windows decode
    EXPECT_LT(decoded, lit);      // and some pixels are ambiguous or in shadow
    // The corners from the streamed bits are those of the in-memory path.
    const GrayCodePoseCorners from_all = decoder.projectorCorners(pose, scene.board);
    const GrayCodePoseCorners from_bits = decoder.cornersFromDecoded(std::move(w), streamed);
    ASSERT_EQ(from_bits.projector.size(), from_all.projector.size());
    for (size_t i = 0; i < from_all.projector.size(); ++i)
      EXPECT_EQ(from_bits.projector[i], from_all.projector[i]) << i;
  }
}

// The folder reader: each pose's white and black images first, then its patterns in order; a pose
// `use` gives up on is not read further (its unreadable image is never opened); an unreadable
// image of a pose that is read is named; what `use` throws stops the readers.
TEST(GrayCodeCapture, ImagesArriveWhiteAndBlackFirstAndASkippedPoseIsNotRead) {
  TempFolder tmp("graycode_stream");
  writeNamedCapture(tmp.path(), {"pose_0", "pose_1", "pose_2"}, 10, numbered("", 3, ".png"));
  std::ofstream(tmp.path() / "pose_1" / "004.png", std::ios::trunc) << "not a png";
  const GrayCodeCaptureFolder c = scanGrayCodeCapture(tmp.path().string(), kTinyProjector);
  const GrayCodeLayout layout = GrayCodeLayout::of(kTinyProjector);  // white 8, black 9
  for (const unsigned threads : {1u, 2u, 3u}) {
    SCOPED_TRACE(threads);
    std::vector<std::pair<std::size_t, int>> seen;
    forEachGrayCodeImage(c, threads, 3, [&](std::size_t k, int index, const cv::Mat& image) {
      EXPECT_EQ(image.at<unsigned char>(0, 0), 128 + index);  // image i holds i
      seen.emplace_back(k, index);
      return k != 1 || index != layout.black_index;  // give pose_1 up after its black image
    });
    std::vector<std::pair<std::size_t, int>> expected;
    for (std::size_t k = 0; k < 3; ++k) {
      expected.emplace_back(k, layout.white_index);
      expected.emplace_back(k, layout.black_index);
      if (k != 1)
        for (int i = 0; i < layout.pattern_images; ++i) expected.emplace_back(k, i);
    }
    EXPECT_EQ(seen, expected);
    // Read to the end, pose_1's broken image is named.
    const FileError e = fileErrorOf([&] {
      forEachGrayCodeImage(c, threads, 3, [](std::size_t, int, const cv::Mat&) { return true; });
    });
    EXPECT_EQ(e.file(), (tmp.path() / "pose_1" / "004.png").string());
    EXPECT_NE(std::string(e.what()).find("cannot be read as an image"), std::string::npos);
    // `use` throwing ends the reading with its exception.
    int calls = 0;
    EXPECT_THROW(forEachGrayCodeImage(c, threads, 3,
                                      [&](std::size_t, int, const cv::Mat&) -> bool {
                                        if (++calls == 4) throw InvalidInput("stop here");
                                        return true;
                                      }),
                 InvalidInput);
    EXPECT_EQ(calls, 4);
  }
}

GrayCodeCalibration sampleResult() {
  GrayCodeCalibration r;
  r.camera = PinholeCamera::fromFov(1280, 1024, 60.0);
  r.camera.dist = {-0.1, 0.05, 0.001, -0.002, 0.0};
  r.projector.width = 1280;
  r.projector.height = 800;
  r.projector.fx = 1921.5;
  r.projector.fy = 1923.25;
  r.projector.cx = 650.5;
  r.projector.cy = 761.0;
  r.projector.dist = {0.04, -0.03, 0.0, 0.0, 0.0};
  r.camera_from_projector.linear() = rotationFromEulerDegrees({-11.0, 1.5, 0.8});
  r.camera_from_projector.translation() = Eigen::Vector3d(0.12, -0.03, 0.01);
  r.camera_rms = 0.05;
  r.projector_rms = 0.1;
  r.stereo_rms = 0.08;
  r.seconds = 0.75;
  GrayCodePoseReport p;
  p.name = "pose_0";
  p.used = true;
  p.corners_found = 54;
  p.corners_used = 52;
  p.corners_rejected = 2;
  p.rejection = "2 of 54 corners rejected: 2 outside the projector image";
  p.decoded_fraction = 0.88;
  r.poses.push_back(p);
  return r;
}

TEST(GrayCodeResult, FileHoldsOpenCvBlocksAndReadsBack) {
  TempFolder tmp("graycode_result");
  const std::string path = (tmp.path() / "projector.yaml").string();
  const GrayCodeCalibration r = sampleResult();
  saveGrayCodeCalibration(path, r);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  // Read with OpenCV alone, by the names other tools expect.
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k;
  fs["projector"]["camera_matrix"] >> k;
  EXPECT_DOUBLE_EQ(k.at<double>(0, 0), 1921.5);
  EXPECT_DOUBLE_EQ(k.at<double>(1, 2), 761.0);
  cv::Mat d;
  fs["camera"]["distortion_coefficients"] >> d;
  EXPECT_DOUBLE_EQ(d.at<double>(0, 3), -0.002);
  EXPECT_EQ(static_cast<int>(fs["projector"]["image_height"]), 800);
  EXPECT_EQ(static_cast<int>(fs["camera"]["image_width"]), 1280);
  cv::Mat rm;
  cv::Mat t;
  fs["R"] >> rm;
  fs["T"] >> t;
  EXPECT_NEAR(rm.at<double>(1, 2), r.camera_from_projector.linear()(1, 2), 1e-15);
  EXPECT_DOUBLE_EQ(t.at<double>(0), 0.12);
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["rms"]), 0.08);
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["projector"]["rms"]), 0.1);
  fs.release();

  const GrayCodeCalibration back = loadGrayCodeCalibration(path);
  EXPECT_DOUBLE_EQ(back.projector.fy, 1923.25);
  EXPECT_EQ(back.camera.dist, r.camera.dist);
  EXPECT_TRUE(back.camera_from_projector.isApprox(r.camera_from_projector, 1e-12));
  EXPECT_DOUBLE_EQ(back.camera_rms, 0.05);
  ASSERT_EQ(back.poses.size(), 1u);
  EXPECT_EQ(back.poses[0].corners_used, 52);
  EXPECT_EQ(back.poses[0].rejection, r.poses[0].rejection);

  // A file without the projector block names the field.
  {
    cv::FileStorage w(path, cv::FileStorage::WRITE);
    w << "camera"
      << "{"
      << "camera_matrix" << cv::Mat::eye(3, 3, CV_64F) << "}";
  }
  const FileError e = fileErrorOf([&] { loadGrayCodeCalibration(path); });
  EXPECT_FALSE(e.field().empty()) << e.what();
}

TEST(GrayCodeResult, SummaryHoldsTheFiguresScriptsRead) {
  const GrayCodeCalibration r = sampleResult();
  const GrayCodeSummary s = summarizeGrayCodeCalibration(r);
  EXPECT_EQ(s.camera.fx, r.camera.fx);
  EXPECT_EQ(s.camera.cy, r.camera.cy);
  EXPECT_EQ(s.camera.dist, r.camera.dist);
  EXPECT_EQ(s.projector.fy, 1923.25);
  EXPECT_EQ(s.projector.cx, 650.5);
  // R row-major: element (i, j) at 3 i + j (the rotation is not symmetric, so order shows).
  const Eigen::Matrix3d rot = r.camera_from_projector.linear();
  ASSERT_GT(std::abs(rot(0, 1) - rot(1, 0)), 1e-3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_EQ(s.camera_from_projector.R[static_cast<size_t>(3 * i + j)], rot(i, j));
  EXPECT_EQ(s.camera_from_projector.t[0], 0.12);
  EXPECT_EQ(s.camera_from_projector.t[2], 0.01);
  EXPECT_EQ(s.rms.camera, 0.05);
  EXPECT_EQ(s.rms.projector, 0.1);
  EXPECT_EQ(s.rms.stereo, 0.08);
  EXPECT_EQ(s.seconds, 0.75);
}

}  // namespace
}  // namespace air
