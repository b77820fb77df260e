#pragma once
// Every grain's core vertices and face normals in the world frame at this
// step's poses, and the poses the narrow phase reads them through.
#include <kernels/feature_pairs.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/state.hpp>

namespace talus {

// A grain's pose without the cache: each access rotates the body-frame value.
// `image`: the pair's periodic image shift of this grain (zero: the grain itself).
KOKKOS_INLINE_FUNCTION GrainPose grain_pose(const GrainState& s, int i, const Vec3& image = {0, 0, 0}) {
  GrainPose g{shifted(s.position(i), image), s.orientation(i), s.shape_id(i)};
  g.image = image;
  return g;
}

// World-frame core vertices and face normals of every grain at the current
// poses: refreshed once per step (after the drift) and read by the listing,
// the feature pair evaluation and the wall contacts of that step, instead of
// rotating a body-frame vertex at every use (a V–V rule alone reads ~40).
// Grain i owns the slots [vertex_slot(i), vertex_slot(i + 1)) and
// [face_slot(i), face_slot(i + 1)), in its shape's order.
struct WorldFrameCache {
  DeviceView<int*> vertex_slot;  // grain count + 1
  DeviceView<int*> face_slot;    // grain count + 1
  DeviceView<Vec3*> vertices;
  DeviceView<Vec3*> normals;
};

KOKKOS_INLINE_FUNCTION GrainPose cached_pose(const GrainState& s, const ShapeTable& t, const WorldFrameCache& c,
                                             int i, const Vec3& image = {0, 0, 0}) {
  GrainPose g{shifted(s.position(i), image), s.orientation(i), s.shape_id(i)};
  g.image = image;
  g.world_vertices = c.vertices.data();
  g.vertex_shift = c.vertex_slot(i) - t.vertex_begin(g.shape);
  g.world_normals = c.normals.data();
  g.face_shift = c.face_slot(i) - t.face_begin(g.shape);
  return g;
}

namespace polyhedral {

// First slot of each grain's features (prefix sum over the grains of
// begin(shape + 1) - begin(shape), begin = a shape table's vertex_begin or
// face_begin) into slot(0..count); returns the number of slots.
inline int grain_feature_slots(const GrainState& s, const DeviceView<int*>& begin, const DeviceView<int*>& slot) {
  auto shape = s.shape_id;
  DeviceView<int*> counts("grain_feature_count", s.count + 1);
  Kokkos::parallel_for(
      "talus::polyhedral::world_frame::count_slots", Kokkos::RangePolicy<ExecSpace>(0, s.count),
      KOKKOS_LAMBDA(const int i) { counts(i) = begin(shape(i) + 1) - begin(shape(i)); });
  return detail::exclusive_scan(counts, slot, s.count);
}

inline WorldFrameCache make_world_frame_cache(const GrainState& s, const ShapeTable& t) {
  WorldFrameCache c;
  c.vertex_slot = DeviceView<int*>("world_vertex_slot", s.count + 1);
  c.face_slot = DeviceView<int*>("world_face_slot", s.count + 1);
  c.vertices = DeviceView<Vec3*>("world_vertices", grain_feature_slots(s, t.vertex_begin, c.vertex_slot));
  c.normals = DeviceView<Vec3*>("world_face_normals", grain_feature_slots(s, t.face_begin, c.face_slot));
  return c;
}

// The cache at the poses of s: the same expressions as narrow::world_vertex
// and world_face_normal without a cache.
inline void refresh_world_frame(const GrainState& s, const ShapeTable& t, const WorldFrameCache& c) {
  const GrainState st = s;
  const ShapeTable table = t;
  const WorldFrameCache cache = c;
  Kokkos::parallel_for(
      "talus::polyhedral::world_frame::refresh", Kokkos::RangePolicy<ExecSpace>(0, s.count), KOKKOS_LAMBDA(const int i) {
        const int sh = st.shape_id(i);
        const Vec3 x = st.position(i);
        const Quat q = st.orientation(i);
        int out = cache.vertex_slot(i);
        for (int v = table.vertex_begin(sh); v < table.vertex_begin(sh + 1); ++v)
          cache.vertices(out++) = x + rotate(q, table.vertices(v));
        out = cache.face_slot(i);
        for (int f = table.face_begin(sh); f < table.face_begin(sh + 1); ++f)
          cache.normals(out++) = rotate(q, table.face_normal(f));
      });
}

}  // namespace polyhedral
}  // namespace talus
