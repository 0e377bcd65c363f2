// Makes the demo panorama, demo_panorama.jpg: an equirectangular 360 x 180 degree view of an
// invented place (sky gradient, sun, clouds, distant hills, two groups of buildings, a paved
// ground with a 1 m grid, direction labels on the horizon). Procedural and deterministic:
// OpenCV only, no AIR code, no input files. The mapping is AIR's (pipeline/content/
// panorama_content.hpp): image centre = straight ahead (longitude 0), right edge = +180 deg,
// top row = straight up.
//
//   make_demo_panorama OUT.jpg|OUT.png [--width W] [--quality Q]
//
// The tests build it as air_make_demo_panorama and check that the shipped JPEG is its output.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) {
  return d * kPi / 180.0;
}

// ------------------------------------------------------------------ noise (seamless: 3D)

double hash3(int x, int y, int z) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 374761393U +
                    static_cast<std::uint32_t>(y) * 668265263U +
                    static_cast<std::uint32_t>(z) * 2147483647U;
  h = (h ^ (h >> 13U)) * 1274126177U;
  h ^= h >> 16U;
  return (h & 0xFFFFFFU) / static_cast<double>(0x1000000);
}

double smooth(double t) {
  return t * t * (3.0 - 2.0 * t);
}

double valueNoise(double x, double y, double z) {
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y)),
            iz = static_cast<int>(std::floor(z));
  const double fx = smooth(x - ix), fy = smooth(y - iy), fz = smooth(z - iz);
  double v = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz);
    v += w * hash3(ix + dx, iy + dy, iz + dz);
  }
  return v;
}

double fbm(double x, double y, double z, int octaves) {
  double sum = 0.0, amp = 0.5, norm = 0.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * valueNoise(x, y, z);
    norm += amp;
    x *= 2.03;
    y *= 2.03;
    z *= 2.03;
    amp *= 0.5;
  }
  return sum / norm;
}

// ------------------------------------------------------------------ the place

