// run.h5 and run.xdmf: what is written reads back bit for bit; the file is
// written under a temporary name and renamed; an unfinished writer leaves a
// valid closed file marked complete = 0; surfaces are closed meshes on the
// true rounded surface.
#include <kernels/constants.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/shape.hpp"
#include "io/h5_file.hpp"
#include "io/h5_writer.hpp"
#include "io/scene_builder.hpp"
#include "io/scene_parser.hpp"
#include "io/surface_mesh.hpp"
#include "io/wall_surface.hpp"
#include "io/xdmf_writer.hpp"

namespace {

namespace fs = std::filesystem;
using namespace talus::io;

const char* kScene = R"(
[simulation]
duration = 0.01
[[materials]]
name = "m"
density = 2000
normal_stiffness = 1e4
restitution = 0.5
friction = 0.3
[[grains]]
shape = "box"
size = [0.004, 0.003, 0.002]
sphero_radius = 0.0005
position = [0, 0, 0.01]
orientation = [0.9238795325112867, 0, 0, 0.3826834323650898]
material = "m"
[[grains]]
shape = "sphere"
radius = 0.001
position = [0.01, 0, 0.01]
material = "m"
)";

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("talus_io_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

GrainFrame frame_at(const BuiltScene& built, double t, std::int64_t step) {
  GrainFrame f;
  f.time = t;
  f.step = step;
  for (std::size_t i = 0; i < built.grains.size(); ++i) {
    const auto& g = built.grains[i];
    f.position.push_back({g.position[0] + t, g.position[1] - 0.5 * t, g.position[2] + 1.0 / 3.0 * t});
    f.orientation.push_back(g.orientation);
    f.velocity.push_back({t, 2 * t, std::sqrt(2.0) * t});
    f.angular_velocity.push_back({0.1 * static_cast<double>(i), t, -t});
  }
  return f;
}

TEST(RunFile, WritesAndReadsBackBitForBit) {
  Scene scene = parse_scene_text(kScene, "scene.toml");
  const BuiltScene built = build_scene(scene);
  const fs::path dir = fresh_dir("roundtrip");
  const std::string path = (dir / "run.h5").string();
  RunInfo info;
  info.scene_toml = resolved_scene_toml(scene);
  info.dt = built.time_step.dt;
  info.backend = "test";
  std::vector<GrainFrame> frames;
  {
    RunFileWriter writer(path, info, built, {"position", "quaternion", "velocity", "angular_velocity"});
    // Until finish() only the temporary name exists.
    EXPECT_TRUE(fs::exists(path + ".part"));
    EXPECT_FALSE(fs::exists(path));
    for (int k = 0; k < 3; ++k) {
      frames.push_back(frame_at(built, 0.001 * k + 1e-17, 100 * k));
      writer.append_frame(frames.back());
      SeriesSample s;
      s.time = 0.001 * k;
      s.step = 100 * k;
      s.kinetic_translational = 1.0 / (k + 3.0);
      s.pair_contacts = k;
      writer.append_series(s);
    }
    writer.write_surfaces(built, frames.back());
    writer.finish(true, "duration reached");
  }
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".part"));

  auto file = h5::open_file(path, false);
  EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 1);
  EXPECT_EQ(h5::read_string_attribute(file.id(), "format"), "talus-run");
  EXPECT_EQ(h5::read_string_attribute(file.id(), "scene"), info.scene_toml);
  EXPECT_EQ(h5::read_double_attribute(file.id(), "dt"), built.time_step.dt);
  EXPECT_EQ(h5::read_int_attribute(file.id(), "frame_count"), 3);

  std::vector<hsize_t> dims;
  const auto position = h5::read_dataset<double>(file.id(), "frames/position", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{3, 2, 3}));
  const auto time = h5::read_dataset<double>(file.id(), "frames/time");
  const auto omega = h5::read_dataset<double>(file.id(), "frames/angular_velocity");
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(time[k], frames[k].time);
    for (std::size_t i = 0; i < 2; ++i)
      for (std::size_t a = 0; a < 3; ++a) {
        EXPECT_EQ(position[(k * 2 + i) * 3 + a], frames[k].position[i][a]);
        EXPECT_EQ(omega[(k * 2 + i) * 3 + a], frames[k].angular_velocity[i][a]);
      }
  }
  const auto quaternion = h5::read_dataset<double>(file.id(), "frames/quaternion", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{3, 2, 4}));
  EXPECT_EQ(quaternion[3], frames[0].orientation[0][3]);
  const auto kinetic = h5::read_dataset<double>(file.id(), "series/kinetic_translational");
  ASSERT_EQ(kinetic.size(), 3u);
  EXPECT_EQ(kinetic[2], 1.0 / 5.0);
  EXPECT_EQ(h5::read_dataset<std::int64_t>(file.id(), "series/pair_contacts")[2], 2);

  // Shapes: the box's core has 8 vertices, 12 edges, 6 faces; the sphere one vertex.
  const auto vertex_offset = h5::read_dataset<std::int64_t>(file.id(), "shapes/vertex_offset");
  const auto edge_offset = h5::read_dataset<std::int64_t>(file.id(), "shapes/edge_offset");
  const auto face_offset = h5::read_dataset<std::int64_t>(file.id(), "shapes/face_offset");
  EXPECT_EQ(vertex_offset, (std::vector<std::int64_t>{0, 8, 9}));
  EXPECT_EQ(edge_offset, (std::vector<std::int64_t>{0, 12, 12}));
  EXPECT_EQ(face_offset, (std::vector<std::int64_t>{0, 6, 6}));
  const auto radius = h5::read_dataset<double>(file.id(), "shapes/sphero_radius");
  EXPECT_EQ(radius, (std::vector<double>{0.0005, 0.001}));
  const auto mass = h5::read_dataset<double>(file.id(), "grains/mass");
  EXPECT_EQ(mass[0], built.grains[0].mass);
  EXPECT_EQ(mass[1], built.grains[1].mass);
  EXPECT_TRUE(h5::exists(file.id(), "surfaces/frame_2/triangles"));
  fs::remove_all(dir);
}

