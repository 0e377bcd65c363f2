// SCRATCH (to be removed): detector bias on saved images against the truth dump.
#include <cstdio>
#include <fstream>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include "calibration/chessboard.hpp"
int main(int argc, char** argv) {
  const std::string dump = argv[1], dir = argv[2];
  const int cols = argc > 3 ? std::atoi(argv[3]) : 9, rows = argc > 4 ? std::atoi(argv[4]) : 6;
  std::ifstream in(dump);
  std::vector<std::vector<cv::Point2f>> truth;
  std::string line;
  int last = -1;
  std::map<std::string, int> seen;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    double k, p, t, j, dx, dy, tx, ty;
    s >> k >> p >> t >> j >> dx >> dy >> tx >> ty;
    if (j == 0) truth.emplace_back();
    truth.back().emplace_back(float(tx), float(ty));
  }
  air::BoardSpec spec; spec.cols = cols; spec.rows = rows;
  for (int w : {0, 3, 5, 7, 9}) {
    double ss = 0; size_t n = 0; double scale_sum = 0;
    for (size_t v = 0; v < truth.size(); ++v) {
      cv::Mat img = cv::imread(dir + "/" + std::to_string(v) + ".png", cv::IMREAD_GRAYSCALE);
      air::BoardDetection d = air::detectBoard(img, spec);
      if (!d.found) { std::printf("view %zu not found\n", v); continue; }
      std::vector<cv::Point2f> c = d.corners;
      if (w > 0) cv::cornerSubPix(img, c, cv::Size(w, w), cv::Size(-1, -1), cv::TermCriteria(3, 100, 1e-4));
      cv::Point2f m(0,0); for (auto& p : truth[v]) m += p; m *= 1.0f / float(truth[v].size());
      double num = 0, den = 0;
      for (size_t i = 0; i < c.size(); ++i) {
        cv::Point2f e = c[i] - truth[v][i];
        ss += e.dot(e); ++n;
        cv::Point2f r = truth[v][i] - m;
        num += e.dot(r); den += r.dot(r);
      }
      scale_sum += num / den;
      if (v % 6 == 0) std::printf("  w %d view %zu scale %+.2e\n", w, v, num / den);
    }
    std::printf("window %d: rms %.4f px, mean scale %+.2e\n", w, std::sqrt(ss / n), scale_sum / truth.size());
  }
}
