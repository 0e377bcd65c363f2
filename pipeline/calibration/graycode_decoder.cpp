#include "calibration/graycode_decoder.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/structured_light.hpp>

#include "geometry/errors.hpp"

namespace air {

namespace {

using cv::structured_light::GrayCodePattern;

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

/// Median of white - black over the board's corner hull: the projector's contrast on the board.
double boardContrast(const cv::Mat& white, const cv::Mat& black,
                     const std::vector<cv::Point2f>& corners) {
  std::vector<cv::Point> hull;
  std::vector<cv::Point> pts;
  pts.reserve(corners.size());
  for (const cv::Point2f& c : corners) pts.emplace_back(cvRound(c.x), cvRound(c.y));
  cv::convexHull(pts, hull);
  cv::Mat mask = cv::Mat::zeros(white.size(), CV_8UC1);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  std::vector<int> histogram(256, 0);
  int n = 0;
  for (int y = 0; y < white.rows; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    const uchar* w = white.ptr<uchar>(y);
    const uchar* b = black.ptr<uchar>(y);
    for (int x = 0; x < white.cols; ++x)
      if (m[x]) {
        ++histogram[std::max(0, w[x] - b[x])];
        ++n;
      }
  }
  int seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += histogram[v];
    if (2 * seen >= n) return v;
  }
  return 0.0;
}

/// detectBoard at full resolution costs over a second for 1280x1024 (the sector-based detector
/// searches the whole image); found coarsely on a reduced image first, it is then run on the
/// board's region alone at full resolution, for the same sub-pixel corners at a tenth the cost.
BoardDetection detectBoardQuickly(const cv::Mat& image, const BoardSpec& board,
                                  bool full_resolution_search) {
  const cv::Rect image_rect(0, 0, image.cols, image.rows);
  BoardDetection last;
  bool searched = false;
  for (const int factor : {4, 2}) {
    if (image.cols / factor < 240 || image.rows / factor < 180) continue;
    cv::Mat small;
    cv::resize(image, small, cv::Size(image.cols / factor, image.rows / factor), 0, 0,
               cv::INTER_AREA);
    const BoardDetection coarse = detectBoard(small, board);
    searched = true;
    if (!coarse.found) {
      last = coarse;
      continue;
    }
    const cv::Rect box = cv::boundingRect(coarse.corners);
    // The outer squares and a white border must be inside: 2.5 squares beyond the corners.
    const double square = factor * std::max(box.width / std::max(1.0, board.cols - 1.0),
                                            box.height / std::max(1.0, board.rows - 1.0));
    const int m = static_cast<int>(std::ceil(2.5 * square)) + 2 * factor;
    const cv::Rect roi = cv::Rect(box.x * factor - m, box.y * factor - m,
                                  box.width * factor + 2 * m, box.height * factor + 2 * m) &
                         image_rect;
    BoardDetection fine = detectBoard(image(roi), board);
    if (!fine.found) {
      last = fine;
      continue;
    }
    for (cv::Point2f& c : fine.corners)
      c += cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
    const cv::Rect fine_box = cv::boundingRect(fine.corners) & image_rect;
    fine.coverage =
        static_cast<double>(fine_box.area()) / (static_cast<double>(image.cols) * image.rows);
    return fine;
  }
  // Searching a whole large image without a board takes detectBoard seconds; the reduced
  // searches find any board whose squares are a few pixels wide there.
  if (searched && !full_resolution_search) return last;
  return detectBoard(image, board);
}

}  // namespace

std::string GrayCodeDecodeOptions::invalidReason() const {
  if (white_threshold < 0 || white_threshold > 255) return "white_threshold must be in 0..255";
  if (black_threshold < 0 || black_threshold > 255) return "black_threshold must be in 0..255";
  if (window_radius < 3) return "window_radius must be at least 3 pixels";
  if (window_step < 1 || window_step > window_radius) return "window_step must be 1..window_radius";
  if (min_decoded_pixels < 8) return "min_decoded_pixels must be at least 8";
  if (!(ransac_threshold_px > 0.0)) return "ransac_threshold_px must be positive";
  return {};
}

GrayCodeDecoder::GrayCodeDecoder(cv::Size projector, GrayCodeDecodeOptions options)
    : layout_(GrayCodeLayout::of(projector)), options_(options) {
  const std::string why = options_.invalidReason();
  if (!why.empty()) throw InvalidInput("Gray-code decoding options: " + why);
  cv::Ptr<GrayCodePattern> code = GrayCodePattern::create(projector.width, projector.height);
  code->setWhiteThreshold(static_cast<size_t>(options_.white_threshold));
  code->setBlackThreshold(static_cast<size_t>(options_.black_threshold));
  if (static_cast<int>(code->getNumberOfPatternImages()) != layout_.pattern_images)
    throw InvalidInput("Gray code: OpenCV counts " +
                       std::to_string(code->getNumberOfPatternImages()) + " patterns for " +
                       sizeText(projector) + ", the layout " +
                       std::to_string(layout_.pattern_images));
  code_ = code;
}

