// The device shape table: CSR layout, planes, adjacency and bounding volumes
// of a cube read back from the device, and clear errors for bad cores.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "narrow_support.hpp"

namespace {

using namespace narrow_test;

template <class V>
auto to_host(const V& v) {
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
}

TEST(ShapeTable, CubeAndSphereLayoutPlanesAndAdjacency) {
  const talus::ShapeTable t = talus::build_shape_table({point_core(0.2), cube_core(2, 0.1)});
  ASSERT_EQ(t.shape_count, 2);
  const auto vb = to_host(t.vertex_begin), eb = to_host(t.edge_begin), fb = to_host(t.face_begin);
  EXPECT_EQ(vb(1), 1);
  EXPECT_EQ(vb(2), 9);
  EXPECT_EQ(eb(1), 0);
  EXPECT_EQ(eb(2), 12);
  EXPECT_EQ(fb(1), 0);
  EXPECT_EQ(fb(2), 6);
  const auto normal = to_host(t.face_normal), centre = to_host(t.face_centre);
  const auto offset = to_host(t.face_offset), depth = to_host(t.face_depth), radius = to_host(t.face_radius);
  for (int f = 0; f < 6; ++f) {
    EXPECT_NEAR(talus::norm(normal(f)), 1, 1e-15);
    EXPECT_NEAR(offset(f), 1, 1e-15);  // half the side
    EXPECT_NEAR(depth(f), 2, 1e-15);   // the side
    EXPECT_NEAR(radius(f), std::sqrt(2.0), 1e-15);
    EXPECT_NEAR(talus::dot(normal(f), centre(f)), 1, 1e-15);
  }
  const auto core = to_host(t.core_radius), sphero = to_host(t.sphero_radius);
  EXPECT_NEAR(core(0), 0, 0);
  EXPECT_NEAR(core(1), std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(sphero(1), 0.1, 0);
  // Each cube edge has two faces whose loop side at edge_face_slot is the edge.
  const auto ev = to_host(t.edge_vertex), ef = to_host(t.edge_face), es = to_host(t.edge_face_slot);
  const auto lb = to_host(t.face_loop_begin), loop = to_host(t.face_loop);
  for (int e = 0; e < 12; ++e)
    for (int k = 0; k < 2; ++k) {
      const int f = ef(e, k), s = es(e, k);
      ASSERT_GE(f, 0);
      const int n = lb(f + 1) - lb(f);
      const int a = loop(lb(f) + s), b = loop(lb(f) + (s + 1) % n);
      EXPECT_TRUE((a == ev(e, 0) && b == ev(e, 1)) || (a == ev(e, 1) && b == ev(e, 0)));
    }
  // Every cube vertex has 3 edges and 3 faces; the sphere's vertex none.
  const auto veb = to_host(t.vertex_edge_begin), vfb = to_host(t.vertex_face_begin);
  const auto vf = to_host(t.vertex_faces), vs = to_host(t.vertex_face_slot);
  EXPECT_EQ(veb(1) - veb(0), 0);
  for (int v = 1; v < 9; ++v) {
    EXPECT_EQ(veb(v + 1) - veb(v), 3);
    ASSERT_EQ(vfb(v + 1) - vfb(v), 3);
    for (int k = vfb(v); k < vfb(v + 1); ++k) EXPECT_EQ(loop(lb(vf(k)) + vs(k)), v);
  }
}

void expect_rejected(const talus::ShapeCoreInput& core, const std::string& says) {
  try {
    talus::build_shape_table({core});
    ADD_FAILURE() << "accepted a bad core; expected: " << says;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

TEST(ShapeTable, BadCoresAreRejectedWithAReason) {
  talus::ShapeCoreInput clockwise = cube_core(1, 0.1);
  std::reverse(clockwise.faces[2].begin(), clockwise.faces[2].end());
  expect_rejected(clockwise, "counter-clockwise");
  talus::ShapeCoreInput dent = cube_core(1, 0.1);
  dent.vertices[7] = {0.3, 0.3, 0.3};  // pushed in: faces no longer planar
  expect_rejected(dent, "coplanar");
  talus::ShapeCoreInput missing_edge = cube_core(1, 0.1);
  missing_edge.edges.pop_back();
  expect_rejected(missing_edge, "not in the edge list");
  talus::ShapeCoreInput open_surface = cube_core(1, 0.1);
  open_surface.faces.pop_back();
  expect_rejected(open_surface, "closed");
  talus::ShapeCoreInput flat = cube_core(1, 0.1);
  flat.sphero_radius = 0;
  expect_rejected(flat, "sphero_radius");
  talus::ShapeCoreInput loose;
  loose.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  loose.sphero_radius = 0.1;
  expect_rejected(loose, "without faces");
  talus::ShapeCoreInput bad_index = cube_core(1, 0.1);
  bad_index.faces[0][1] = 42;
  expect_rejected(bad_index, "out of range");
  EXPECT_THROW(talus::build_shape_table({}), std::invalid_argument);
}

}  // namespace
