#pragma once
// The one sampling convention of the CPU renderer, the same as OpenGL's GL_LINEAR with
// CLAMP_TO_EDGE so the two renderers agree: pixel centres at integer coordinates (texture
// coordinate s = (x + 0.5) / width), bilinear weights, coordinates clamped to the edge pixels.
#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

// Forced inline: these are the passes' inner loops, which GCC's heuristics keep out of line.
#if defined(__GNUC__)
#define AIR_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define AIR_ALWAYS_INLINE inline
#endif

namespace air::projection_detail {

/// floor() for the coordinates of an image (|v| < 2^31): without SSE4.1 std::floor is a call.
AIR_ALWAYS_INLINE int floorToInt(float v) {
  const int i = static_cast<int>(v);
  return v < static_cast<float>(i) ? i - 1 : i;
}

/// Bilinear sample of an 8-bit, 3-channel image at (x, y); out in 0..255 (float).
AIR_ALWAYS_INLINE void bilinear8u3(const cv::Mat& img, float x, float y, float out[3]) {
  const int w = img.cols, h = img.rows;
  // Far-off coordinates (extrapolated barycentrics) clamp like any other; keeps ints in range.
  x = x < -1.0f ? -1.0f : (x > static_cast<float>(w) ? static_cast<float>(w) : x);
  y = y < -1.0f ? -1.0f : (y > static_cast<float>(h) ? static_cast<float>(h) : y);
  int x0 = floorToInt(x), y0 = floorToInt(y);
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  int x1 = x0 + 1, y1 = y0 + 1;
  if (x0 < 0 || y0 < 0 || x1 >= w || y1 >= h) {  // clamp only at the border
    x0 = x0 < 0 ? 0 : (x0 >= w ? w - 1 : x0);
    x1 = x1 < 0 ? 0 : (x1 >= w ? w - 1 : x1);
    y0 = y0 < 0 ? 0 : (y0 >= h ? h - 1 : y0);
    y1 = y1 < 0 ? 0 : (y1 >= h ? h - 1 : y1);
  }
  const std::uint8_t* r0 = img.ptr<std::uint8_t>(y0);
  const std::uint8_t* r1 = img.ptr<std::uint8_t>(y1);
  const std::uint8_t* p00 = r0 + 3 * x0;
  const std::uint8_t* p10 = r0 + 3 * x1;
  const std::uint8_t* p01 = r1 + 3 * x0;
  const std::uint8_t* p11 = r1 + 3 * x1;
  const float w00 = (1.0f - ax) * (1.0f - ay), w10 = ax * (1.0f - ay);
  const float w01 = (1.0f - ax) * ay, w11 = ax * ay;
  for (int c = 0; c < 3; ++c) out[c] = w00 * p00[c] + w10 * p10[c] + w01 * p01[c] + w11 * p11[c];
}

/// One pixel's three channels in 16-bit lanes of a 64-bit word (B, G, R from bit 0, 16, 32).
AIR_ALWAYS_INLINE std::uint64_t lanes(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(p[0]) | (static_cast<std::uint64_t>(p[1]) << 16) |
         (static_cast<std::uint64_t>(p[2]) << 32);
}

/// Bilinear blend of four 3-channel pixels with weights in 1/256 (wx, wy in 0..256), rounded to
/// nearest, all channels at once in 64-bit words: a row blend fits 16-bit lanes (<= 255 * 256);
/// the column blend (<= 255 * 65536) gets 32-bit lanes, B and R in one word, G in another.
AIR_ALWAYS_INLINE void blend8u3(const std::uint8_t* p00, const std::uint8_t* p10,
                                const std::uint8_t* p01, const std::uint8_t* p11, std::uint32_t wx,
                                std::uint32_t wy, std::uint8_t out[3]) {
  constexpr std::uint64_t kEven = 0x0000FFFF0000FFFFull;  // lanes 0 and 2 (B, R) as 32-bit
  constexpr std::uint64_t kHalf = 0x0000800000008000ull;  // 0.5 in both 16.16 lanes
  const std::uint64_t vx = 256 - wx, vy = 256 - wy;
  const std::uint64_t top = lanes(p00) * vx + lanes(p10) * wx;
  const std::uint64_t bottom = lanes(p01) * vx + lanes(p11) * wx;
  const std::uint64_t br = (top & kEven) * vy + (bottom & kEven) * wy + kHalf;
  const std::uint64_t g = ((top >> 16) & 0xFFFF) * vy + ((bottom >> 16) & 0xFFFF) * wy + 0x8000;
  out[0] = static_cast<std::uint8_t>(br >> 16);
  out[1] = static_cast<std::uint8_t>(g >> 16);
  out[2] = static_cast<std::uint8_t>(br >> 48);
}

/// The same sample straight to 8 bits, with the weights in 1/256 steps as GPUs filter: integer
/// arithmetic, rounded to nearest; the position is quantised by at most 1/512 pixel.
AIR_ALWAYS_INLINE void bilinear8u3To8(const cv::Mat& img, float x, float y, std::uint8_t out[3]) {
  const int w = img.cols, h = img.rows;
  x = x < -1.0f ? -1.0f : (x > static_cast<float>(w) ? static_cast<float>(w) : x);
  y = y < -1.0f ? -1.0f : (y > static_cast<float>(h) ? static_cast<float>(h) : y);
  int x0 = floorToInt(x), y0 = floorToInt(y);
  // Non-negative here: +0.5 then truncation rounds half up, as GPUs do.
  // NOLINTNEXTLINE(bugprone-incorrect-roundings)
  const auto wx = static_cast<std::uint32_t>((x - static_cast<float>(x0)) * 256.0f + 0.5f);
  // Non-negative here: +0.5 then truncation rounds half up, as GPUs do.
  // NOLINTNEXTLINE(bugprone-incorrect-roundings)
  const auto wy = static_cast<std::uint32_t>((y - static_cast<float>(y0)) * 256.0f + 0.5f);
  int x1 = x0 + 1, y1 = y0 + 1;
  if (x0 < 0 || y0 < 0 || x1 >= w || y1 >= h) {
    x0 = x0 < 0 ? 0 : (x0 >= w ? w - 1 : x0);
    x1 = x1 < 0 ? 0 : (x1 >= w ? w - 1 : x1);
    y0 = y0 < 0 ? 0 : (y0 >= h ? h - 1 : y0);
    y1 = y1 < 0 ? 0 : (y1 >= h ? h - 1 : y1);
  }
  const std::uint8_t* r0 = img.ptr<std::uint8_t>(y0);
  const std::uint8_t* r1 = img.ptr<std::uint8_t>(y1);
  const std::uint8_t* p00 = r0 + 3 * x0;
  const std::uint8_t* p10 = r0 + 3 * x1;
  const std::uint8_t* p01 = r1 + 3 * x0;
  const std::uint8_t* p11 = r1 + 3 * x1;
  blend8u3(p00, p10, p01, p11, wx, wy, out);
}

/// The vectorisable half of TapBatch: a free function over restrict pointers (GCC keeps the same
/// loop scalar as a member function).
inline void prepareTaps(const float* __restrict px, const float* __restrict py, int n, int w, int h,
                        std::int32_t step, std::int32_t* __restrict q00,
                        std::int32_t* __restrict q10, std::int32_t* __restrict q01,
                        std::int32_t* __restrict q11, std::int32_t* __restrict qx,
                        std::int32_t* __restrict qy) {
  const float fw = static_cast<float>(w), fh = static_cast<float>(h);
  for (int i = 0; i < n; ++i) {
    // max(-1, NaN) is -1: positions of pixels that show nothing may be NaN or inf.
    const float xf = std::min(std::max(-1.0f, px[i]), fw);
    const float yf = std::min(std::max(-1.0f, py[i]), fh);
    int xi = static_cast<int>(xf), yi = static_cast<int>(yf);
    xi -= xf < static_cast<float>(xi) ? 1 : 0;  // floor
    yi -= yf < static_cast<float>(yi) ? 1 : 0;
    // Non-negative here: +0.5 then truncation rounds half up, as GPUs do.
    // NOLINTNEXTLINE(bugprone-incorrect-roundings)
    qx[i] = static_cast<std::int32_t>((xf - static_cast<float>(xi)) * 256.0f + 0.5f);
    // Non-negative here: +0.5 then truncation rounds half up, as GPUs do.
    // NOLINTNEXTLINE(bugprone-incorrect-roundings)
    qy[i] = static_cast<std::int32_t>((yf - static_cast<float>(yi)) * 256.0f + 0.5f);
    const std::int32_t x0 = 3 * std::min(std::max(xi, 0), w - 1);
    const std::int32_t x1 = 3 * std::min(std::max(xi + 1, 0), w - 1);
    const std::int32_t y0 = step * std::min(std::max(yi, 0), h - 1);
    const std::int32_t y1 = step * std::min(std::max(yi + 1, 0), h - 1);
    q00[i] = y0 + x0;
    q10[i] = y0 + x1;
    q01[i] = y1 + x0;
    q11[i] = y1 + x1;
  }
}

/// A row of samples taken in two loops: the positions' taps and weights first, over plain
/// arrays (the compiler vectorises it), then the gathers and blends. Same result as
/// bilinear8u3To8 for each sample.
struct TapBatch {
  enum State : std::uint32_t { kBackground = 0, kSample = 1, kKeep = 2 };
  std::vector<float> x, y;           // in: positions (ignored unless state == kSample)
  std::vector<std::uint32_t> state;  // in: what to write (32-bit: vectorises with floats)
  std::vector<std::int32_t> o00, o10, o01, o11;  // byte offsets of the four taps
  std::vector<std::int32_t> wx, wy;  // 0..256 (signed: float to int vectorises, to unsigned not)

