#pragma once
// Every grain's core vertices and face normals in the world frame at this
// step's poses, and the poses the narrow phase reads them through.
#include <kernels/feature_pairs.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/state.hpp>

#include <string>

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
// [face_slot(i), face_slot(i + 1)), in its shape's order; vertex_owner and
// face_owner name the grain of each slot.
struct WorldFrameCache {
  DeviceView<int*> vertex_slot;  // grain count + 1
  DeviceView<int*> face_slot;    // grain count + 1
  DeviceView<int*> vertex_owner;  // per vertex slot
  DeviceView<int*> face_owner;    // per face slot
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

// owner(slot) = the grain whose slot range [slot(i), slot(i + 1)) holds it.
inline DeviceView<int*> slot_owners(const DeviceView<int*>& slot, const int grains, const int slots,
                                    const char* label) {
  DeviceView<int*> owner(std::string(label), slots);
  Kokkos::parallel_for(
      "talus::polyhedral::world_frame::slot_owners", Kokkos::RangePolicy<ExecSpace>(0, grains),
      KOKKOS_LAMBDA(const int i) {
        for (int k = slot(i); k < slot(i + 1); ++k) owner(k) = i;
      });
  return owner;
}

inline WorldFrameCache make_world_frame_cache(const GrainState& s, const ShapeTable& t) {
  WorldFrameCache c;
  c.vertex_slot = DeviceView<int*>("world_vertex_slot", s.count + 1);
  c.face_slot = DeviceView<int*>("world_face_slot", s.count + 1);
  const int vertices = grain_feature_slots(s, t.vertex_begin, c.vertex_slot);
  const int faces = grain_feature_slots(s, t.face_begin, c.face_slot);
  c.vertices = DeviceView<Vec3*>("world_vertices", vertices);
  c.normals = DeviceView<Vec3*>("world_face_normals", faces);
  c.vertex_owner = slot_owners(c.vertex_slot, s.count, vertices, "world_vertex_owner");
  c.face_owner = slot_owners(c.face_slot, s.count, faces, "world_face_owner");
  return c;
}

// The cache at the poses of s: the same expressions as narrow::world_vertex
// and world_face_normal without a cache. A thread per slot (vertices, then
// normals), so that neighbouring threads write neighbouring slots.
inline void refresh_world_frame(const GrainState& s, const ShapeTable& t, const WorldFrameCache& c) {
  const GrainState st = s;
  const ShapeTable table = t;
  const WorldFrameCache cache = c;
  const int vertices = static_cast<int>(c.vertices.extent(0));
  const int slots = vertices + static_cast<int>(c.normals.extent(0));
  Kokkos::parallel_for(
      "talus::polyhedral::world_frame::refresh", Kokkos::RangePolicy<ExecSpace>(0, slots), KOKKOS_LAMBDA(const int k) {
        if (k < vertices) {
          const int i = cache.vertex_owner(k);
          const int v = table.vertex_begin(st.shape_id(i)) + (k - cache.vertex_slot(i));
          cache.vertices(k) = st.position(i) + rotate(st.orientation(i), table.vertices(v));
        } else {
          const int f = k - vertices;
          const int i = cache.face_owner(f);
          cache.normals(f) = rotate(st.orientation(i), table.face_normal(table.face_begin(st.shape_id(i)) + (f - cache.face_slot(i))));
        }
      });
}

}  // namespace polyhedral
}  // namespace talus
