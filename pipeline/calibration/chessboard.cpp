#include "calibration/chessboard.hpp"

#include <cstdint>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/pose.hpp"

namespace air {

namespace {

struct DictionaryName {
  const char* name;
  int id;
};

// cv::aruco::PREDEFINED_DICTIONARY_NAME, by name.
constexpr DictionaryName kDictionaries[] = {
    {"4X4_50", cv::aruco::DICT_4X4_50},
    {"4X4_100", cv::aruco::DICT_4X4_100},
    {"4X4_250", cv::aruco::DICT_4X4_250},
    {"4X4_1000", cv::aruco::DICT_4X4_1000},
    {"5X5_50", cv::aruco::DICT_5X5_50},
    {"5X5_100", cv::aruco::DICT_5X5_100},
    {"5X5_250", cv::aruco::DICT_5X5_250},
    {"5X5_1000", cv::aruco::DICT_5X5_1000},
    {"6X6_50", cv::aruco::DICT_6X6_50},
    {"6X6_100", cv::aruco::DICT_6X6_100},
    {"6X6_250", cv::aruco::DICT_6X6_250},
    {"6X6_1000", cv::aruco::DICT_6X6_1000},
    {"7X7_50", cv::aruco::DICT_7X7_50},
    {"7X7_100", cv::aruco::DICT_7X7_100},
    {"7X7_250", cv::aruco::DICT_7X7_250},
    {"7X7_1000", cv::aruco::DICT_7X7_1000},
    {"ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"APRILTAG_16H5", cv::aruco::DICT_APRILTAG_16h5},
    {"APRILTAG_25H9", cv::aruco::DICT_APRILTAG_25h9},
    {"APRILTAG_36H10", cv::aruco::DICT_APRILTAG_36h10},
    {"APRILTAG_36H11", cv::aruco::DICT_APRILTAG_36h11},
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

cv::Ptr<cv::aruco::CharucoBoard> charucoBoard(const BoardSpec& spec) {
  return cv::aruco::CharucoBoard::create(spec.cols, spec.rows, static_cast<float>(spec.square),
                                         static_cast<float>(spec.marker),
                                         cv::aruco::getPredefinedDictionary(spec.dictionary));
}

}  // namespace

std::vector<cv::Point3f> BoardSpec::objectPoints() const {
  if (kind == Kind::Charuco) return charucoBoard(*this)->chessboardCorners;
  std::vector<cv::Point3f> pts;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      pts.emplace_back(static_cast<float>(x * square), static_cast<float>(y * square), 0.0f);
  return pts;
}

std::string BoardSpec::invalidReason() const {
  if (cols < 2 || rows < 2)
    return kind == Kind::Chessboard ? "board: at least 2x2 inner corners"
                                    : "board: at least 2x2 squares";
  if (!(square > 0.0)) return "square must be positive";
  if (kind == Kind::Chessboard) return {};
  if (!(marker > 0.0) || marker >= square) return "marker must be positive and smaller than square";
  bool known = false;
  for (const DictionaryName& d : kDictionaries) known = known || d.id == dictionary;
  if (!known) return "dictionary " + std::to_string(dictionary) + " is not a predefined one";
  const int markers = cols * rows / 2;
  const int codes = cv::aruco::getPredefinedDictionary(dictionary)->bytesList.rows;
  if (markers > codes)
    return "a " + std::to_string(cols) + "x" + std::to_string(rows) + " ChArUco board needs " +
           std::to_string(markers) + " markers, the dictionary holds " + std::to_string(codes);
  return {};
}

bool BoardSpec::parseDictionary(const std::string& text, int* dictionary) {
  std::string t = upper(text);
  if (t.rfind("DICT_", 0) == 0) t = t.substr(5);
  for (const DictionaryName& d : kDictionaries)
    if (t == d.name) {
      *dictionary = d.id;
      return true;
    }
  return false;
}

std::string BoardSpec::dictionaryNames() {
  std::string out;
  for (const DictionaryName& d : kDictionaries) {
    if (!out.empty()) out += ", ";
    out += std::string("DICT_") + d.name;
  }
  return out;
}

cv::Mat drawCharucoBoard(const BoardSpec& spec, int pixels_per_square, int margin_px) {
  cv::Mat img;
  charucoBoard(spec)->draw(cv::Size(spec.cols * pixels_per_square + 2 * margin_px,
                                    spec.rows * pixels_per_square + 2 * margin_px),
                           img, margin_px, 1);
  return img;
}

int BoardSpec::cornerCount() const {
  return kind == Kind::Chessboard ? cols * rows : (cols - 1) * (rows - 1);
}

bool BoardSpec::parseSize(const std::string& text, int* cols, int* rows) {
  int c = 0;
  int r = 0;
  char x = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &c, &x, &r, &extra) != 3) return false;
  if ((x != 'x' && x != 'X') || c < 2 || r < 2) return false;
  *cols = c;
  *rows = r;
  return true;
}

namespace {

void measure(const cv::Mat& gray, BoardDetection* d) {
  const cv::Rect box = cv::boundingRect(d->corners) & cv::Rect(0, 0, gray.cols, gray.rows);
  d->coverage = static_cast<double>(box.area()) / (static_cast<double>(gray.cols) * gray.rows);
  if (box.area() <= 0) return;
  cv::Mat lap;
  cv::Laplacian(gray(box), lap, CV_64F);
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(lap, mean, stddev);
  // The Laplacian's variance grows with the square of the board's contrast as much as with its
  // sharpness: a projected board on a far wall, or one in dim light, is faint, not blurred. So it
  // is scaled to the contrast of a printed board in good light (kReferenceContrast grey levels
  // between its dark and light squares), the contrast measured as the spread between the 3rd and
  // 97th percentiles of the region's grey levels.
  constexpr double kReferenceContrast = 200.0;
  int histogram[256] = {};
  const cv::Mat region = gray(box);
  for (int r = 0; r < region.rows; ++r) {
    const std::uint8_t* row = region.ptr<std::uint8_t>(r);
    for (int c = 0; c < region.cols; ++c) ++histogram[row[c]];
  }
  const double total = static_cast<double>(box.area());
  const auto percentile = [&](double q) {
    double seen = 0.0;
    for (int i = 0; i < 256; ++i) {
      seen += histogram[i];
      if (seen >= q * total) return i;
    }
    return 255;
  };
  const double contrast = std::max(10.0, static_cast<double>(percentile(0.97) - percentile(0.03)));
  d->sharpness =
      stddev[0] * stddev[0] * (kReferenceContrast / contrast) * (kReferenceContrast / contrast);
}

// Mean grey level of a small disc at p, or -1 outside the image.
double sampleGrey(const cv::Mat& gray, cv::Point2f p, float radius) {
  const cv::Rect box(static_cast<int>(p.x - radius), static_cast<int>(p.y - radius),
                     static_cast<int>(2 * radius + 1), static_cast<int>(2 * radius + 1));
  const cv::Rect clipped = box & cv::Rect(0, 0, gray.cols, gray.rows);
  if (clipped.area() < box.area() / 2) return -1.0;
  return cv::mean(gray(clipped))[0];
}

// OpenCV may return the corners starting from either end. A board with one odd and one even
// corner count is not symmetric under a half turn: its outer square diagonal to one end corner is
// black, to the other white. AIR's convention (the virtual rig's boards, the projected patterns)
// starts at the corner next to the black outer square, so reverse when the other end is darker.
void canonicalOrder(const cv::Mat& gray, const BoardSpec& spec, std::vector<cv::Point2f>* c) {
  if ((spec.cols + spec.rows) % 2 == 0 || c->size() < 4) return;
  const std::vector<cv::Point2f>& k = *c;
  const size_t n = k.size();
  const size_t cols = static_cast<size_t>(spec.cols);
  const cv::Point2f first = k[0] - 0.5f * (k[1] - k[0]) - 0.5f * (k[cols] - k[0]);
  const cv::Point2f last =
      k[n - 1] + 0.5f * (k[n - 1] - k[n - 2]) + 0.5f * (k[n - 1] - k[n - 1 - cols]);
  const float r = 0.15f * static_cast<float>(cv::norm(k[1] - k[0]));
  const double g_first = sampleGrey(gray, first, r);
  const double g_last = sampleGrey(gray, last, r);
  if (g_first >= 0 && g_last >= 0 && g_last < g_first) std::reverse(c->begin(), c->end());
}

// The gradient-based refinement (Foerstner, cornerSubPix) in a window inside the neighbouring
// squares, which sees only the corner's own saddle: for the classic detector's corners, and for
// ChArUco, where OpenCV 4.6's interpolateCornersCharuco returns corners shifted by +0.5 px
// (opencv/opencv#25539; its own cornerSubPix call converts coordinates twice). The window grows
// with the corners' spacing in the image (more pixels, less noise) and stays within half a
// square, so no other corner enters (ChArUco: within the white gap between the corner and the
// markers of its two white squares).
void refineCorners(const cv::Mat& gray, const BoardSpec& spec, std::vector<cv::Point2f>* c) {
  if (c->size() < 2) return;
  double nearest = 1e30;  // ~ one square in the image
  for (size_t i = 0; i < c->size(); ++i)
    for (size_t j = i + 1; j < c->size(); ++j)
      nearest = std::min(nearest, static_cast<double>(cv::norm((*c)[i] - (*c)[j])));
  double fraction = 0.25;
  if (spec.kind == BoardSpec::Kind::Charuco)
    fraction = std::min(fraction, 0.45 * (spec.square - spec.marker) / spec.square);
  const int half = std::clamp(static_cast<int>(fraction * nearest), 2, 10);
  cv::cornerSubPix(gray, *c, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
}

}  // namespace

BoardDetection detectBoard(const cv::Mat& image, const BoardSpec& spec) {
  BoardDetection d;
  if (image.empty()) {
    d.reason = "empty image";
    return d;
  }
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);