TEST(RunFile, UnfinishedWriterLeavesAClosedFileMarkedIncomplete) {
  Scene scene = parse_scene_text(kScene, "scene.toml");
  const BuiltScene built = build_scene(scene);
  const fs::path dir = fresh_dir("abandoned");
  const std::string path = (dir / "run.h5").string();
  {
    RunFileWriter writer(path, RunInfo{}, built, {"position"});
    writer.append_frame(frame_at(built, 0.0, 0));
    // The writer goes away without finish(), as when a run throws.
  }
  ASSERT_TRUE(fs::exists(path));
  auto file = h5::open_file(path, false);
  EXPECT_EQ(h5::read_int_attribute(file.id(), "complete"), 0);
  EXPECT_NE(h5::read_string_attribute(file.id(), "end_reason").find("abandoned"), std::string::npos);
  std::vector<hsize_t> dims;
  h5::read_dataset<double>(file.id(), "frames/position", &dims);
  EXPECT_EQ(dims[0], 1u);
  fs::remove_all(dir);
}

TEST(Xdmf, ReferencesEveryFrameAndSurface) {
  XdmfInput in;
  in.grain_count = 5;
  in.frame_times = {0.0, 0.5, 1.0};
  in.fields = {"position", "velocity"};
  in.surfaces = {{0, 0.0, 10, 12}, {2, 1.0, 10, 12}};
  const std::string text = xdmf_text(in);
  std::size_t grids = 0;
  for (std::size_t p = text.find("<Grid Name=\"frame_"); p != std::string::npos; p = text.find("<Grid Name=\"frame_", p + 1))
    ++grids;
  EXPECT_EQ(grids, 3u);
  EXPECT_NE(text.find("<DataItem Dimensions=\"3 3\" Format=\"XML\">2 0 0 1 1 1 1 5 3</DataItem>"), std::string::npos);
  EXPECT_NE(text.find("run.h5:/frames/velocity"), std::string::npos);
  EXPECT_NE(text.find("run.h5:/grains/bounding_radius"), std::string::npos);
  EXPECT_NE(text.find("run.h5:/surfaces/frame_2/triangles"), std::string::npos);
  EXPECT_EQ(text.find("frames/quaternion"), std::string::npos);
}

