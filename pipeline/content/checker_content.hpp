#pragma once
// The paper's evaluation pattern (§4): a checkerboard on the virtual screen, seen from the eye.
// Every square (and the white border) is its own flat-coloured quad, not a texture: the edges
// and inner corners are mesh vertices, so they stay exact at any render resolution, and the
// corners the evaluation compares with are known exactly in world.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "content/content_scene.hpp"
#include "geometry/virtual_screen.hpp"

namespace air {

struct CheckerOptions {
  /// Inner corners along the screen's width and height: 9 x 6 is a board of 10 x 7 squares
  /// (one even and one odd count, so the board has no 180-degree symmetry).
  int inner_cols = 9;
  int inner_rows = 6;
  /// Light border around the squares, in squares, at least this wide on every side (chessboard
  /// detectors need one); the side where the screen's aspect leaves room gets more.
  double margin_squares = 1.0;
  /// Square size in metres; 0 = the largest that fits the screen with the margin.
  double square_m = 0.0;
  /// Linear RGB in [0, 1]. The square at the upper left (as the eye sees it) is dark.
  Eigen::Vector3f dark = Eigen::Vector3f(0.0F, 0.0F, 0.0F);
  Eigen::Vector3f light = Eigen::Vector3f(1.0F, 1.0F, 1.0F);
  Eigen::Vector3f margin = Eigen::Vector3f(1.0F, 1.0F, 1.0F);

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

struct CheckerContent {
  /// One coloured, unlit mesh on the screen's plane, front faces towards the eye side (the
  /// screen's normal()); background black.
  ContentScene scene;
  /// Inner corners in world, row-major: index r * inner_cols + c, row 0 at the screen's top,
  /// column 0 at its left, as the eye sees the screen.
  std::vector<Eigen::Vector3d> inner_corners;
  /// The same corners in screen coordinates (s, t) in [0, 1]^2 (VirtualScreen::at).
  std::vector<Eigen::Vector2d> inner_corners_screen;
  double square_m = 0.0;  ///< the square size used, metres
};

/// Lays the board on `screen`, centred. Throws InvalidInput for invalid options, a degenerate
/// or non-rectangular screen, or a fixed square_m that does not fit with its margin.
CheckerContent makeCheckerContent(const VirtualScreen& screen, const CheckerOptions& options = {});

}  // namespace air