cv::Mat GrayCodeDecoder::decodePixels(const std::vector<cv::Mat>& images,
                                      const cv::Mat& mask) const {
  CV_Assert(static_cast<int>(images.size()) == layout_.total_images);
  const cv::Size size = images.front().size();
  for (const cv::Mat& im : images) CV_Assert(im.type() == CV_8UC1 && im.size() == size);
  CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == size));
  const GrayCodePattern& code = *code_;
  const cv::Mat& white = images[static_cast<size_t>(layout_.white_index)];
  const cv::Mat& black = images[static_cast<size_t>(layout_.black_index)];
  const int lit = options_.black_threshold;
  cv::Mat out(size, CV_32SC2, cv::Scalar(-1, -1));
  // getProjPixel is const and keeps no state, so rows decode in parallel.
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
      const uchar* w = white.ptr<uchar>(y);
      const uchar* b = black.ptr<uchar>(y);
      cv::Vec2i* o = out.ptr<cv::Vec2i>(y);
      for (int x = 0; x < size.width; ++x) {
        if ((m && !m[x]) || w[x] - b[x] <= lit) continue;  // shadow mask, as OpenCV's decode()
        cv::Point p;
        if (code.getProjPixel(images, x, y, p)) continue;  // true: ambiguous bit or out of range
        o[x] = cv::Vec2i(p.x, p.y);
      }
    }
  });
  return out;
}

GrayCodeLocalMap GrayCodeDecoder::mapToProjector(const cv::Mat& decoded, cv::Point2f camera) const {
  CV_Assert(decoded.type() == CV_32SC2);
  GrayCodeLocalMap m;
  const int rad = options_.window_radius;
  const cv::Rect w =
      cv::Rect(cvRound(camera.x) - rad, cvRound(camera.y) - rad, 2 * rad + 1, 2 * rad + 1) &
      cv::Rect(0, 0, decoded.cols, decoded.rows);
  std::vector<cv::Point2f> cam;
  std::vector<cv::Point2f> proj;
  for (int y = w.y; y < w.y + w.height; ++y) {
    const cv::Vec2i* d = decoded.ptr<cv::Vec2i>(y);
    for (int x = w.x; x < w.x + w.width; ++x)
      if (d[x][0] >= 0) {
        cam.emplace_back(static_cast<float>(x), static_cast<float>(y));
        proj.emplace_back(static_cast<float>(d[x][0]), static_cast<float>(d[x][1]));
      }
  }
  m.decoded_pixels = static_cast<int>(cam.size());
  if (m.decoded_pixels < options_.min_decoded_pixels) {
    m.failure = GrayCodeLocalMap::Failure::TooFewDecoded;
    return m;
  }
  cv::Mat inliers;
  const cv::Mat h =
      cv::findHomography(cam, proj, cv::RANSAC, options_.ransac_threshold_px, inliers, 2000, 0.999);
  m.inliers = h.empty() ? 0 : cv::countNonZero(inliers);
  if (m.inliers < options_.min_decoded_pixels) {
    m.failure = GrayCodeLocalMap::Failure::NoHomography;
    return m;
  }
  std::vector<cv::Point2f> in{camera};
  std::vector<cv::Point2f> out;
  cv::perspectiveTransform(in, out, h);
  m.projector = out.front();
  const float slack = 0.5f;  // a corner on the projector's border pixel is still inside it
  const cv::Point2f& p = m.projector;
  if (!(p.x >= -slack && p.y >= -slack &&
        p.x <= static_cast<float>(layout_.projector.width - 1) + slack &&
        p.y <= static_cast<float>(layout_.projector.height - 1) + slack))
    m.failure = GrayCodeLocalMap::Failure::OutsideProjector;
  return m;
}