// The walls' surfaces: a plane's patch lies in the plane and covers the
// domain's footprint; a finite cylinder's points are at its radius from the
// axis, between its ends; an infinite one spans the domain's diagonal; a
// mesh is its triangles, placed. In
// run.xdmf, one grid for static walls, a temporal collection for moving ones.
TEST(WallSurface, PlanesAndCylindersLieOnTheWall) {
  const Vector3 lo{-1, -1, 0}, hi{1, 1, 2};
  Wall plane;
  SurfaceMesh mesh;
  append_wall_surface(plane, {0, 0, 0.5}, {0, 0, 1}, lo, hi, 0, mesh);
  ASSERT_EQ(mesh.grain.size(), 2u);
  for (std::size_t p = 0; p < mesh.points.size(); p += 3) {
    EXPECT_NEAR(mesh.points[p + 2], 0.5, 1e-15);
    EXPECT_GE(std::abs(mesh.points[p]), 1.0);  // half the diagonal 2.83 >= the domain's half width
  }
  Wall tube;
  tube.type = WallType::Cylinder;
  tube.radius = 0.3;
  tube.length = 1.5;
  SurfaceMesh finite;
  append_wall_surface(tube, {0.2, 0, 0.1}, {0, 0, 1}, lo, hi, 4, finite);
  EXPECT_EQ(finite.grain.size(), 96u);
  for (const std::int64_t w : finite.grain) EXPECT_EQ(w, 4);
  for (std::size_t p = 0; p < finite.points.size(); p += 3) {
    EXPECT_NEAR(std::hypot(finite.points[p] - 0.2, finite.points[p + 1]), 0.3, 1e-12);
    EXPECT_TRUE(std::abs(finite.points[p + 2] - 0.1) < 1e-12 || std::abs(finite.points[p + 2] - 1.6) < 1e-12);
  }
  tube.length = 0;
  SurfaceMesh infinite;
  append_wall_surface(tube, {0.2, 0, 0.1}, {0, 0, 1}, lo, hi, 0, infinite);
  double z_lo = 1e9, z_hi = -1e9;
  for (std::size_t p = 0; p < infinite.points.size(); p += 3) {
    z_lo = std::min(z_lo, infinite.points[p + 2]);
    z_hi = std::max(z_hi, infinite.points[p + 2]);
  }
  EXPECT_NEAR(z_hi - z_lo, std::sqrt(12.0), 1e-12);
  EXPECT_NEAR(0.5 * (z_lo + z_hi), 1.0, 1e-12);  // about the domain's centre

  // A mesh: its triangles where the wall places them.
  Wall floor;
  floor.type = WallType::Mesh;
  floor.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  floor.triangles = {{0, 1, 2}};
  floor.scale = 2;
  floor.point = {0, 0, 1};
  SurfaceMesh tiles;
  append_wall_surface(floor, floor.point, {0, 0, 1}, lo, hi, 2, tiles);
  EXPECT_EQ(tiles.points, (std::vector<double>{0, 0, 1, 2, 0, 1, 0, 2, 1}));
  EXPECT_EQ(tiles.triangles, (std::vector<std::int64_t>{0, 1, 2}));
  // Turned a quarter turn about z (about its point) and carried 1 along x.
  SurfaceMesh turned;
  const double h = std::sqrt(0.5);
  append_wall_surface(floor, {1, 0, 1}, {0, 0, 1}, lo, hi, 2, turned, {h, 0, 0, h});
  const std::vector<double> expected{1, 0, 1, 1, 2, 1, -1, 0, 1};
  ASSERT_EQ(turned.points.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(turned.points[k], expected[k], 1e-12) << k;

  XdmfInput in;
  in.grain_count = 1;
  in.frame_times = {0.0, 0.5};
  in.fields = {"position"};
  in.wall_surfaces = {mesh};
  const std::string still = xdmf_text(in);
  EXPECT_NE(still.find("<Grid Name=\"walls\" GridType=\"Uniform\">"), std::string::npos) << still;
  in.wall_surfaces = {mesh, finite};
  const std::string moving = xdmf_text(in);
  EXPECT_NE(moving.find("<Grid Name=\"walls\" GridType=\"Collection\" CollectionType=\"Temporal\">"),
            std::string::npos);
  EXPECT_NE(moving.find("<Grid Name=\"walls_1\""), std::string::npos);
}

// Distance from a point to the axis-aligned box [-h, h].
double distance_to_box(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  const Eigen::Vector3d outside = (p.cwiseAbs() - h).cwiseMax(0.0);
  return outside.norm();
}

TEST(SurfaceMesh, RoundedBoxIsClosedAndOnTheTrueSurface) {
  const double r = 0.2;
  const Eigen::Vector3d h(0.5, 0.75, 1.0);
  const talus::core::Shape box = talus::core::make_box_shape(2 * h.x(), 2 * h.y(), 2 * h.z(), r);
  SurfaceMesh mesh;
  append_grain_surface(box, {0, 0, 0}, {1, 0, 0, 0}, 7, mesh);
  // 6 faces x 2 + 12 edges x 2 + 8 corners x 3 triangles.
  EXPECT_EQ(mesh.grain.size(), 12u + 24u + 24u);
  // Every point lies on the rounded surface (distance r from the core).
  for (std::size_t p = 0; p < mesh.points.size(); p += 3) {
    const Eigen::Vector3d x(mesh.points[p], mesh.points[p + 1], mesh.points[p + 2]);
    EXPECT_NEAR(distance_to_box(x, h), r, 1e-12);
  }
  // Closed: every undirected edge is used by exactly two triangles, once each way.
  std::multiset<std::pair<std::int64_t, std::int64_t>> directed;
  for (std::size_t t = 0; t < mesh.triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) directed.insert({mesh.triangles[t + k], mesh.triangles[t + (k + 1) % 3]});
  for (const auto& e : directed) {
    EXPECT_EQ(directed.count(e), 1u);
    EXPECT_EQ(directed.count({e.second, e.first}), 1u);
  }
  // Enclosed volume (divergence theorem): outward, between the flat-chamfered
  // box and the true rounded one.
  double volume = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); t += 3) {
    auto point = [&](std::int64_t i) {
      return Eigen::Vector3d(mesh.points[3 * i], mesh.points[3 * i + 1], mesh.points[3 * i + 2]);
    };
    volume += point(mesh.triangles[t]).dot(point(mesh.triangles[t + 1]).cross(point(mesh.triangles[t + 2]))) / 6.0;
  }
  const double a = 2 * h.x(), b = 2 * h.y(), c = 2 * h.z(), pi = talus::kPi;
  const double rounded = a * b * c + 2 * r * (a * b + b * c + c * a) + pi * r * r * (a + b + c) + 4.0 / 3.0 * pi * r * r * r;
  const double slabs = a * b * c + 2 * r * (a * b + b * c + c * a);
  EXPECT_GT(volume, slabs);
  EXPECT_LT(volume, rounded);
  EXPECT_EQ(mesh.grain.front(), 7);
}

}  // namespace
