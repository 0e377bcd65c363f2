#include "calibration/graycode_capture.hpp"

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <thread>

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

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

bool isDigit(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) != 0;
}

/// A numbered name: everything before the stem's trailing digits, the digits, the extension.
struct Numbered {
  std::string prefix;
  std::string digits;
  std::string ext;
  long number = -1;
};

std::optional<Numbered> parseNumbered(const fs::path& p) {
  const std::string stem = p.stem().string();
  std::size_t i = stem.size();
  while (i > 0 && isDigit(stem[i - 1])) --i;
  if (i == stem.size() || stem.size() - i > 9) return std::nullopt;  // no number, or absurd
  Numbered n;
  n.prefix = stem.substr(0, i);
  n.digits = stem.substr(i);
  n.ext = p.extension().string();
  n.number = std::stol(n.digits);
  return n;
}

/// "graycode_00.png": the name `number` has in the folder's style (prefix, padding, extension).
std::string nameFor(const GrayCodeCaptureFolder::Naming& naming, long number) {
  std::string n = std::to_string(number);
  if (n.size() < naming.digits) n.insert(0, naming.digits - n.size(), '0');
  return naming.prefix + n + naming.ext;
}

/// Natural order: "pose_2" before "pose_10" (runs of digits compared by value).
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (isDigit(a[i]) && isDigit(b[j])) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && a[i2] == '0') ++i2;
      while (j2 < b.size() && b[j2] == '0') ++j2;
      std::size_t ie = i2, je = j2;
      while (ie < a.size() && isDigit(a[ie])) ++ie;
      while (je < b.size() && isDigit(b[je])) ++je;
      if (ie - i2 != je - j2) return ie - i2 < je - j2;
      const int c = a.compare(i2, ie - i2, b, j2, je - j2);
      if (c != 0) return c < 0;
      if (ie - i != je - j) return ie - i < je - j;  // fewer leading zeros first
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

