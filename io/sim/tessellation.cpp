#include "sim/tessellation.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/pose.hpp"  // kPi

namespace air::sim {

namespace {

using Index = std::uint32_t;

Index addVertex(TriangleMesh& m, const Eigen::Vector3d& p, const Eigen::Vector2d& uv) {
  m.vertices.push_back(p.cast<float>());
  m.uvs.push_back(uv.cast<float>());
  return static_cast<Index>(m.vertices.size() - 1);
}

void addQuad(TriangleMesh& m, Index a, Index b, Index c, Index d) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
}

/// A rectangle spanned from `corner` by `du` (along u) and `dv` (along v), uv from (0, 0).
void addRectangle(TriangleMesh& m, const Eigen::Vector3d& corner, const Eigen::Vector3d& du,
                  const Eigen::Vector3d& dv, const Eigen::Vector2d& uv0 = {0, 0}) {
  const double lu = du.norm();
  const double lv = dv.norm();
  const Index a = addVertex(m, corner, uv0);
  const Index b = addVertex(m, corner + du, uv0 + Eigen::Vector2d(lu, 0));
  const Index c = addVertex(m, corner + du + dv, uv0 + Eigen::Vector2d(lu, lv));
  const Index d = addVertex(m, corner + dv, uv0 + Eigen::Vector2d(0, lv));
  addQuad(m, a, b, c, d);
}

/// Box between `lo` and `hi`, optionally without its z = lo.z face (a board's printed face).
void addBox(TriangleMesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
            bool skip_front) {
  const Eigen::Vector3d s = hi - lo;
  const Eigen::Vector3d ex(s.x(), 0, 0), ey(0, s.y(), 0), ez(0, 0, s.z());
  if (!skip_front) addRectangle(m, lo, ex, ey);  // z = lo (front, -z)
  addRectangle(m, lo + ez, ex, ey);              // z = hi (back)
  addRectangle(m, lo, ez, ey);                   // x = lo
  addRectangle(m, lo + ex, ez, ey);              // x = hi
  addRectangle(m, lo, ex, ez);                   // y = lo
  addRectangle(m, lo + ey, ex, ez);              // y = hi
}

}  // namespace

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<Index>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

void TriangleMesh::transform(const Eigen::Isometry3d& a_from_b) {
  const Eigen::Isometry3f t = a_from_b.cast<float>();
  for (auto& v : vertices) v = t * v;
}

int circleSegments(double r, double tolerance) {
  // Sagitta of a chord spanning 2 pi / n: r (1 - cos(pi / n)) <= tolerance.
  if (tolerance >= r) return 8;
  const double half_angle = std::acos(1.0 - tolerance / r);
  return std::clamp(static_cast<int>(std::ceil(kPi / half_angle)), 8, 4096);
}

TriangleMesh tessellatePlane(double width, double height) {
  TriangleMesh m;
  addRectangle(m, Eigen::Vector3d(-0.5 * width, -0.5 * height, 0), Eigen::Vector3d(width, 0, 0),
               Eigen::Vector3d(0, height, 0));
  return m;
}

TriangleMesh tessellateBox(const Eigen::Vector3d& size) {
  TriangleMesh m;
  addBox(m, -0.5 * size, 0.5 * size, false);
  return m;
}

TriangleMesh tessellateCylinder(double radius, double height, double tolerance) {
  TriangleMesh m;
  const int n = circleSegments(radius, tolerance);
  const double y0 = -0.5 * height, y1 = 0.5 * height;
  // Side: a seam column of duplicated vertices so uv runs 0 .. 2 pi r without wrapping.
  for (int i = 0; i <= n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    const double x = radius * std::cos(phi), z = radius * std::sin(phi);
    addVertex(m, {x, y0, z}, {radius * phi, 0.0});
    addVertex(m, {x, y1, z}, {radius * phi, height});
  }
  for (int i = 0; i < n; ++i) {
    const auto a = static_cast<Index>(2 * i);
    addQuad(m, a, a + 2, a + 3, a + 1);
  }
  // Caps: fans around their centres.
  for (const double y : {y0, y1}) {
    const Index c = addVertex(m, {0, y, 0}, {radius, radius});
    const auto first = static_cast<Index>(m.vertices.size());
    for (int i = 0; i < n; ++i) {
      const double phi = 2.0 * kPi * i / n;
      const double x = radius * std::cos(phi), z = radius * std::sin(phi);
      addVertex(m, {x, y, z}, {x + radius, z + radius});
    }
    for (int i = 0; i < n; ++i)
      m.triangles.push_back(
          {c, first + static_cast<Index>(i), first + static_cast<Index>((i + 1) % n)});
  }
  return m;
}

