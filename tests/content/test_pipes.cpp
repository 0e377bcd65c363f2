// Pipes: the swept tube's vertices lie at the pipe's radius from the true centreline (computed
// here independently: segments and densely sampled arcs), bends are tangent-continuous, the
// centreline's length and end point are right, normals point outwards, caps close the ends.
#include <gtest/gtest.h>

#include <cmath>

#include "content/pipe_mesh.hpp"
#include "content_test_util.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {
namespace {

// The test pipe: from S along +x, 1.0 m straight; a 90 deg bend of radius 0.3 towards world up
// (-y); 0.5 m straight (now going up); 180 deg about the world z axis with radius 0.2 (which
// turns the upward tangent towards +x and back down); 0.4 m straight down.
const Eigen::Vector3d kS(0.2, 0.1, 1.5);
constexpr double kRadius = 0.04;

PipeSpec testPipe() {
  PipeSpec p;
  p.name = "test";
  p.radius_m = kRadius;
  p.color = Eigen::Vector3f(0.2F, 0.4F, 0.6F);
  p.start = kS;
  p.direction = Eigen::Vector3d(2, 0, 0);  // not unit: normalised
  p.segments = {PipeSegment::straight(1.0),
                PipeSegment::bendToward(0.3, degToRad(90), Eigen::Vector3d(0.3, -1, 0)),
                PipeSegment::straight(0.5),
                PipeSegment::bendAbout(0.2, degToRad(180), Eigen::Vector3d(0, 0, 1)),
                PipeSegment::straight(0.4)};
  return p;
}

/// An arc of the true centreline in a plane z = const: centre + R (cos t, sin t, 0) for t in
/// [t0, t1].
struct Arc {
  Eigen::Vector3d centre;
  double radius, t0, t1;

  double distance(const Eigen::Vector3d& q) const {
    const double dx = q.x() - centre.x(), dy = q.y() - centre.y(), dz = q.z() - centre.z();
    double t = std::atan2(dy, dx);
    while (t < t0) t += 2 * kPi;
    if (t <= t1) return std::hypot(std::hypot(dx, dy) - radius, dz);
    // Beyond the arc: the nearer end.
    const double e0 = std::hypot(dx - radius * std::cos(t0), dy - radius * std::sin(t0), dz);
    const double e1 = std::hypot(dx - radius * std::cos(t1), dy - radius * std::sin(t1), dz);
    return std::min(e0, e1);
  }
};

/// The true centreline worked out by hand: three straight segments and two arcs.
struct TrueCentreline {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;
  std::vector<Arc> arcs;
  Eigen::Vector3d end, end_tangent;
  double length = 0.0;

  TrueCentreline() {
    const Eigen::Vector3d p1 = kS + Eigen::Vector3d(1.0, 0, 0);
    const Eigen::Vector3d p2 = p1 + Eigen::Vector3d(0.3, -0.3, 0);
    const Eigen::Vector3d p3 = p2 + Eigen::Vector3d(0, -0.5, 0);
    const Eigen::Vector3d p4 = p3 + Eigen::Vector3d(0.4, 0, 0);
    end = p4 + Eigen::Vector3d(0, 0.4, 0);
    end_tangent = Eigen::Vector3d(0, 1, 0);
    segments = {{kS, p1}, {p2, p3}, {p4, end}};
    // Bend 1 turns up about the centre 0.3 above p1: from p1 (+y of it) to p2 (+x of it).
    arcs.push_back({p1 + Eigen::Vector3d(0, -0.3, 0), 0.3, 0.0, 0.5 * kPi});
    // Bend 2 about the centre 0.2 right of p3: from p3 (-x of it) over the top (-y) to p4.
    arcs.push_back({p3 + Eigen::Vector3d(0.2, 0, 0), 0.2, kPi, 2 * kPi});
    length = 1.0 + 0.3 * 0.5 * kPi + 0.5 + 0.2 * kPi + 0.4;
  }

