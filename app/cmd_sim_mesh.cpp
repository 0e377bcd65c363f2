// air sim mesh: a real organised cloud (.pcd) meshed as scene geometry (issue 15, "real
// geometry"): PCL's organised fast mesh along the pixel grid, levelled on the table, written as a
// PLY that a scene's `type: mesh` shape reads.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "geometry/errors.hpp"
#include "sim/cloud_mesh.hpp"
#include "sim_helpers.hpp"

namespace air::app {

namespace {

namespace fs = std::filesystem;
using SteadyClockT = std::chrono::steady_clock;

struct MeshCliOptions {
  std::string file;
  std::string out;
  std::string keep = "all";
  sim::CloudMeshOptions mesh;
  bool no_level = false;
  bool force = false;
  std::string json;
};

int run(MeshCliOptions o) {
  const auto t0 = SteadyClockT::now();
  std::error_code ec;
  if (fs::exists(o.out, ec) && !o.force)
    throw FileError(o.out, "", "exists: choose a new name or overwrite it (--force)");
  if (o.keep == "objects") {
    o.mesh.keep = sim::CloudMeshOptions::Keep::Objects;
  } else if (o.keep != "all") {
    throw InvalidInput("--keep must be all or objects, not " + o.keep);
  }
  o.mesh.level = !o.no_level;
  const sim::OrganisedCloud cloud = sim::loadOrganisedCloud(o.file);
  const sim::CloudMesh m = sim::meshOrganisedCloud(cloud, o.mesh);
  const sim::CloudMeshReport& r = m.report;
  char extent[96];
  std::snprintf(extent, sizeof extent, "%.3f x %.3f x %.3f", r.extent.x(), r.extent.y(),
                r.extent.z());
  std::vector<std::string> comments = {
      "AIR air sim mesh of " + fs::path(o.file).filename().string() + " (" +
          std::to_string(cloud.width) + "x" + std::to_string(cloud.height) + ", keep " + o.keep +
          ", step " + std::to_string(o.mesh.step_px) + " px)",
      o.mesh.level ? "metres; levelled: the table at y = 0, up = -y, the capture's view along +z"
                   : "metres; the capturing camera's frame (x right, y down, z forward)",
      std::string("extent x, height, z (m): ") + extent};
  sim::savePly(o.out, m.mesh, comments);
  const double ms = msSince<SteadyClockT>(t0);
  std::printf("%s: %dx%d, %d valid points, %d kept (%d of objects, %d on the table)\n",
              o.file.c_str(), cloud.width, cloud.height, r.valid_points, r.kept_points,
              r.object_points, r.table_points);
  if (o.mesh.level) std::printf("table plane %.1f deg from the camera's axis\n", r.table_tilt_deg);
  std::printf("%s extent (x, height, z): %s m\n", o.keep == "objects" ? "objects'" : "mesh",
              extent);
  std::printf("wrote %s: %d vertices, %d triangles; %d small pieces dropped (%.0f ms)\n",
              o.out.c_str(), r.vertices, r.triangles, r.pieces_dropped, ms);
  nlohmann::json report;
  report["command"] = "sim mesh";
  report["file"] = o.file;
  report["out"] = o.out;
  report["size"] = {cloud.width, cloud.height};
  report["keep"] = o.keep;
  report["step_px"] = o.mesh.step_px;
  report["levelled"] = o.mesh.level;
  report["valid_points"] = r.valid_points;
  report["kept_points"] = r.kept_points;
  report["object_points"] = r.object_points;
  report["table_points"] = r.table_points;
  report["vertices"] = r.vertices;
  report["triangles"] = r.triangles;
  report["pieces_dropped"] = r.pieces_dropped;
  report["veil_angle_deg"] = o.mesh.veil_angle_deg;
  report["table_tilt_deg"] = r.table_tilt_deg;
  report["extent_m"] = {r.extent.x(), r.extent.y(), r.extent.z()};
  report["ms"] = ms;
  writeJson(o.json, report);
  return 0;
}

}  // namespace

void attachSimMesh(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<MeshCliOptions>();
  sub.add_option("FILE", o->file, "An organised point cloud (.pcd), e.g. a Kinect frame")
      ->required();
  sub.add_option("--out", o->out, "The PLY mesh to write")->required()->type_name("FILE");
  sub.add_option("--keep", o->keep,
                 "all: every valid point; objects: the labelled objects (label >= 20, as mOSD) "
                 "and the table around them")
      ->capture_default_str();
  sub.add_option("--margin", o->mesh.table_margin_m,
                 "With --keep objects: metres of table kept around the objects' footprint")
      ->capture_default_str();
  sub.add_option("--step", o->mesh.step_px, "Triangle size in pixels (1 = every pixel)")
      ->capture_default_str();
  sub.add_option("--smooth-px", o->mesh.smooth_sigma_px,
                 "Bilateral smoothing of the depth before meshing: pixels (0 = off)")
      ->capture_default_str();
  sub.add_option("--smooth-depth", o->mesh.smooth_sigma_m,
                 "Bilateral smoothing: metres of depth difference (edges beyond stay sharp)")
      ->capture_default_str();
  sub.add_option("--veil-angle", o->mesh.veil_angle_deg,
                 "Degrees: an edge this close to the camera's ray is a depth jump or a veil of "
                 "mixed pixels, not a surface, and is not meshed")
      ->capture_default_str();
  sub.add_option("--min-piece", o->mesh.min_piece_triangles,
                 "Connected pieces of fewer triangles are dropped (flying pixels)")
      ->capture_default_str();
  sub.add_flag("--no-level", o->no_level,
               "Keep the camera's frame instead of levelling the mesh on the table");
  sub.add_flag("--force", o->force, "Overwrite --out");
  addJsonOption(sub, o->json);
  sub.footer(
      "Levelled (the default): the table plane (RANSAC, 1 cm) becomes y = 0 with up = -y, the "
      "capture's view direction along the table is +z and the objects' centre is at x = z = 0, "
      "so a scene stands the mesh on a box with `type: mesh`, `scale` and `position`. The mesh is "
      "what the camera saw: open at the back and holed where the camera had no depth.");
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace air::app