TriangleMesh tessellateSphere(double radius, double tolerance) {
  TriangleMesh m;
  // A right triangle with legs r*d has its centre about r d^2 / 4 inside the sphere.
  const double step = 2.0 * std::sqrt(std::min(tolerance, radius) / radius);
  const int n_lon = std::clamp(static_cast<int>(std::ceil(2.0 * kPi / step)), 12, 4096);
  const int n_lat = std::clamp(static_cast<int>(std::ceil(kPi / step)), 6, 2048);
  for (int j = 0; j <= n_lat; ++j) {
    const double theta = kPi * j / n_lat;  // colatitude from -y (top, "up" in camera frames)
    for (int i = 0; i <= n_lon; ++i) {
      const double phi = 2.0 * kPi * i / n_lon;
      const Eigen::Vector3d p(radius * std::sin(theta) * std::cos(phi), -radius * std::cos(theta),
                              radius * std::sin(theta) * std::sin(phi));
      addVertex(m, p, {radius * phi, radius * theta});
    }
  }
  const auto row = static_cast<Index>(n_lon + 1);
  for (int j = 0; j < n_lat; ++j)
    for (int i = 0; i < n_lon; ++i) {
      const Index a = static_cast<Index>(j) * row + static_cast<Index>(i);
      const Index b = a + 1, c = a + row + 1, d = a + row;
      if (j != 0) m.triangles.push_back({a, b, c});  // no degenerate cap triangles
      if (j != n_lat - 1) m.triangles.push_back({a, c, d});
    }
  return m;
}

void sheetVertices(const Shape& sheet, double t, std::vector<Eigen::Vector3f>& out) {
  const int n = sheet.sheet.resolution;
  const double w = sheet.size.x(), h = sheet.size.y();
  out.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -0.5 * w + w * i / (n - 1);
      const double y = -0.5 * h + h * j / (n - 1);
      out[static_cast<std::size_t>(j * n + i)] =
          Eigen::Vector3d(x, y, sheetDisplacement(sheet, x, y, t)).cast<float>();
    }
}

TriangleMesh tessellateSheet(const Shape& sheet, double t) {
  TriangleMesh m;
  const int n = sheet.sheet.resolution;
  sheetVertices(sheet, t, m.vertices);
  m.uvs.reserve(m.vertices.size());
  for (const auto& v : m.vertices)
    m.uvs.emplace_back(v.x() + 0.5f * static_cast<float>(sheet.size.x()),
                       v.y() + 0.5f * static_cast<float>(sheet.size.y()));
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const auto a = static_cast<Index>(j * n + i);
      addQuad(m, a, a + 1, a + 1 + static_cast<Index>(n), a + static_cast<Index>(n));
    }
  return m;
}

namespace {

/// `m` scaled per axis (an ellipsoid from a unit sphere, an elliptic cylinder from a cylinder),
/// then moved to `centre`. The uvs are left as they are (a person has one uniform material).
TriangleMesh scaledTo(TriangleMesh m, const Eigen::Vector3d& scale, const Eigen::Vector3d& centre) {
  const Eigen::Vector3f s = scale.cast<float>();
  const Eigen::Vector3f c = centre.cast<float>();
  for (Eigen::Vector3f& v : m.vertices) v = v.cwiseProduct(s) + c;
  return m;
}

}  // namespace