struct Rgb {
  double r, g, b;
};
Rgb mix(const Rgb& a, const Rgb& b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

const Rgb kZenith{0.16, 0.36, 0.72};
const Rgb kHorizon{0.78, 0.85, 0.92};
const Rgb kHaze{0.72, 0.78, 0.84};

struct Building {
  double lon0, lon1, top;  // radians
  int seed;
};

std::vector<Building> makeBuildings() {
  std::vector<Building> out;
  // Two districts, ahead-left and behind-right, so the view's rotation is easy to see.
  const double ranges[2][2] = {{deg(-75), deg(-20)}, {deg(105), deg(150)}};
  int seed = 1;
  for (const auto& r : ranges) {
    double lon = r[0];
    while (lon < r[1]) {
      const double w = deg(2.0 + 4.0 * hash3(seed, 1, 7));
      const double top = deg(3.0 + 11.0 * hash3(seed, 2, 7));
      out.push_back({lon, std::min(lon + w, r[1]), top, seed});
      lon += w + deg(0.3 * hash3(seed, 3, 7));
      ++seed;
    }
  }
  return out;
}

/// Height of the distant hills above the horizon at longitude `lon` (radians).
double hillTop(double lon) {
  const double n = fbm(2.0 * std::cos(lon) + 10.0, 2.0 * std::sin(lon) + 10.0, 3.0, 5);
  return deg(1.0 + 7.0 * std::pow(n, 1.6));
}

Rgb sky(double lon, double lat, double x, double y, double z) {
  Rgb c = mix(kHorizon, kZenith, std::pow(std::max(lat, 0.0) / (0.5 * kPi), 0.55));
  // Sun at lon +35 deg, lat +32 deg: a disc of 0.6 deg and a glow.
  const double sl = deg(35), sb = deg(32);
  const double sx = std::cos(sb) * std::sin(sl), sy = std::sin(sb),
               sz = std::cos(sb) * std::cos(sl);
  const double a = std::acos(std::clamp(x * sx + y * sy + z * sz, -1.0, 1.0));
  c = mix(c, Rgb{1.0, 0.95, 0.8}, 0.55 * std::exp(-a / deg(6)));
  if (a < deg(0.6)) c = Rgb{1.0, 0.98, 0.92};
  // Clouds: thresholded noise on the direction, thinning towards the zenith.
  const double n = fbm(3.0 * x + 5.0, 6.0 * y + 1.0, 3.0 * z + 9.0, 5);
  const double cover =
      std::clamp((n - 0.55) * 4.0, 0.0, 1.0) * (1.0 - std::pow(lat / (0.5 * kPi), 2.0));
  (void)lon;
  return mix(c, Rgb{0.96, 0.96, 0.97}, cover * 0.85);
}

Rgb ground(double lon, double lat) {
  const double eye_height = 1.6;  // metres above the ground
  const double d = eye_height / std::tan(-lat);
  // The viewer stands in the middle of a grid tile, not on a line.
  const double gx = d * std::sin(lon) + 0.5, gz = d * std::cos(lon) + 0.5;
  const double n = fbm(gx * 0.7, gz * 0.7, 0.5, 3);
  Rgb c = mix(Rgb{0.42, 0.40, 0.36}, Rgb{0.55, 0.52, 0.46}, n);
  // A 1 m grid, fading out with distance before it aliases.
  const double fx = std::abs(gx - std::round(gx)), fz = std::abs(gz - std::round(gz));
  const double line = std::min(fx, fz) < 0.02 ? 1.0 : 0.0;
  c = mix(c, Rgb{0.92, 0.92, 0.88}, line * std::clamp(1.0 - d / 25.0, 0.0, 1.0));
  // A red ring 3 m around the viewer marks the ground's scale.
  if (std::abs(d - 3.0) < 0.04) c = Rgb{0.75, 0.12, 0.1};
  return mix(c, kHaze, 1.0 - std::exp(-d / 80.0));
}

Rgb scene(double lon, double lat, double hill, const std::vector<Building>& buildings) {
  const double x = std::cos(lat) * std::sin(lon), y = std::sin(lat),
               z = std::cos(lat) * std::cos(lon);
  if (lat < 0.0) return ground(lon, lat);
  for (const Building& b : buildings) {
    if (lon < b.lon0 || lon >= b.lon1 || lat >= b.top) continue;
    Rgb c = mix(Rgb{0.30, 0.32, 0.38}, Rgb{0.45, 0.44, 0.47}, hash3(b.seed, 5, 5));
    // Windows: a grid on the facade, some lit.
    const double u = (lon - b.lon0) / deg(0.7), v = lat / deg(0.9);
    const double wu = u - std::floor(u), wv = v - std::floor(v);
    if (wu > 0.3 && wu < 0.75 && wv > 0.3 && wv < 0.75 && lat > deg(0.5)) {
      const bool lit = hash3(static_cast<int>(u), static_cast<int>(v), b.seed) > 0.6;
      c = lit ? Rgb{0.95, 0.85, 0.55} : Rgb{0.18, 0.22, 0.3};
    }
    return mix(c, kHaze, 0.35);
  }
  if (lat < hill) {
    const double shade = fbm(lon * 40.0, lat * 40.0, 1.0, 3);
    return mix(mix(Rgb{0.28, 0.42, 0.30}, Rgb{0.40, 0.52, 0.36}, shade), kHaze, 0.45);
  }
  return sky(lon, lat, x, y, z);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT.jpg|OUT.png [--width W] [--quality Q]\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1];
  int width = 2048, quality = 90;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--width") {
      width = std::atoi(argv[i + 1]);
    } else if (key == "--quality") {
      quality = std::atoi(argv[i + 1]);
    } else {
      std::fprintf(stderr, "unknown option %s\n", key.c_str());
      return 2;
    }
  }
  if (width < 64 || width % 2 != 0) {
    std::fprintf(stderr, "--width must be even and at least 64\n");
    return 2;
  }
  const int height = width / 2, ss = 2;  // 2 x 2 supersampling
  const std::vector<Building> buildings = makeBuildings();
  cv::Mat big(height * ss, width * ss, CV_8UC3);
  std::vector<double> hills(static_cast<std::size_t>(big.cols));  // per column: lon only
  for (int c = 0; c < big.cols; ++c)
    hills[static_cast<std::size_t>(c)] = hillTop((c + 0.5) / big.cols * 2.0 * kPi - kPi);
  cv::parallel_for_(cv::Range(0, big.rows), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const double lat = 0.5 * kPi - (r + 0.5) / big.rows * kPi;
      auto* px = big.ptr<cv::Vec3b>(r);
      for (int c = 0; c < big.cols; ++c) {
        const double lon = (c + 0.5) / big.cols * 2.0 * kPi - kPi;
        const Rgb v = scene(lon, lat, hills[static_cast<std::size_t>(c)], buildings);
        // The colours above are display (sRGB) values.
        px[c] =
            cv::Vec3b(cv::saturate_cast<uchar>(255.0 * v.b), cv::saturate_cast<uchar>(255.0 * v.g),
                      cv::saturate_cast<uchar>(255.0 * v.r));
      }
    }
  });
  // Direction labels just below the horizon; the one behind is split across the seam.
  const double scale = big.cols / 4096.0 * 1.6;
  const struct {
    double lon_deg;
    const char* text;
  } labels[] = {{0, "0 FRONT"}, {90, "+90 RIGHT"}, {180, "180 BACK"}, {-90, "-90 LEFT"}};
  for (const auto& l : labels) {
    int base = 0;
    const cv::Size size = cv::getTextSize(l.text, cv::FONT_HERSHEY_DUPLEX, scale, 2, &base);
    const int y = big.rows / 2 + static_cast<int>(big.rows * 4.0 / 180.0) + size.height;
    const int cx = static_cast<int>((l.lon_deg + 180.0) / 360.0 * big.cols);
    for (const int shift : {0, big.cols, -big.cols}) {
      const cv::Point at(cx + shift - size.width / 2, y);
      cv::putText(big, l.text, at, cv::FONT_HERSHEY_DUPLEX, scale, cv::Scalar(40, 40, 40),
                  std::max(2, static_cast<int>(6 * scale)), cv::LINE_AA);
      cv::putText(big, l.text, at, cv::FONT_HERSHEY_DUPLEX, scale, cv::Scalar(255, 255, 255),
                  std::max(1, static_cast<int>(2 * scale)), cv::LINE_AA);
    }
  }
  cv::Mat img;
  cv::resize(big, img, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  std::vector<int> params;
  if (out.size() > 4 &&
      (out.substr(out.size() - 4) == ".jpg" || out.substr(out.size() - 5) == ".jpeg"))
    params = {cv::IMWRITE_JPEG_QUALITY, quality, cv::IMWRITE_JPEG_OPTIMIZE, 1};
  if (!cv::imwrite(out, img, params)) {
    std::fprintf(stderr, "cannot write %s\n", out.c_str());
    return 1;
  }
  return 0;
}