  double distance(const Eigen::Vector3d& q) const {
    double best = 1e9;
    for (const auto& [a, b] : segments) {
      const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (q - (a + t * (b - a))).norm());
    }
    for (const Arc& arc : arcs) best = std::min(best, arc.distance(q));
    return best;
  }
};

TEST(Pipes, CentrelineLengthEndAndTangentContinuity) {
  const PipeSpec pipe = testPipe();
  const TrueCentreline truth;
  EXPECT_NEAR(pipe.length(), truth.length, 1e-12);
  const std::vector<CentrelinePoint> line = pipeCentreline(pipe);
  // Start, 1 straight end, 12 steps of 7.5 deg, 1, 24 steps, 1.
  ASSERT_EQ(line.size(), 1U + 1U + 12U + 1U + 24U + 1U);
  EXPECT_NEAR(line.back().arc_length, truth.length, 1e-12);
  EXPECT_LT((line.back().position - truth.end).norm(), 1e-12);
  EXPECT_LT((line.back().tangent - truth.end_tangent).norm(), 1e-12);
  for (const CentrelinePoint& c : line) {
    // Every ring centre lies on the true centreline (double rounding).
    EXPECT_LT(truth.distance(c.position), 1e-12) << "at arc length " << c.arc_length;
    EXPECT_NEAR(c.tangent.norm(), 1.0, 1e-12);
    EXPECT_NEAR(c.side.norm(), 1.0, 1e-12);
    EXPECT_NEAR(c.tangent.dot(c.side), 0.0, 1e-12);
  }
  for (std::size_t i = 1; i < line.size(); ++i) {
    const CentrelinePoint &a = line[i - 1], &b = line[i];
    const double turn = std::acos(std::clamp(a.tangent.dot(b.tangent), -1.0, 1.0));
    // Tangent-continuous: the tangent turns at most one bend step between rings, and not at
    // all along a straight; on an arc the chord lies halfway between the two tangents.
    EXPECT_LE(turn, degToRad(7.5) + 1e-9);
    const Eigen::Vector3d chord = (b.position - a.position).normalized();
    if (turn < 1e-12) {
      EXPECT_LT((chord - a.tangent).norm(), 1e-12);
    } else {
      EXPECT_NEAR(chord.dot(a.tangent), std::cos(0.5 * turn), 1e-9);
      EXPECT_NEAR(chord.dot(b.tangent), std::cos(0.5 * turn), 1e-9);
    }
    EXPECT_NEAR(b.arc_length - a.arc_length,
                turn < 1e-12 ? (b.position - a.position).norm()
                             : (b.position - a.position).norm() / (2 * std::sin(0.5 * turn)) * turn,
                1e-9);
    // The ring frame does not twist: the side turns by the smallest rotation that takes one
    // tangent to the next (parallel transport).
    const Eigen::Vector3d axis = a.tangent.cross(b.tangent);
    const Eigen::Vector3d expected_side =
        axis.norm() < 1e-12 ? a.side
                            : Eigen::Vector3d(Eigen::AngleAxisd(turn, axis.normalized()) * a.side);
    EXPECT_LT((b.side - expected_side).norm(), 1e-9);
  }
}