GrayCodePoseCorners GrayCodeDecoder::projectorCorners(const GrayCodePose& pose,
                                                      const BoardSpec& board) const {
  if (static_cast<int>(pose.images.size()) != layout_.total_images)
    throw InvalidInput("Gray-code pose " + pose.name + ": " + std::to_string(pose.images.size()) +
                       " images, " + std::to_string(layout_.total_images) + " expected for a " +
                       sizeText(layout_.projector) + " projector (" +
                       std::to_string(layout_.pattern_images) +
                       " Gray-code patterns, then white, then black)");
  std::vector<cv::Mat> gray(pose.images.size());
  for (size_t i = 0; i < pose.images.size(); ++i) {
    const cv::Mat& im = pose.images[i];
    if (im.empty() || im.size() != pose.images.front().size())
      throw InvalidInput("Gray-code pose " + pose.name + ": image " + std::to_string(i) + " is " +
                         sizeText(im.size()) + ", image 0 is " +
                         sizeText(pose.images.front().size()));
    if (im.depth() != CV_8U)
      throw InvalidInput("Gray-code pose " + pose.name + ": image " + std::to_string(i) +
                         " is not 8-bit");
    if (im.channels() == 3) {
      cv::cvtColor(im, gray[i], cv::COLOR_BGR2GRAY);
    } else if (im.channels() == 1) {
      gray[i] = im;
    } else {
      throw InvalidInput("Gray-code pose " + pose.name + ": image " + std::to_string(i) + " has " +
                         std::to_string(im.channels()) + " channels (1 or 3 expected)");
    }
  }
  GrayCodeWindows w = windows(pose.name, gray[static_cast<size_t>(layout_.white_index)],
                              gray[static_cast<size_t>(layout_.black_index)], board);
  if (!w.corners.reason.empty()) return w.corners;
  const cv::Mat decoded = decodePixels(gray, w.mask);
  return cornersFromDecoded(std::move(w), decoded);
}

GrayCodeWindows GrayCodeDecoder::windows(const std::string& name, const cv::Mat& white,
                                         const cv::Mat& black, const BoardSpec& board) const {
  GrayCodeWindows out;
  GrayCodePoseCorners& r = out.corners;
  r.name = name;

  r.board = detectBoardQuickly(white, board, options_.full_resolution_search);
  if (!r.board.found) {
    r.reason = "board not found in the white image: " + r.board.reason;
    return out;
  }
  r.contrast = boardContrast(white, black, r.board.corners);
  if (r.contrast <= options_.black_threshold) {
    char why[200];
    std::snprintf(why, sizeof(why),
                  "patterns not decoded: white and black images differ by a median of %.0f grey "
                  "levels on the board, more than %d needed (is the projector on and aimed at "
                  "the board?)",
                  r.contrast, options_.black_threshold);
    r.reason = why;
    return out;
  }

  // Decode only the union of the corner windows, on a lattice of window_step.
  const cv::Rect image_rect(0, 0, white.cols, white.rows);
  const int rad = options_.window_radius;
  cv::Mat& mask = out.mask;
  mask = cv::Mat::zeros(white.size(), CV_8UC1);
  for (const cv::Point2f& c : r.board.corners) {
    const cv::Rect w =
        cv::Rect(cvRound(c.x) - rad, cvRound(c.y) - rad, 2 * rad + 1, 2 * rad + 1) & image_rect;
    mask(w).setTo(255);
  }
  const int step = options_.window_step;
  if (step > 1)
    for (int y = 0; y < mask.rows; ++y) {
      uchar* m = mask.ptr<uchar>(y);
      for (int x = 0; x < mask.cols; ++x)
        if (y % step != 0 || x % step != 0) m[x] = 0;
    }
  out.white = white;
  out.black = black;
  return out;
}

GrayCodePoseCorners GrayCodeDecoder::cornersFromDecoded(GrayCodeWindows windows,
                                                        const cv::Mat& decoded) const {
  GrayCodePoseCorners r = std::move(windows.corners);
  const cv::Mat& mask = windows.mask;
  const int window_pixels = cv::countNonZero(mask);
  int decoded_count = 0;
  for (int y = 0; y < decoded.rows; ++y) {
    const cv::Vec2i* d = decoded.ptr<cv::Vec2i>(y);
    for (int x = 0; x < decoded.cols; ++x) decoded_count += d[x][0] >= 0 ? 1 : 0;
  }
  r.decoded_fraction = window_pixels > 0 ? static_cast<double>(decoded_count) / window_pixels : 0;

  int too_few = 0;
  int fewest = window_pixels;
  int no_fit = 0;
  int outside = 0;
  for (size_t i = 0; i < r.board.corners.size(); ++i) {
    const GrayCodeLocalMap m = mapToProjector(decoded, r.board.corners[i]);
    switch (m.failure) {
      case GrayCodeLocalMap::Failure::TooFewDecoded:
        ++too_few;
        fewest = std::min(fewest, m.decoded_pixels);
        continue;
      case GrayCodeLocalMap::Failure::NoHomography:
        ++no_fit;
        continue;
      case GrayCodeLocalMap::Failure::OutsideProjector:
        ++outside;
        continue;
      case GrayCodeLocalMap::Failure::None:
        break;
    }
    r.ids.push_back(r.board.ids[i]);
    r.camera.push_back(r.board.corners[i]);
    r.projector.push_back(m.projector);
    r.decoded_pixels.push_back(m.decoded_pixels);
  }
  r.corners_rejected = too_few + no_fit + outside;
  if (r.corners_rejected > 0) {
    std::string why = std::to_string(r.corners_rejected) + " of " +
                      std::to_string(r.board.corners.size()) + " corners rejected:";
    if (too_few > 0)
      why += " " + std::to_string(too_few) + " with too few decoded pixels (fewest " +
             std::to_string(fewest) + ", " + std::to_string(options_.min_decoded_pixels) +
             " needed);";
    if (no_fit > 0) why += " " + std::to_string(no_fit) + " without a consistent local homography;";
    if (outside > 0) why += " " + std::to_string(outside) + " outside the projector image;";
    why.pop_back();
    r.rejection = why;
  }
  if (r.ids.empty())
    r.reason = "patterns not decoded: " + std::to_string(decoded_count) + " of " +
               std::to_string(window_pixels) + " pixels around the corners decoded; " + r.rejection;
  return r;
}