  void resize(int n) {
    const auto m = static_cast<std::size_t>(n);
    if (x.size() >= m) return;
    for (auto* v : {&x, &y}) v->resize(m);
    state.resize(m);
    for (auto* v : {&o00, &o10, &o01, &o11}) v->resize(m);
    for (auto* v : {&wx, &wy}) v->resize(m);
  }

  /// Taps of samples [0, n) in `img`, clamped at its edges as bilinear8u3To8 does.
  void prepare(const cv::Mat& img, int n) {
    prepareTaps(x.data(), y.data(), n, img.cols, img.rows, static_cast<std::int32_t>(img.step[0]),
                o00.data(), o10.data(), o01.data(), o11.data(), wx.data(), wy.data());
  }

  /// out[3 i ...] = the sample, `bg`, or left as it is, by state[i].
  void blend(const cv::Mat& img, int n, const std::uint8_t bg[3], std::uint8_t* out) const {
    const std::uint8_t* data = img.data;
    for (int i = 0; i < n; ++i, out += 3) {
      if (state[i] == kSample) {
        blend8u3(data + o00[i], data + o10[i], data + o01[i], data + o11[i],
                 static_cast<std::uint32_t>(wx[i]), static_cast<std::uint32_t>(wy[i]), out);
      } else if (state[i] == kBackground) {
        out[0] = bg[0];
        out[1] = bg[1];
        out[2] = bg[2];
      }
    }
  }
};

/// Float in 0..255 to 8 bits, rounding to nearest as GL's unorm conversion does.
AIR_ALWAYS_INLINE std::uint8_t toByte(float v) {
  // Non-negative here: +0.5 then truncation rounds half up, as GPUs do.
  // NOLINTNEXTLINE(bugprone-incorrect-roundings)
  return v <= 0.0f ? 0 : (v >= 255.0f ? 255 : static_cast<std::uint8_t>(v + 0.5f));
}

}  // namespace air::projection_detail