TEST(Pipes, TubeVerticesAtThePipeRadiusFromTheCentreline) {
  const PipeSpec pipe = testPipe();
  const TrueCentreline truth;
  PipeMeshOptions o;
  o.sides = 16;
  const ContentMesh mesh = makePipeMesh(pipe, o);
  const std::size_t rings = pipeCentreline(pipe, o).size();
  ASSERT_EQ(mesh.positions.size(), rings * 16 + 2 * 17);  // rings, then two caps of 1 + 16
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  ASSERT_EQ(mesh.colors.size(), mesh.positions.size());
  EXPECT_EQ(mesh.triangles.size(), (rings - 1) * 32 + 2 * 16);
  for (std::size_t i = 0; i < rings * 16; ++i) {
    const Eigen::Vector3d v = mesh.positions[i].cast<double>();
    const Eigen::Vector3d n = mesh.normals[i].cast<double>();
    // Float vertices ~2 m from the origin: ~2e-7 m rounding; 2e-6 m leaves margin.
    EXPECT_NEAR(truth.distance(v), kRadius, 2e-6) << "vertex " << i;
    EXPECT_NEAR(n.norm(), 1.0, 1e-6);
    // The normal points from the centreline to the vertex (outwards).
    EXPECT_LT(truth.distance(v - kRadius * n), 2e-6) << "vertex " << i;
    EXPECT_EQ(mesh.colors[i], pipe.color);
  }
  // Outward faces: each tube triangle's normal agrees with its vertices' normals.
  for (std::size_t t = 0; t < (rings - 1) * 32; ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const Eigen::Vector3d face = test::faceNormal(mesh, tri).normalized();
    EXPECT_GT(face.dot(mesh.normals[std::size_t(tri[0])].cast<double>()), 0.9) << "triangle " << t;
  }
}

TEST(Pipes, CapsCloseBothEnds) {
  const PipeSpec pipe = testPipe();
  const ContentMesh mesh = makePipeMesh(pipe);
  const std::vector<CentrelinePoint> line = pipeCentreline(pipe);
  const std::size_t cap0 = line.size() * 24;
  for (int end = 0; end < 2; ++end) {
    const std::size_t c = cap0 + std::size_t(end) * 25;
    const CentrelinePoint& at = end == 0 ? line.front() : line.back();
    const Eigen::Vector3d n = end == 0 ? Eigen::Vector3d(-at.tangent) : at.tangent;
    EXPECT_LT((mesh.positions[c].cast<double>() - at.position).norm(), 1e-6);
    for (std::size_t k = c; k < c + 25; ++k) {
      const Eigen::Vector3d d = mesh.positions[k].cast<double>() - at.position;
      EXPECT_NEAR(d.dot(n), 0.0, 1e-6);  // in the end's plane
      EXPECT_LE(d.norm(), kRadius + 1e-6);
      EXPECT_LT((mesh.normals[k].cast<double>() - n).norm(), 1e-6);
    }
  }
  for (std::size_t t = mesh.triangles.size() - 48; t < mesh.triangles.size(); ++t) {
    const bool start_cap = t < mesh.triangles.size() - 24;
    const Eigen::Vector3d n =
        start_cap ? Eigen::Vector3d(-line.front().tangent) : line.back().tangent;
    EXPECT_GT(test::faceNormal(mesh, mesh.triangles[t]).normalized().dot(n), 0.999);
  }
  PipeSpec open = pipe;
  open.caps = false;
  EXPECT_EQ(makePipeMesh(open).positions.size(), line.size() * 24);
}

TEST(Pipes, ImpossiblePipesAreRejectedNamingTheSegment) {
  PipeSpec p = testPipe();
  p.segments[1].bend_radius_m = 0.03;  // tighter than the pipe's 4 cm radius
  try {
    makePipeMesh(p);
    ADD_FAILURE() << "a bend tighter than the pipe was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("segments[1].radius"), std::string::npos) << e.what();
  }
  p = testPipe();
  p.segments[3].turn = Eigen::Vector3d(0, -1, 0);  // the axis along the pipe (which goes up)
  try {
    makePipeMesh(p);
    ADD_FAILURE() << "a turn about the pipe's own direction was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("segments[3].axis"), std::string::npos) << e.what();
  }
  p = testPipe();
  p.segments.clear();
  EXPECT_THROW(makePipeMesh(p), InvalidInput);
  p = testPipe();
  p.segments[0].length_m = 0.0;
  EXPECT_THROW(makePipeMesh(p), InvalidInput);
  PipeMeshOptions o;
  o.sides = 2;
  EXPECT_THROW(makePipeMesh(testPipe(), o), InvalidInput);
}

}  // namespace
}  // namespace air