GrayCodeCaptureFolder::Pose scanPose(const fs::path& folder, const GrayCodeLayout& layout) {
  GrayCodeCaptureFolder::Pose pose;
  pose.name = folder.filename().string();
  pose.folder = folder.string();
  std::vector<fs::path> entries;
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (e.is_regular_file()) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
  std::map<long, fs::path> by_number;
  std::optional<Numbered> first;
  for (const fs::path& p : entries) {
    if (!isImageExtension(p.extension().string())) continue;  // notes, thumbnails' sidecars
    const std::string stem = p.stem().string();
    if (stem.empty() || stem[0] == '.') continue;
    const std::optional<Numbered> n = parseNumbered(p);
    if (!n)
      throw FileError(p.string(), "",
                      "is not named by its projection index: a capture image's name ends in "
                      "its number (000.png, graycode_00.png, img_0001.jpg, ...)");
    if (!first) {
      first = n;
    } else if (n->prefix != first->prefix || n->ext != first->ext) {
      throw FileError(p.string(), "",
                      "is named '" + n->prefix + "N" + n->ext +
                          "', the pose folder's first image " +
                          by_number.begin()->second.filename().string() + " '" + first->prefix +
                          "N" + first->ext + "': one naming per pose folder");
    }
    auto [it, inserted] = by_number.emplace(n->number, p);
    if (!inserted)
      throw FileError(p.string(), "",
                      "has the same projection index as " + it->second.filename().string());
  }
  const int expected = layout.total_images;
  const std::string why_count =
      std::to_string(expected) + " expected for a " + sizeText(layout.projector) + " projector (" +
      std::to_string(layout.pattern_images) + " Gray-code patterns, then white, then black)";
  if (!first)
    throw FileError(pose.folder, "",
                    "holds no images: " + why_count + " (.png .jpg .jpeg .bmp .tif .tiff .pgm " +
                        ".ppm, named by their number)");
  GrayCodeCaptureFolder::Naming& naming = pose.naming;
  naming.prefix = first->prefix;
  naming.ext = first->ext;
  naming.digits = first->digits.size();
  naming.first = by_number.begin()->first;
  if (naming.first > 1)
    throw FileError(by_number.begin()->second.string(), "",
                    "starts the sequence at " + std::to_string(naming.first) +
                        ": the first projection is numbered 0 or 1");
  // Name the first missing file; else the first one beyond the sequence.
  for (int i = 0; i < expected; ++i)
    if (!by_number.count(naming.first + i))
      throw FileError((folder / nameFor(naming, naming.first + i)).string(), "",
                      "is missing: pose folder " + pose.name + " holds " +
                          std::to_string(by_number.size()) + " images, " + why_count);
  for (const auto& [number, p] : by_number)
    if (number >= naming.first + expected)
      throw FileError(p.string(), "",
                      "is beyond the sequence: pose folder " + pose.name + " holds " +
                          std::to_string(by_number.size()) + " images, " + why_count);
  for (const auto& kv : by_number) pose.files.push_back(kv.second.string());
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
  std::sort(folders.begin(), folders.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
  if (folders.empty())
    throw FileError(dir, "",
                    "holds no pose folders (one sub-folder of images per board pose expected)");
  for (const fs::path& f : folders) capture.poses.push_back(scanPose(f, layout));
  return capture;
}

std::string describeGrayCodeCapture(const GrayCodeCaptureFolder& capture) {
  if (capture.poses.empty()) return "no pose folders";
  const auto range = [](const GrayCodeCaptureFolder::Pose& p) {
    const long last = p.naming.first + static_cast<long>(p.files.size()) - 1;
    return nameFor(p.naming, p.naming.first) + " ... " + nameFor(p.naming, last);
  };
  const GrayCodeCaptureFolder::Pose& front = capture.poses.front();
  const std::size_t n = capture.poses.size();
  std::string text = std::to_string(n) + (n == 1 ? " pose folder (" : " pose folders (") +
                     front.name + (n > 1 ? " ... " + capture.poses.back().name : "") + "), " +
                     std::to_string(front.files.size()) + " images each named " + range(front) +
                     ", in number order";
  std::string others;
  for (const GrayCodeCaptureFolder::Pose& p : capture.poses)
    if (range(p) != range(front)) others += (others.empty() ? "" : ", ") + p.name + ": " + range(p);
  if (!others.empty()) text += " (" + others + ")";
  return text;
}

namespace {

constexpr std::uintmax_t kMaxImageFileBytes = 256u << 20;

}  // namespace

cv::Mat readGreyImage(const std::string& file) {
  std::error_code ec;
  const std::uintmax_t bytes = fs::file_size(file, ec);
  if (ec) throw FileError(file, "", "cannot be read: " + ec.message());
  if (bytes > kMaxImageFileBytes)
    throw FileError(file, "",
                    "is " + std::to_string(bytes >> 20) + " MiB, more than an image of a capture " +
                        "can be (" + std::to_string(kMaxImageFileBytes >> 20) + " MiB)");
  cv::Mat image = cv::imread(file, cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw FileError(file, "", "cannot be read as an image");
  return image;
}

namespace {

void checkSameSize(const std::string& file, cv::Size size, cv::Size first) {
  if (size != first)
    throw FileError(file, "",
                    "is " + sizeText(size) + ", the sequence's first image is " + sizeText(first));
}

}  // namespace

GrayCodePose loadGrayCodePose(const GrayCodeCaptureFolder::Pose& pose) {
  GrayCodePose out;
  out.name = pose.name;
  out.images.reserve(pose.files.size());
  for (const std::string& file : pose.files) {
    cv::Mat image = readGreyImage(file);
    if (!out.images.empty()) checkSameSize(file, image.size(), out.images.front().size());
    out.images.push_back(std::move(image));
  }
  return out;
}

void forEachGrayCodeImage(
    const GrayCodeCaptureFolder& capture, unsigned threads, int ahead,
    const std::function<bool(std::size_t pose, int index, const cv::Mat& image)>& use) {
  const GrayCodeLayout layout = GrayCodeLayout::of(capture.projector);
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  ahead = std::max(ahead, 1);
  struct Task {
    std::size_t pose;
    int index;
    cv::Mat image;
    std::exception_ptr error;
    bool done = false;
  };
  // Each pose's white and black first (its board and windows), then its patterns in order.
  std::vector<Task> tasks;
  for (std::size_t k = 0; k < capture.poses.size(); ++k) {
    const int n = static_cast<int>(capture.poses[k].files.size());
    for (const int i : {layout.white_index, layout.black_index})
      if (i < n) tasks.push_back({k, i, {}, {}, false});
    for (int i = 0; i < n; ++i)
      if (i != layout.white_index && i != layout.black_index)
        tasks.push_back({k, i, {}, {}, false});
  }
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t next = 0;      // the next task a reader takes
  std::size_t consumed = 0;  // tasks handed to `use` (or skipped)
  std::vector<char> skip(capture.poses.size(), 0);
  bool stop = false;
  const auto limit = static_cast<std::size_t>(ahead);
  const auto work = [&] {
    for (;;) {
      std::size_t t = 0;
      {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait(lock, [&] { return stop || next >= tasks.size() || next < consumed + limit; });
        if (stop || next >= tasks.size()) return;
        t = next++;
        if (skip[tasks[t].pose]) {
          tasks[t].done = true;
          changed.notify_all();
          continue;
        }
      }
      cv::Mat image;
      std::exception_ptr error;
      try {
        image = readGreyImage(
            capture.poses[tasks[t].pose].files[static_cast<std::size_t>(tasks[t].index)]);
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        tasks[t].image = std::move(image);
        tasks[t].error = error;
        tasks[t].done = true;
      }
      changed.notify_all();
    }
  };
  std::vector<std::thread> workers;
  const auto join = [&] {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stop = true;
    }
    changed.notify_all();
    for (std::thread& w : workers) w.join();
    workers.clear();
  };
  const unsigned count = static_cast<unsigned>(std::min<std::size_t>(threads, tasks.size()));
  for (unsigned i = 0; i < count; ++i) workers.emplace_back(work);
  try {
    cv::Size first;  // the size of the pose's first image read (its white image)
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      Task& task = tasks[t];
      cv::Mat image;
      std::exception_ptr error;
      {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait(lock, [&] { return task.done; });
        image = std::move(task.image);
        error = task.error;
      }
      const bool skipped = skip[task.pose] != 0;
      if (!skipped) {
        if (error) std::rethrow_exception(error);
        const GrayCodeCaptureFolder::Pose& pose = capture.poses[task.pose];
        const std::string& file = pose.files[static_cast<std::size_t>(task.index)];
        if (t == 0 || tasks[t - 1].pose != task.pose) first = image.size();
        checkSameSize(file, image.size(), first);
        if (!use(task.pose, task.index, image)) {
          std::lock_guard<std::mutex> lock(mutex);
          skip[task.pose] = 1;
        }
      }
      image.release();  // unless `use` kept it
      std::lock_guard<std::mutex> lock(mutex);
      ++consumed;
      changed.notify_all();
    }
  } catch (...) {
    join();
    throw;
  }
  join();
}

void forEachGrayCodePose(const GrayCodeCaptureFolder& capture, unsigned threads,
                         const std::function<void(GrayCodePose&&)>& use) {
  GrayCodePose pose;
  std::size_t filled = 0;
  const auto most = std::max_element(
      capture.poses.begin(), capture.poses.end(),
      [](const auto& a, const auto& b) { return a.files.size() < b.files.size(); });
  const int ahead = most == capture.poses.end() ? 1 : static_cast<int>(most->files.size()) + 4;
  forEachGrayCodeImage(capture, threads, ahead,
                       [&](std::size_t k, int index, const cv::Mat& image) {
                         const GrayCodeCaptureFolder::Pose& p = capture.poses[k];
                         if (filled == 0) {
                           pose.name = p.name;
                           pose.images.assign(p.files.size(), cv::Mat());
                         }
                         pose.images[static_cast<std::size_t>(index)] = image;
                         if (++filled == p.files.size()) {
                           filled = 0;
                           use(std::move(pose));
                           pose = {};
                         }
                         return true;
                       });
}

}  // namespace air
