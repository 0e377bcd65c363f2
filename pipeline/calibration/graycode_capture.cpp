#include "calibration/graycode_capture.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/graycode_patterns.hpp"
#include "geometry/errors.hpp"

namespace air {

namespace fs = std::filesystem;

namespace {

bool isImageExtension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const char* const kKnown[] = {".png", ".jpg",  ".jpeg", ".bmp",
                                       ".tif", ".tiff", ".pgm",  ".ppm"};
  for (const char* k : kKnown)
    if (ext == k) return true;
  return false;
}

bool allDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

/// The name a missing index would have, in the folder's own style (padding and extension).
std::string nameFor(int index, size_t digits, const std::string& ext) {
  std::string n = std::to_string(index);
  if (n.size() < digits) n.insert(0, digits - n.size(), '0');
  return n + ext;
}

GrayCodeCaptureFolder::Pose scanPose(const fs::path& folder, const GrayCodeLayout& layout) {
  GrayCodeCaptureFolder::Pose pose;
  pose.name = folder.filename().string();
  pose.folder = folder.string();
  std::map<int, fs::path> by_index;
  size_t digits = 3;
  std::string ext = ".png";
  std::vector<fs::path> entries;
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (e.is_regular_file()) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (const fs::path& p : entries) {
    if (!isImageExtension(p.extension().string())) continue;  // notes, thumbnails' sidecars
    const std::string stem = p.stem().string();
    if (stem.empty() || stem[0] == '.') continue;
    if (!allDigits(stem))
      throw FileError(p.string(), "",
                      "is not named by its projection index (000.png, 001.png, ... expected)");
    const int index = std::stoi(stem);
    auto [it, inserted] = by_index.emplace(index, p);
    if (!inserted)
      throw FileError(p.string(), "",
                      "has the same projection index as " + it->second.filename().string());
    digits = stem.size();
    ext = p.extension().string();
  }
  const int expected = layout.total_images;
  const std::string why_count =
      std::to_string(expected) + " expected for a " + sizeText(layout.projector) + " projector (" +
      std::to_string(layout.pattern_images) + " Gray-code patterns, then white, then black)";
  // Name the first missing file; else the first one beyond the sequence.
  for (int i = 0; i < expected; ++i)
    if (!by_index.count(i))
      throw FileError((folder / nameFor(i, digits, ext)).string(), "",
                      "is missing: pose folder " + pose.name + " holds " +
                          std::to_string(by_index.size()) + " images, " + why_count);
  for (const auto& [index, p] : by_index)
    if (index >= expected)
      throw FileError(p.string(), "",
                      "is beyond the sequence: pose folder " + pose.name + " holds " +
                          std::to_string(by_index.size()) + " images, " + why_count);
  for (const auto& kv : by_index) pose.files.push_back(kv.second.string());
  return pose;
}

}  // namespace

GrayCodeCaptureFolder scanGrayCodeCapture(const std::string& dir, cv::Size projector) {
  const GrayCodeLayout layout = GrayCodeLayout::of(projector);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw FileError(dir, "", "is not a folder (a Gray-code capture folder was expected)");
  GrayCodeCaptureFolder capture;
  capture.dir = dir;
  capture.projector = projector;
  std::vector<fs::path> folders;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string().rfind('.', 0) != 0)
      folders.push_back(e.path());
  std::sort(folders.begin(), folders.end());
  if (folders.empty())
    throw FileError(dir, "",
                    "holds no pose folders (one sub-folder of images per board pose expected)");
  for (const fs::path& f : folders) capture.poses.push_back(scanPose(f, layout));
  return capture;
}

GrayCodePose loadGrayCodePose(const GrayCodeCaptureFolder::Pose& pose) {
  GrayCodePose out;
  out.name = pose.name;
  out.images.reserve(pose.files.size());
  for (const std::string& file : pose.files) {
    cv::Mat image = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (image.empty()) throw FileError(file, "", "cannot be read as an image");
    if (!out.images.empty() && image.size() != out.images.front().size())
      throw FileError(file, "",
                      "is " + sizeText(image.size()) + ", the sequence's first image is " +
                          sizeText(out.images.front().size()));
    out.images.push_back(std::move(image));
  }
  return out;
}

}  // namespace air