  if (spec.kind == BoardSpec::Kind::Chessboard) {
    const cv::Size pattern(spec.cols, spec.rows);
    std::vector<cv::Point2f> corners;
    // Finding the board runs on an image whose long side is at most kDetectLongSide: the
    // detectors' cost grows with the pixels, and on a 1080p image without a board the classic
    // detector alone can search for minutes. A board found there is located again on the full
    // image by the sector-based detector with its own sub-pixel step (CALIB_CB_ACCURACY): on the
    // virtual rig's renders that is several times more accurate than cornerSubPix (front
    // intrinsics 0.006% against 0.05% focal error, end to end 0.25 px against 1.7 px).
    constexpr int kDetectLongSide = 1280;
    const int long_side = std::max(gray.cols, gray.rows);
    const double scale = long_side > kDetectLongSide ? double(kDetectLongSide) / long_side : 1.0;
    cv::Mat small = gray;
    if (scale < 1.0) cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
    bool ok = false;
    if (cv::findChessboardCornersSB(
            small, pattern, corners,
            cv::CALIB_CB_EXHAUSTIVE | (scale < 1.0 ? 0 : cv::CALIB_CB_ACCURACY))) {
      ok = scale == 1.0 ||
           cv::findChessboardCornersSB(gray, pattern, corners,
                                       cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    }
    if (!ok) {
      // The classic detector, for boards the sector-based one misses (strong blur, glare).
      ok = cv::findChessboardCorners(
          small, pattern, corners,
          cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
      if (ok && scale < 1.0)
        for (cv::Point2f& c : corners)  // pixel centres: x_full + 0.5 = (x_small + 0.5) / scale
          c = cv::Point2f(static_cast<float>((double(c.x) + 0.5) / scale - 0.5),
                          static_cast<float>((double(c.y) + 0.5) / scale - 0.5));
      if (ok) refineCorners(gray, spec, &corners);
    }
    if (!ok) {
      d.reason = "board not found (" + std::to_string(spec.cols) + "x" + std::to_string(spec.rows) +
                 " inner corners)";
      return d;
    }
    canonicalOrder(gray, spec, &corners);
    d.found = true;
    d.corners = std::move(corners);
    d.ids.resize(d.corners.size());
    for (size_t i = 0; i < d.ids.size(); ++i) d.ids[i] = static_cast<int>(i);
  } else {
    const auto board = charucoBoard(spec);
    const auto& dict = board->dictionary;
    std::vector<int> marker_ids;
    std::vector<std::vector<cv::Point2f>> markers;
    cv::aruco::detectMarkers(gray, dict, markers, marker_ids);
    if (marker_ids.size() < 4) {
      d.reason = "ChArUco board not found (" + std::to_string(marker_ids.size()) + " markers seen)";
      return d;
    }
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    cv::aruco::interpolateCornersCharuco(markers, marker_ids, gray, board, corners, ids);
    if (ids.size() < 6) {
      d.reason = "ChArUco board: only " + std::to_string(ids.size()) + " corners interpolated";
      return d;
    }
    refineCorners(gray, spec, &corners);
    d.found = true;
    d.corners = std::move(corners);
    d.ids = std::move(ids);
  }
  measure(gray, &d);
  return d;
}

std::optional<Eigen::Isometry3d> cameraFromBoard(const std::vector<cv::Point3f>& object_points,
                                                 const std::vector<cv::Point2f>& image_points,
                                                 const PinholeCamera& camera) {
  cv::Mat rvec;
  cv::Mat tvec;
  if (!cv::solvePnP(object_points, image_points, camera.cameraMatrix(), camera.distCoeffs(), rvec,
                    tvec, false, cv::SOLVEPNP_ITERATIVE))
    return std::nullopt;
  return poseFromRotationVector({rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)},
                                {tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)});
}

}  // namespace air