TriangleMesh tessellatePerson(const Person& person, const Eigen::Vector3d& world_up) {
  // Local frame: y along -up (the shapes' axis), so the floor point is the origin; z forward
  // (personRestForward), x to the person's side.
  Eigen::Isometry3d world_from_local = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d y = -world_up.normalized();
  const Eigen::Vector3d x = y.unitOrthogonal();
  world_from_local.linear().col(0) = x;
  world_from_local.linear().col(1) = y;
  world_from_local.linear().col(2) = x.cross(y);
  const double h = person.height;
  const double r = person.head_radius;
  TriangleMesh m;
  if (!person.shaped) {
    const double body = h - 2.0 * r;
    m = tessellateCylinder(person.body_radius, body);
    m.transform(Eigen::Isometry3d(Eigen::Translation3d(0, -0.5 * body, 0)));
    TriangleMesh head = tessellateSphere(r);
    head.transform(Eigen::Isometry3d(Eigen::Translation3d(0, -(h - r), 0)));
    m.append(head);
    m.transform(world_from_local);
    return m;
  }
  // Proportions of an adult (anthropometric means, e.g. NASA-STD-3000 / ANSUR II): shoulders
  // (acromion) at 0.818 of the height, the arm to the wrist 0.33 of it, the head an ellipsoid of
  // half-axes head_breadth_ratio r across (mean 0.8), head_height_ratio r high (mean 1.15) and r
  // front to back, the chest 0.55 of the shoulder half-breadth deep. Heights are along up from the
  // floor; the mesh's y is minus that.
  const Eigen::Vector3d head_axes(person.head_breadth_ratio * r, person.head_height_ratio * r, r);
  const double head_centre = h - head_axes.y();
  const double chin = h - 2.0 * head_axes.y();
  const double shoulder = std::min(0.818 * h, chin - 0.04);
  const double arm_radius = 0.045;
  const double half_breadth = person.body_radius;
  const double torso_half_width = std::max(0.05, half_breadth - arm_radius);
  const double torso_half_depth = 0.55 * half_breadth;
  // Legs and torso: one elliptic cylinder from the floor to just under the shoulders.
  const double torso_top = shoulder - 0.04;
  m.append(scaledTo(tessellateCylinder(1.0, 1.0, kFacetTolerance / torso_half_width),
                    {torso_half_width, torso_top, torso_half_depth}, {0, -0.5 * torso_top, 0}));
  // Rounded shoulders across the torso's top, out to the arms.
  m.append(scaledTo(tessellateSphere(1.0, kFacetTolerance / half_breadth),
                    {half_breadth, 0.06, torso_half_depth}, {0, -torso_top, 0}));
  // Arms hanging at the sides, a hand at each end.
  const double arm_length = 0.33 * h;
  for (const double side : {-1.0, 1.0}) {
    const double ax = side * (half_breadth - arm_radius);
    m.append(scaledTo(tessellateCylinder(arm_radius, arm_length), {1, 1, 1},
                      {ax, -(shoulder - 0.02 - 0.5 * arm_length), 0}));
    m.append(scaledTo(tessellateSphere(0.05), {0.9, 1.6, 0.5},
                      {ax, -(shoulder - 0.02 - arm_length - 0.05), 0}));
  }
  // Neck, from inside the shoulders to inside the head.
  const double neck_bottom = torso_top;
  const double neck_top = chin + 0.04;
  m.append(scaledTo(tessellateCylinder(0.055, neck_top - neck_bottom), {1, 1, 1},
                    {0, -0.5 * (neck_bottom + neck_top), 0}));
  // Head.
  m.append(scaledTo(tessellateSphere(1.0, kFacetTolerance / r), head_axes, {0, -head_centre, 0}));
  // Nose: out of the face 3.5 cm below the eyes, sticking out about 2 cm.
  const double nose_height = h - person.eye_below_top - 0.035;
  const double dy = (nose_height - head_centre) / head_axes.y();
  const double face_z = head_axes.z() * std::sqrt(std::max(0.0, 1.0 - dy * dy));
  m.append(scaledTo(tessellateSphere(1.0, kFacetTolerance / 0.02), {0.016, 0.025, 0.02},
                    {0, -nose_height, face_z}));
  m.transform(world_from_local);
  return m;
}

namespace {
void boardExtent(const Board& b, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = Eigen::Vector3d(-b.square - b.margin, -b.square - b.margin, 0.0);
  hi = Eigen::Vector3d(b.cols * b.square + b.margin, b.rows * b.square + b.margin, b.thickness);
}
}  // namespace

TriangleMesh tessellateBoardFace(const Board& board) {
  Eigen::Vector3d lo, hi;
  boardExtent(board, lo, hi);
  TriangleMesh m;
  if (board.bow == 0.0) {
    addRectangle(m, lo, Eigen::Vector3d(hi.x() - lo.x(), 0, 0),
                 Eigen::Vector3d(0, hi.y() - lo.y(), 0), lo.head<2>());
    return m;
  }
  // A bowed face: a grid fine enough that its facets stay within 1 % of the bow (the bow's
  // curvature is at most 8 bow / extent^2 along each side; a chord of length c sags
  // curvature c^2 / 8), at least 8 x 8; uv are the print's (x, y), so the pattern lies on the
  // bowed paper.
  const double tolerance = 0.01 * std::abs(board.bow);
  const auto cells = [&](double extent) {
    const double curvature = 8.0 * std::abs(board.bow) / (extent * extent);
    const double chord = std::sqrt(8.0 * tolerance / curvature);
    return std::max(8, static_cast<int>(std::ceil(extent / chord)));
  };
  const int nx = cells(hi.x() - lo.x());
  const int ny = cells(hi.y() - lo.y());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = lo.x() + (hi.x() - lo.x()) * i / nx;
      const double y = lo.y() + (hi.y() - lo.y()) * j / ny;
      addVertex(m, board.surfacePoint(x, y), Eigen::Vector2d(x, y));
    }
  const auto at = [&](int i, int j) { return static_cast<Index>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) addQuad(m, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
  return m;
}

TriangleMesh tessellateBoardPlate(const Board& board) {
  Eigen::Vector3d lo, hi;
  boardExtent(board, lo, hi);
  TriangleMesh m;
  addBox(m, lo, hi, true);
  return m;
}

}  // namespace air::sim
