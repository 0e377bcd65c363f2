#include "calibration/chessboard.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/pose.hpp"

namespace air {

std::vector<cv::Point3f> BoardSpec::objectPoints() const {
  std::vector<cv::Point3f> pts;
  const int nx = kind == Kind::Chessboard ? cols : cols - 1;
  const int ny = kind == Kind::Chessboard ? rows : rows - 1;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x)
      pts.emplace_back(static_cast<float>(x * square), static_cast<float>(y * square), 0.0f);
  return pts;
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
  d->sharpness = stddev[0] * stddev[0];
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
    bool ok = cv::findChessboardCornersSB(gray, pattern, corners,
                                          cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    if (!ok) {
      ok = cv::findChessboardCorners(gray, pattern, corners,
                                     cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (ok)
        cv::cornerSubPix(
            gray, corners, cv::Size(5, 5), cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-3));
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
    const auto dict = cv::aruco::getPredefinedDictionary(spec.dictionary);
    const auto board =
        cv::aruco::CharucoBoard::create(spec.cols, spec.rows, static_cast<float>(spec.square),
                                        static_cast<float>(spec.marker), dict);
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