GrayCodeBits::GrayCodeBits(const GrayCodeDecoder& decoder, const GrayCodeWindows& windows)
    : layout_(decoder.layout()),
      white_threshold_(decoder.options().white_threshold),
      size_(windows.mask.size()) {
  const int lit = decoder.options().black_threshold;
  for (int y = 0; y < windows.mask.rows; ++y) {
    const uchar* m = windows.mask.ptr<uchar>(y);
    const uchar* w = windows.white.ptr<uchar>(y);
    const uchar* b = windows.black.ptr<uchar>(y);
    for (int x = 0; x < windows.mask.cols; ++x)
      if (m[x] && w[x] - b[x] > lit) pixels_.push_back(y * size_.width + x);  // lit: decoded
  }
  gray_.assign(pixels_.size(), 0);
  ambiguous_.assign(pixels_.size(), 0);
  have_.assign(static_cast<std::size_t>(layout_.pattern_images), 0);
}

void GrayCodeBits::add(int index, const cv::Mat& image) {
  CV_Assert(index >= 0 && index < layout_.pattern_images && image.type() == CV_8UC1 &&
            image.size() == size_ && image.isContinuous());
  const int pair = index / 2;
  if (index % 2 == 0) {  // the pattern: its values wait for the inverse
    pending_.assign(pixels_.size(), 0);
    const uchar* d = image.ptr<uchar>();
    for (std::size_t i = 0; i < pixels_.size(); ++i) pending_[i] = d[pixels_[i]];
    pending_pair_ = pair;
  } else {
    CV_Assert(pending_pair_ == pair);  // the inverse right after its pattern
    const uchar* d = image.ptr<uchar>();
    // OpenCV's getProjPixel: a bit is the pattern brighter than its inverse; |difference| under
    // whiteThreshold makes the pixel ambiguous. Bits are most significant first, the columns'
    // then the rows'.
    const int bits = layout_.column_bits + layout_.row_bits;
    const std::uint64_t bit = std::uint64_t{1} << (bits - 1 - pair);
    for (std::size_t i = 0; i < pixels_.size(); ++i) {
      const int v1 = pending_[i];
      const int v2 = d[pixels_[i]];
      if (std::abs(v1 - v2) < white_threshold_) ambiguous_[i] = 1;
      if (v1 > v2) gray_[i] |= bit;
    }
    pending_pair_ = -1;
  }
  have_[static_cast<std::size_t>(index)] = 1;
}

cv::Mat GrayCodeBits::decoded() const {
  for (int i = 0; i < layout_.pattern_images; ++i) CV_Assert(have_[static_cast<std::size_t>(i)]);
  cv::Mat out(size_, CV_32SC2, cv::Scalar(-1, -1));
  const int row_bits = layout_.row_bits;
  const auto binary = [](std::uint32_t g) {
    for (std::uint32_t shift = g >> 1; shift != 0; shift >>= 1) g ^= shift;
    return g;
  };
  for (std::size_t i = 0; i < pixels_.size(); ++i) {
    if (ambiguous_[i]) continue;
    const auto column = binary(static_cast<std::uint32_t>(gray_[i] >> row_bits));
    const auto row = binary(static_cast<std::uint32_t>(gray_[i] & ((1u << row_bits) - 1u)));
    if (static_cast<int>(column) >= layout_.projector.width ||
        static_cast<int>(row) >= layout_.projector.height)
      continue;
    out.at<cv::Vec2i>(pixels_[i] / size_.width, pixels_[i] % size_.width) =
        cv::Vec2i(static_cast<int>(column), static_cast<int>(row));
  }
  return out;
}

}  // namespace air
