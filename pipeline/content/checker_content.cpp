#include "content/checker_content.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/errors.hpp"

namespace air {

namespace {

bool inUnitRange(const Eigen::Vector3f& c) {
  return c.allFinite() && c.minCoeff() >= 0.0F && c.maxCoeff() <= 1.0F;
}

/// Appends the rectangle [s0, s1] x [t0, t1] of screen coordinates as two triangles of one
/// colour, counter-clockwise seen from the screen's front (normal = right x up).
void addRect(const VirtualScreen& screen, double s0, double t0, double s1, double t1,
             const Eigen::Vector3f& color, ContentMesh& mesh) {
  if (s1 <= s0 || t1 <= t0) return;  // a margin band of zero width
  const auto base = static_cast<int>(mesh.positions.size());
  // Lower left, lower right, upper right, upper left (t grows downwards).
  const double corners[4][2] = {{s0, t1}, {s1, t1}, {s1, t0}, {s0, t0}};
  for (const auto& c : corners) {
    mesh.positions.emplace_back(screen.at(c[0], c[1]).cast<float>());
    mesh.colors.push_back(color);
  }
  mesh.triangles.emplace_back(base, base + 1, base + 2);
  mesh.triangles.emplace_back(base, base + 2, base + 3);
}

}  // namespace

std::string CheckerOptions::invalidReason() const {
  if (inner_cols < 2) return "inner_cols: must be at least 2";
  if (inner_rows < 2) return "inner_rows: must be at least 2";
  if (!(margin_squares >= 0.0) || !std::isfinite(margin_squares))
    return "margin_squares: must be finite and not negative";
  if (!(square_m >= 0.0) || !std::isfinite(square_m))
    return "square_m: must be finite and not negative (0 = fit the screen)";
  if (!inUnitRange(dark)) return "dark: must be linear RGB in [0, 1]";
  if (!inUnitRange(light)) return "light: must be linear RGB in [0, 1]";
  if (!inUnitRange(margin)) return "margin: must be linear RGB in [0, 1]";
  return {};
}

CheckerContent makeCheckerContent(const VirtualScreen& screen, const CheckerOptions& options) {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("checkerboard options: " + why);
  const double width = screen.width(), height = screen.height();
  if (!(width > 1e-6) || !(height > 1e-6) || !std::isfinite(width) || !std::isfinite(height))
    throw InvalidInput("checkerboard: the virtual screen is degenerate (width or height ~0)");
  // Kooima's screen is a rectangle; skewed corners would shear the squares.
  const double skew = std::abs((screen.lower_right - screen.lower_left)
                                   .normalized()
                                   .dot((screen.upper_left - screen.lower_left).normalized()));
  if (skew > 1e-3) throw InvalidInput("checkerboard: the virtual screen's corners are not square");

  const int cols = options.inner_cols + 1, rows = options.inner_rows + 1;  // squares
  const double m = options.margin_squares;
  double square = std::min(width / (cols + 2.0 * m), height / (rows + 2.0 * m));
  if (options.square_m > 0.0) {
    // Relative slack: a board that fits exactly must not fail on rounding.
    if (options.square_m > square * (1.0 + 1e-9))
      throw InvalidInput("checkerboard: square_m " + std::to_string(options.square_m) +
                         " m does not fit the " + std::to_string(width) + " x " +
                         std::to_string(height) + " m screen with its margin");
    square = options.square_m;
  }
  // The board in screen coordinates: su, tu are one square's size in s and t.
  const double su = square / width, tu = square / height;
  const double s0 = 0.5 * (1.0 - cols * su), t0 = 0.5 * (1.0 - rows * tu);
  const double s1 = 1.0 - s0, t1 = 1.0 - t0;

  CheckerContent out;
  out.square_m = square;
  out.scene.name =
      "checker " + std::to_string(options.inner_cols) + "x" + std::to_string(options.inner_rows);
  ContentMesh mesh;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      addRect(screen, s0 + c * su, t0 + r * tu, s0 + (c + 1) * su, t0 + (r + 1) * tu,
              (r + c) % 2 == 0 ? options.dark : options.light, mesh);
  // The border as four bands that do not overlap the squares (no coplanar z-fighting).
  addRect(screen, 0.0, 0.0, 1.0, t0, options.margin, mesh);
  addRect(screen, 0.0, t1, 1.0, 1.0, options.margin, mesh);
  addRect(screen, 0.0, t0, s0, t1, options.margin, mesh);
  addRect(screen, s1, t0, 1.0, t1, options.margin, mesh);
  out.scene.meshes.push_back(std::move(mesh));

  out.inner_corners.reserve(static_cast<std::size_t>(options.inner_cols) *
                            static_cast<std::size_t>(options.inner_rows));
  for (int r = 1; r < rows; ++r)
    for (int c = 1; c < cols; ++c) {
      const Eigen::Vector2d st(s0 + c * su, t0 + r * tu);
      out.inner_corners_screen.push_back(st);
      out.inner_corners.push_back(screen.at(st.x(), st.y()));
    }
  return out;
}

}  // namespace air
