#pragma once
// The sphero-polyhedral shape family: PolyhedronFamily names the contact model
// PolyhedralContacts<Physics> that Step<PhysicsPolicy<..., PolyhedronFamily>>
// runs over the same state, binning, candidate pair list, per-grain gather
// and integration as spheres (kernels/step.hpp).
//
// Data, all on the device:
//   feature pairs   for each candidate grain pair k (pair list slot), its
//                   feature pairs (feature_pairs.hpp) in the slots
//                   [offset(k), offset(k + 1)), listed in three passes: count
//                   per grain pair, exclusive scan, fill in the fixed listing
//                   order (ids ascending within a grain pair).
//   history         per listed feature pair (only with friction): tangential
//                   displacement xi, whether it touched at the last step, and
//                   its last contact point (for the hand-over below).
//   clearance       per listed feature pair: how far its grains may still
//                   move before it can touch (the skip below).
//   wall history    per (grain, core vertex, wall), only with walls+friction.
//
// Evaluation, each step: (1) the world-frame cache of core vertices and face
// normals; (2) the geometry pass computes each listed feature pair's contact
// geometry, or skips it (overlap 0) while its clearance proves it cannot
// touch; (3) PairEvaluation does the hand-over, applies the shared contact
// law (contact_law.hpp) with each touching feature pair's history, and sums
// forces and torques into the grain pair's PairForce record. On CPUs a thread
// per grain pair does (2) and (3) in list order; on GPUs (GrainPairParallelism)
// a team per grain pair puts the entries to evaluate exactly onto a list,
// (2) evaluates it one entry per thread, and in (3) a thread per grain pair
// walks only the pair's entries on it, in list order: the same sums in the
// same order, bitwise the CPU's run. Grains gather their records in
// step.hpp; wall contacts (one per core vertex within r of the plane) are
// evaluated inside that gather, per grain, in vertex order. No floating-point
// atomics: a run is bitwise repeatable on one backend and thread count.
//
// Listing and its validity. Feature pairs are listed within r_i + r_j + margin
// (exact distance between the closed features, feature_pairs.hpp). Since the
// listing, a core vertex b (body frame, |b| <= core_radius) of grain i has
// moved by at most
//     u_i = |x_i - x_i0| + |R_i b - R_i0 b| <= |x_i - x_i0| + 2 sin(theta_i / 2) core_radius_i,
// theta_i the rotation angle of q_i q_i0^*; 2 sin(theta/2) = 2 |vec(q_i q_i0^*)|
// exactly (no trigonometry, sign-independent), and it is <= theta_i: the bound
// "displacement + angle x radius" tightened to the chord. Every point of a
// core feature moves at most as far as the farthest of its vertices (features
// are convex hulls of their vertices), so a feature distance changes by at
// most u_i + u_j: the list holds every touching feature pair while
// max_i u_i <= margin / 2. Each step checks that bound (one reduction) and
// relists the feature pairs of the current grain pairs when it is exceeded;
// rotation alone thus triggers a relisting. A rebuild of the candidate grain
// pairs (translation beyond skin / 2, step.hpp) always relists too. The
// candidate grain pairs themselves need no rotation test: bounding spheres are
// centred on the centre of mass, which rotation does not move.
//
// The skip. The same bound, summed over the steps since the listing, gives a
// path length P_i = sum over steps of (|x_i(n+1) - x_i(n)| + chord(q_i(n+1),
// q_i(n)) core_radius_i) that no core point of grain i has outrun since the
// listing, and that is additive: from any earlier step n0, points moved at
// most P_i - P_i(n0). An entry evaluated exactly at step n0 with closed-
// feature distance s0 stores its clearance s0 - (r_i + r_j) + P_i(n0) +
// P_j(n0) (at the listing P = 0 and s0 is the listing distance); while
// P_i + P_j stays below it the entry is at least r_i + r_j apart, so it has no
// overlap and is skipped. An entry that is evaluated stores its new clearance,
// so an entry far from contact is skipped for many steps after each exact
// evaluation, not only right after the listing. (A roundoff slack of 1e-9 of
// the core radii is taken off the clearance.) The skip only omits work: with
// or without it, the contacts and every bit of a run are the same.
//
// History across relistings: a feature pair listed again (same grain pair
// (i, j), same stable feature pair id) keeps xi, its touching flag and its
// last contact point; a new one starts at zero. A feature pair that left the
// list was farther apart than r_i + r_j, so not touching.
//
// Hand-over between feature pairs of one grain pair (with friction). When, at
// one step, a feature pair starts touching (touching now, not at the last
// step) while other feature pairs of the same grain pair stop touching, each
// starting pair, in list order, takes the history xi of the stopping pair
// whose last contact point is nearest to its own new contact point (ties:
// the first in list order); each stopping pair hands over at most once. The
// contact law then projects the inherited xi onto the new tangent plane and
// applies the Coulomb cap, as for any step. A stopping pair that no starting
// pair takes forgets its history (its spring energy is counted as friction
// loss). This is the case of a grain rolling over an edge: the vertex-face
// contacts of the face it leaves end as the edge-edge or vertex-face
// contacts of the face it rolls onto begin, at nearby points.
//
// Capacity: the feature pair buffer has a fixed size; a listing that needs
// more is an error whose message states the size needed (nothing is dropped).
#include <kernels/contact_history.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/energy.hpp>
#include <kernels/engine_state.hpp>
#include <kernels/feature_pairs.hpp>
#include <kernels/materials.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/plane_wall.hpp>
#include <kernels/polyhedral_contact.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/sphere_contact.hpp>
#include <kernels/state.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus {

// How the evaluation passes spread the entries of a grain pair over threads.
enum class GrainPairParallelism {
  ThreadPerPair,  // one thread walks a grain pair's entries in list order (CPUs)
  TeamPerPair,    // a team per grain pair lists the exact evaluations, one per thread (GPUs)
};

// The backend's choice: teams where the memory is not the host's (a GPU).
inline GrainPairParallelism default_grain_pair_parallelism() {
  return Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible ? GrainPairParallelism::ThreadPerPair
                                                                            : GrainPairParallelism::TeamPerPair;
}

// Lanes of an ExactEvaluationScan team: a warp on a GPU, one thread on a CPU
// (where the team path runs only to be tested).
inline int grain_pair_lanes() { return Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible ? 1 : 32; }

// What the polyhedral contact model needs beyond the step's arguments: the
// shapes of the grains (indexed by GrainState::shape_id), the size of the
// feature pair buffer and the listing margin (DESIGN.md's 2 alpha).
struct PolyhedralSetup {
  ShapeTable shapes;
  int feature_pair_capacity = 0;
  Real margin = 0;
  bool skip_by_clearance = true;  // the geometry pass's skip; off only to test that it changes nothing
  GrainPairParallelism parallelism = default_grain_pair_parallelism();  // the other one only to test it
};

namespace detail {
// The Step constructor builds its Contacts from (state, pair capacity, walls)
// only; the polyhedral setup reaches the constructor through this pointer,
// set for the duration of the construction by PolyhedralSetupScope. It is
// read once, in the constructor; nothing else depends on it.
inline thread_local const PolyhedralSetup* pending_polyhedral_setup = nullptr;
}  // namespace detail

// Makes `setup` available to the PolyhedralContacts constructed while the
// scope lives (construct Step<...PolyhedronFamily> inside it).
class PolyhedralSetupScope {
 public:
  explicit PolyhedralSetupScope(const PolyhedralSetup& setup) : previous_(detail::pending_polyhedral_setup) {
    detail::pending_polyhedral_setup = &setup;
  }
  ~PolyhedralSetupScope() { detail::pending_polyhedral_setup = previous_; }
  PolyhedralSetupScope(const PolyhedralSetupScope&) = delete;
  PolyhedralSetupScope& operator=(const PolyhedralSetupScope&) = delete;

 private:
  const PolyhedralSetup* previous_;
};

// Feature pairs of the candidate grain pairs of one pair list, with their
// history. Two of these alternate: a relisting fills the other from this one.
struct FeaturePairList {
  int capacity = 0;
  int count = 0;
  DeviceView<int*> offset;                // pair capacity + 1
  DeviceView<FeaturePairId*> id;          // capacity
  DeviceView<int*> pair_of;               // capacity: the candidate grain pair (pair list slot) of each entry
  DeviceView<Real*> clearance;            // capacity: skip while P_i + P_j < clearance (the header)
  DeviceView<Real*> pair_clearance;       // pair capacity: skip the whole grain pair while P_i + P_j < it
  DeviceView<Vec3*> xi;                   // capacity (friction only)
  DeviceView<std::uint8_t*> touching;     // capacity (friction only): touched at the last step
  DeviceView<Vec3*> last_point;           // capacity (friction only): contact point at the last step

  FeaturePairList() = default;
  FeaturePairList(int pair_capacity, int feature_capacity, bool with_history)
      : capacity(feature_capacity), offset("feature_pair_offset", pair_capacity + 1), id("feature_pair_id", feature_capacity),
        pair_of("feature_pair_grain_pair", feature_capacity), clearance("feature_pair_clearance", feature_capacity),
        pair_clearance("feature_pair_pair_clearance", pair_capacity) {
    if (with_history) {
      xi = DeviceView<Vec3*>("feature_pair_xi", feature_capacity);
      touching = DeviceView<std::uint8_t*>("feature_pair_touching", feature_capacity);
      last_point = DeviceView<Vec3*>("feature_pair_last_point", feature_capacity);
    }
  }
};

KOKKOS_INLINE_FUNCTION GrainPose grain_pose(const GrainState& s, int i) {
  return GrainPose{s.position(i), s.orientation(i), s.shape_id(i)};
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
                                             int i) {
  GrainPose g{s.position(i), s.orientation(i), s.shape_id(i)};
  g.world_vertices = c.vertices.data();
  g.vertex_shift = c.vertex_slot(i) - t.vertex_begin(g.shape);
  g.world_normals = c.normals.data();
  g.face_shift = c.face_slot(i) - t.face_begin(g.shape);
  return g;
}

// Is world point p inside (or on) the core of grain g: behind every face plane?
// Point and segment cores have no faces and contain no outside point.
KOKKOS_INLINE_FUNCTION bool inside_core(const ShapeTable& t, const GrainPose& g, const Vec3& p) {
  const int f0 = t.face_begin(g.shape), f1 = t.face_begin(g.shape + 1);
  if (f0 == f1) return false;
  const Vec3 b = rotate_inverse(g.orientation, p - g.position);
  for (int f = f0; f < f1; ++f)
    if (dot(t.face_normal(f), b) > t.face_offset(f)) return false;
  return true;
}

// Contact geometry of one listed feature pair; overlap <= 0 where the pair
// does not own a contact (its exclusive rule fails) or does not touch.
//
// A negative core distance (the feature of j behind the feature of i along
// n) is a contact only where the cores really interpenetrate there: one of
// the two closest points lies inside the other grain's core. Without this
// test a vertex just outside a slanted side face of a Voronoi core, but
// behind the plane of a neighbouring face whose inward prism it lies in
// (within face_depth / 2), is taken as a contact of overlap ~ r_i + r_j + |d|
// (seen in Voronoi piles as overlaps of half a grain size).
// `separation` receives the distance between the closed features.
KOKKOS_INLINE_FUNCTION PolyhedralContactGeometry feature_pair_contact(const ShapeTable& t, const GrainPose& gi,
                                                                      const GrainPose& gj, FeaturePairId id,
                                                                      Real& separation) {
  const FeaturePairGeometry g = evaluate_feature_pair(t, gi, gj, id);
  separation = g.separation;
  PolyhedralContactGeometry c =
      polyhedral_contact_geometry(g.contact, t.sphero_radius(gi.shape), t.sphero_radius(gj.shape));
  bool owns = g.contact.valid;
  if (owns && g.contact.distance < Real(0))
    owns = inside_core(t, gj, g.contact.p_i) || inside_core(t, gi, g.contact.p_j);
  if (!owns) c.overlap = 0;
  return c;
}

KOKKOS_INLINE_FUNCTION PolyhedralContactGeometry feature_pair_contact(const ShapeTable& t, const GrainPose& gi,
                                                                      const GrainPose& gj, FeaturePairId id) {
  Real separation;
  return feature_pair_contact(t, gi, gj, id, separation);
}

// Velocity of the material point at `arm` from a grain's centre, extrapolated
// by dt_ahead with the last step's accelerations (contact force and torque,
// gravity; Euler's equations as in integrate.hpp). dt_ahead = 0 gives the
// present velocity.
KOKKOS_INLINE_FUNCTION Vec3 predicted_point_velocity(const Vec3& v, const Vec3& w_body, const Quat& q,
                                                     const Vec3& inertia, const Real m, const Vec3& force,
                                                     const Vec3& torque_world, const Vec3& gravity, const Vec3& arm,
                                                     const Real dt_ahead) {
  const Vec3 tb = rotate_inverse(q, torque_world);
  const Vec3 iw{inertia.x * w_body.x, inertia.y * w_body.y, inertia.z * w_body.z};
  const Vec3 rhs = tb - cross(w_body, iw);
  const Vec3 w_ahead = w_body + dt_ahead * Vec3{rhs.x / inertia.x, rhs.y / inertia.y, rhs.z / inertia.z};
  return v + dt_ahead * (force / m + gravity) + cross(rotate(q, w_ahead), arm);
}

// 2 |vec(q q0^*)| = 2 sin(theta / 2): the chord a unit arm sweeps rotating by
// the angle theta between the orientations q0 and q.
KOKKOS_INLINE_FUNCTION Real rotation_chord(const Quat& q, const Quat& q0) {
  const Quat d = q * conjugate(q0);
  return Real(2) * compat::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
}

namespace polyhedral {

// Every grain's shape id must index the shape table.
inline void check_shape_ids(const GrainState& s, const ShapeTable& t) {
  auto shape = s.shape_id;
  const int n_shapes = t.shape_count;
  int bad = -1;
  Kokkos::parallel_reduce(
      "talus::check_shape_ids", Kokkos::RangePolicy<ExecSpace>(0, s.count),
      KOKKOS_LAMBDA(const int i, int& b) {
        if ((shape(i) < 0 || shape(i) >= n_shapes) && i > b) b = i;
      },
      Kokkos::Max<int>(bad));
  if (bad >= 0)
    throw std::invalid_argument("PolyhedralContacts: grain " + std::to_string(bad) + " has a shape id outside [0, " +
                                std::to_string(n_shapes) + ") of the shape table");
}

// First slot of each grain's features (prefix sum over the grains of
// begin(shape + 1) - begin(shape), begin = a shape table's vertex_begin or
// face_begin) into slot(0..count); returns the number of slots.
inline int grain_feature_slots(const GrainState& s, const DeviceView<int*>& begin, const DeviceView<int*>& slot) {
  auto shape = s.shape_id;
  DeviceView<int*> counts("grain_feature_count", s.count + 1);
  Kokkos::parallel_for(
      "talus::grain_feature_count", Kokkos::RangePolicy<ExecSpace>(0, s.count),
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
      "talus::world_frame", Kokkos::RangePolicy<ExecSpace>(0, s.count), KOKKOS_LAMBDA(const int i) {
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

// Count pass: feature pairs of every candidate grain pair.
inline void count_feature_pairs_per_pair(const GrainState& s, const ShapeTable& t, const WorldFrameCache& c,
                                         const PairList& list, Real margin, const DeviceView<int*>& counts) {
  auto first = list.first;
  auto second = list.second;
  const GrainState st = s;
  const ShapeTable table = t;
  const WorldFrameCache cache = c;
  Kokkos::parallel_for(
      "talus::feature_pair_count", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count), KOKKOS_LAMBDA(const int k) {
        counts(k) = count_feature_pairs(table, cached_pose(st, table, cache, first(k)),
                                        cached_pose(st, table, cache, second(k)), margin)
                        .listed;
      });
}

// Relative slack of the skip test against roundoff in the distances.
inline constexpr Real kSkipSlack = 1e-9;

// What an entry of grains i, j must keep between its closed features to be
// skipped: r_i + r_j, plus the roundoff slack.
KOKKOS_INLINE_FUNCTION Real skip_reach(const ShapeTable& t, int shape_i, int shape_j) {
  return t.sphero_radius(shape_i) + t.sphero_radius(shape_j) +
         kSkipSlack * (t.core_radius(shape_i) + t.core_radius(shape_j));
}

// Fill visitor: id, grain pair and clearance at the listing (P = 0) of each
// entry.
struct FeaturePairListWriter {
  DeviceView<FeaturePairId*> ids;
  DeviceView<int*> pair_of;
  DeviceView<Real*> clearance;
  int pair;
  Real reach;  // skip_reach of the pair
  int next;
  KOKKOS_INLINE_FUNCTION void exact_test() {}
  KOKKOS_INLINE_FUNCTION void operator()(FeaturePairId id, const FeaturePairGeometry& g) {
    ids(next) = id;
    pair_of(next) = pair;
    clearance(next) = g.separation - reach;
    ++next;
  }
};

// Fill pass, in the listing order of feature_pairs.hpp (ids ascending).
inline void fill_feature_pairs_per_pair(const GrainState& s, const ShapeTable& t, const WorldFrameCache& c,
                                        const PairList& list, Real margin, const FeaturePairList& out) {
  auto first = list.first;
  auto second = list.second;
  auto offset = out.offset;
  auto ids = out.id;
  auto pair_of = out.pair_of;
  auto clearance = out.clearance;
  const GrainState st = s;
  const ShapeTable table = t;
  const WorldFrameCache cache = c;
  Kokkos::parallel_for(
      "talus::feature_pair_fill", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count), KOKKOS_LAMBDA(const int k) {
        const Real reach = skip_reach(table, st.shape_id(first(k)), st.shape_id(second(k)));
        FeaturePairListWriter writer{ids, pair_of, clearance, k, reach, offset(k)};
        for_each_feature_pair(table, cached_pose(st, table, cache, first(k)), cached_pose(st, table, cache, second(k)),
                              margin, writer);
      });
}

// First index in [lo, hi) of sorted v whose value is >= key.
template <class View, class Key>
KOKKOS_INLINE_FUNCTION int lower_bound(const View& v, int lo, int hi, const Key& key) {
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (v(mid) < key)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

// History of every new feature pair from the old list: same grain pair (i, j)
// (rows of both pair lists sorted by second grain) and same feature pair id
// (ids ascending within a grain pair); zero where there is none.
inline void carry_feature_history(const PairList& old_pairs, const FeaturePairList& old_features,
                                  const PairList& new_pairs, const FeaturePairList& new_features) {
  auto old_row = old_pairs.row_offset;
  auto old_second = old_pairs.second;
  auto old_offset = old_features.offset;
  auto old_id = old_features.id;
  auto old_xi = old_features.xi;
  auto old_touching = old_features.touching;
  auto old_point = old_features.last_point;
  auto new_first = new_pairs.first;
  auto new_second = new_pairs.second;
  auto new_offset = new_features.offset;
  auto new_id = new_features.id;
  auto new_xi = new_features.xi;
  auto new_touching = new_features.touching;
  auto new_point = new_features.last_point;
  const bool have_old = old_pairs.pair_count > 0 && old_features.count > 0;
  Kokkos::parallel_for(
      "talus::feature_history_carry", Kokkos::RangePolicy<ExecSpace>(0, new_pairs.pair_count),
      KOKKOS_LAMBDA(const int k) {
        int old_begin = 0, old_end = 0;
        if (have_old) {
          const int i = new_first(k), j = new_second(k);
          const int row_end = old_row(i + 1);
          const int slot = lower_bound(old_second, old_row(i), row_end, j);
          if (slot < row_end && old_second(slot) == j) {
            old_begin = old_offset(slot);
            old_end = old_offset(slot + 1);
          }
        }
        for (int m = new_offset(k); m < new_offset(k + 1); ++m) {
          const FeaturePairId id = new_id(m);
          const int o = lower_bound(old_id, old_begin, old_end, id);
          if (o < old_end && old_id(o) == id) {
            new_xi(m) = old_xi(o);
            new_touching(m) = old_touching(o);
            new_point(m) = old_point(o);
          } else {
            new_xi(m) = Vec3{0, 0, 0};
            new_touching(m) = 0;
            new_point(m) = Vec3{0, 0, 0};
          }
        }
      });
}

// Pair clearance of a grain pair that must be evaluated at the next step
// (one of its feature pairs touched at the last step: its end is evaluated).
inline constexpr Real kNeverSkip = -1e300;

// The clearance of grain pair k from its entries: the smallest, or
// kNeverSkip where an entry touched at the last step (history only); an empty
// grain pair is always skipped.
KOKKOS_INLINE_FUNCTION Real grain_pair_clearance(const FeaturePairList& f, const int k, const bool with_history) {
  Real c = 1e300;
  for (int m = f.offset(k); m < f.offset(k + 1); ++m) {
    if (with_history && f.touching(m)) return kNeverSkip;
    if (f.clearance(m) < c) c = f.clearance(m);
  }
  return c;
}

// grain_pair_clearance of every grain pair of `list`.
inline void set_pair_clearance(const PairList& list, const FeaturePairList& fp, bool with_history) {
  const FeaturePairList f = fp;
  Kokkos::parallel_for(
      "talus::feature_pair_pair_clearance", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count),
      KOKKOS_LAMBDA(const int k) { f.pair_clearance(k) = grain_pair_clearance(f, k, with_history); });
}

// Grain poses the vertex motion is measured from: the listing's (for the
// displacement bound u_i) and the last step's (for the path P_i).
struct MotionReference {
  DeviceView<Vec3*> listing_position, last_position;
  DeviceView<Quat*> listing_orientation, last_orientation;
  DeviceView<Real*> path;  // P_i since the listing
};

// Adds this step's motion to every grain's path P_i and returns max_i u_i,
// the displacement bound since the listing (see the header comment).
inline Real track_vertex_motion(const GrainState& s, const ShapeTable& t, const MotionReference& ref) {
  auto position = s.position;
  auto orientation = s.orientation;
  auto shape = s.shape_id;
  auto core_radius = t.core_radius;
  const MotionReference r = ref;
  Real result = 0;
  Kokkos::parallel_reduce(
      "talus::vertex_motion", Kokkos::RangePolicy<ExecSpace>(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& m) {
        const Vec3 x = position(i);
        const Quat q = orientation(i);
        const Real radius = core_radius(shape(i));
        r.path(i) += norm(x - r.last_position(i)) + rotation_chord(q, r.last_orientation(i)) * radius;
        r.last_position(i) = x;
        r.last_orientation(i) = q;
        const Real u = norm(x - r.listing_position(i)) + rotation_chord(q, r.listing_orientation(i)) * radius;
        if (u > m) m = u;
      },
      Kokkos::Max<Real>(result));
  return result;
}

// The current poses become the reference of a new listing (P = 0).
inline void reset_motion_reference(const GrainState& s, const MotionReference& ref) {
  Kokkos::deep_copy(ref.listing_position, s.position);
  Kokkos::deep_copy(ref.listing_orientation, s.orientation);
  Kokkos::deep_copy(ref.last_position, s.position);
  Kokkos::deep_copy(ref.last_orientation, s.orientation);
  Kokkos::deep_copy(ref.path, Real(0));
}

using TeamMember = Kokkos::TeamPolicy<ExecSpace>::member_type;

// The list of exact evaluations of a step (team per grain pair): entries in
// entry(0 .. count), grain pair k's in the block [begin(k), begin(k) +
// size(k)), and the smallest clearance of k's entries off the list.
struct ExactEvaluations {
  DeviceView<int*> entry;           // feature pair capacity
  DeviceView<int> count;
  DeviceView<int*> begin, size;     // pair capacity
  DeviceView<Real*> rest_clearance; // pair capacity
};

// Is entry m proven apart (no overlap) by its clearance, while its grains
// have moved P_i + P_j = `moved` (the header)?
KOKKOS_INLINE_FUNCTION bool proven_apart(const FeaturePairList& fp, const int m, const Real moved, const bool skip) {
  return skip && moved < fp.clearance(m);
}

// The exact evaluation of entry m: its contact geometry (written only where
// it touches), its touch flag and its new clearance. (The skip's bound does
// not cover cores interpenetrating deeper than r_i + r_j, where a V–F or E–E
// contact of negative core distance d has separation |d|: an overlap above
// twice the sphero-radius, far outside the model; the step's overlap
// diagnostics report it long before.)
KOKKOS_INLINE_FUNCTION void evaluate_entry(const ShapeTable& t, const GrainPose& gi, const GrainPose& gj,
                                           const Real reach, const Real moved, const int m, const FeaturePairList& fp,
                                           const DeviceView<std::uint8_t*>& touches,
                                           const DeviceView<PolyhedralContactGeometry*>& geometry) {
  Real separation;
  const PolyhedralContactGeometry g = feature_pair_contact(t, gi, gj, fp.id(m), separation);
  touches(m) = g.overlap > 0;
  if (g.overlap > 0) geometry(m) = g;
  fp.clearance(m) = separation - reach + moved;
}

// The geometry pass, thread per grain pair (CPUs): a thread walks the
// entries of its grain pair in order. A grain pair whose pair clearance
// proves every entry apart is skipped whole (no entry is read; PairEvaluation
// skips it too); an entry proven apart is not touching; every other entry is
// evaluated exactly.
struct FeaturePairGeometryPerPair {
  ShapeTable t;
  GrainState s;
  WorldFrameCache cache;
  DeviceView<int*> first, second;
  FeaturePairList fp;
  DeviceView<Real*> path;                           // P_i
  DeviceView<std::uint8_t*> touches;               // every entry of a pair not skipped whole: overlap > 0
  DeviceView<PolyhedralContactGeometry*> geometry;  // entries with overlap > 0 only
  bool skip;

  // Counts the exact evaluations into `exact`.
  KOKKOS_INLINE_FUNCTION void operator()(const int k, int& exact) const {
    const int i = first(k), j = second(k);
    const Real moved = path(i) + path(j);
    if (skip && moved < fp.pair_clearance(k)) return;
    const GrainPose gi = cached_pose(s, t, cache, i), gj = cached_pose(s, t, cache, j);
    const Real reach = skip_reach(t, gi.shape, gj.shape);
    for (int m = fp.offset(k); m < fp.offset(k + 1); ++m) {
      if (proven_apart(fp, m, moved, skip)) {
        touches(m) = 0;
      } else {
        evaluate_entry(t, gi, gj, reach, moved, m, fp, touches, geometry);
        ++exact;
      }
    }
  }
};

// The geometry pass, team per grain pair (GPUs), in two kernels, so that the
// exact evaluations, a few per cent of the entries, keep every lane busy
// instead of one lane of a warp that walks a grain pair.
//
// ExactEvaluationScan: one team per grain pair, its lanes over the pair's
// entries (consecutive lanes, consecutive entries: coalesced loads). Skips as
// FeaturePairGeometryPerPair, and puts every entry not proven apart onto the
// list of exact evaluations: the pair's entries take consecutive slots, in
// list order, from exact_begin(k) (where the pair's block lies depends on the
// order in which teams run, which changes no result), and so does every
// entry that touched at the last step (its end is evaluated; such an entry
// is proven apart only right after a listing, whose distance may already
// exceed r_i + r_j: else a touching entry's clearance is below its P_i +
// P_j). So every entry that touches now or touched at the last step is on
// the list: PairEvaluation walks only the pair's block, and needs of the
// entries off it only their smallest clearance, rest_clearance(k).
struct ExactEvaluationScan {
  DeviceView<int*> first, second;
  FeaturePairList fp;
  DeviceView<Real*> path;              // P_i
  DeviceView<std::uint8_t*> touches;  // entries of a pair not skipped whole: 0 here, set by the exact pass
  ExactEvaluations exact;
  bool skip;
  bool with_history;  // friction: fp.touching exists

  KOKKOS_INLINE_FUNCTION bool listed(const int m, const Real moved) const {
    return !proven_apart(fp, m, moved, skip) || (with_history && fp.touching(m));
  }

  KOKKOS_INLINE_FUNCTION void operator()(const TeamMember& team) const {
    const int k = team.league_rank();
    const Real moved = path(first(k)) + path(second(k));
    if (skip && moved < fp.pair_clearance(k)) return;
    const int begin = fp.offset(k), end = fp.offset(k + 1);
    int needed = 0;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, begin, end),
        [&](const int m, int& n) {
          touches(m) = 0;
          if (listed(m, moved)) ++n;
        },
        needed);
    Real rest = 0;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, begin, end),
        [&](const int m, Real& lowest) {
          if (!listed(m, moved) && fp.clearance(m) < lowest) lowest = fp.clearance(m);
        },
        Kokkos::Min<Real>(rest));
    int base = 0;
    Kokkos::single(
        Kokkos::PerTeam(team),
        [&](int& b) {
          b = needed > 0 ? Kokkos::atomic_fetch_add(&exact.count(), needed) : 0;
          exact.begin(k) = b;
          exact.size(k) = needed;
          exact.rest_clearance(k) = rest < Real(1e300) ? rest : Real(1e300);
        },
        base);
    if (needed == 0) return;
    Kokkos::parallel_scan(Kokkos::TeamThreadRange(team, begin, end), [&](const int m, int& slot, const bool final) {
      if (!listed(m, moved)) return;
      if (final) exact.entry(base + slot) = m;
      ++slot;
    });
  }
};

// ExactFeaturePairGeometry: one thread per entry on the scan's list.
struct ExactFeaturePairGeometry {
  ShapeTable t;
  GrainState s;
  WorldFrameCache cache;
  DeviceView<int*> first, second;
  FeaturePairList fp;
  DeviceView<Real*> path;
  DeviceView<std::uint8_t*> touches;
  DeviceView<PolyhedralContactGeometry*> geometry;
  DeviceView<int*> entry;  // ExactEvaluations::entry

  KOKKOS_INLINE_FUNCTION void operator()(const int w) const {
    const int m = entry(w);
    const int k = fp.pair_of(m);
    const int i = first(k), j = second(k);
    const GrainPose gi = cached_pose(s, t, cache, i), gj = cached_pose(s, t, cache, j);
    evaluate_entry(t, gi, gj, skip_reach(t, gi.shape, gj.shape), path(i) + path(j), m, fp, touches, geometry);
  }
};

// The entries PairEvaluation walks for grain pair k, in list order:
// AllEntries every listed one (thread per grain pair); ExactEntries the
// pair's block of the exact list, which holds every entry that touches now
// or touched at the last step (the others add no force and end nothing, so
// both walks give the same sums in the same order: bitwise the same run).
struct AllEntries {
  FeaturePairList fp;
  KOKKOS_INLINE_FUNCTION int begin(const int k) const { return fp.offset(k); }
  KOKKOS_INLINE_FUNCTION int end(const int k) const { return fp.offset(k + 1); }
  KOKKOS_INLINE_FUNCTION int entry(const int n) const { return n; }
  // grain_pair_clearance, over every entry.
  KOKKOS_INLINE_FUNCTION Real pair_clearance(const int k, const bool with_history) const {
    return grain_pair_clearance(fp, k, with_history);
  }
};

struct ExactEntries {
  FeaturePairList fp;
  ExactEvaluations exact;
  KOKKOS_INLINE_FUNCTION int begin(const int k) const { return exact.begin(k); }
  KOKKOS_INLINE_FUNCTION int end(const int k) const { return exact.begin(k) + exact.size(k); }
  KOKKOS_INLINE_FUNCTION int entry(const int n) const { return exact.entry(n); }
  // grain_pair_clearance: the entries off the list kept their clearances
  // and touch neither now nor at the last step.
  KOKKOS_INLINE_FUNCTION Real pair_clearance(const int k, const bool with_history) const {
    Real c = exact.rest_clearance(k);
    for (int n = begin(k); n < end(k); ++n) {
      const int m = entry(n);
      if (with_history && fp.touching(m)) return kNeverSkip;
      if (fp.clearance(m) < c) c = fp.clearance(m);
    }
    return c;
  }
};

// The per-grain-pair evaluation, one thread per candidate grain pair: the
// hand-over, the contact law and the sums, in list order, of the grain pair's
// force record, over the entries of `Entries`.
template <class Physics, class Entries>
struct PairEvaluation {
  static constexpr bool friction = Physics::friction;
  static constexpr bool damping = Physics::damping;
  static constexpr bool energy = Physics::track_energy;

  ShapeTable t;
  GrainState s;
  DeviceView<int*> first, second;
  DeviceView<PairLaw**> laws;
  FeaturePairList fp;
  DeviceView<std::uint8_t*> touches;               // this step's overlap > 0, per listed feature pair
  DeviceView<PolyhedralContactGeometry*> geometry;  // this step's, where it touches
  DeviceView<PairForce*> forces;
  DeviceView<ContactDissipation*> lost_view;
  Real history_dt, prediction_dt;
  DeviceView<Real*> path;  // P_i
  bool skip;
  Entries entries;

  // Hands over history among the entries of grain pair k at this step (see
  // the header).
  KOKKOS_INLINE_FUNCTION void hand_over(const int k) const {
    const int begin = entries.begin(k), end = entries.end(k);
    for (int a = begin; a < end; ++a) {
      const int m = entries.entry(a);
      if (!touches(m) || fp.touching(m)) continue;  // not starting
      const Vec3 p = geometry(m).point;
      int best = -1;
      Real best_d2 = 0;
      for (int b = begin; b < end; ++b) {
        const int o = entries.entry(b);
        if (!fp.touching(o) || touches(o)) continue;  // not stopping (or already handed over)
        const Real d2 = norm2(fp.last_point(o) - p);
        if (best < 0 || d2 < best_d2) {
          best = o;
          best_d2 = d2;
        }
      }
      if (best < 0) return;  // every stopping pair has handed over
      fp.xi(m) = fp.xi(best);
      fp.xi(best) = Vec3{0, 0, 0};
      fp.touching(best) = 0;
    }
  }

  KOKKOS_INLINE_FUNCTION void operator()(const int k) const {
    const int i = first(k), j = second(k);
    if (skip && path(i) + path(j) < fp.pair_clearance(k)) {
      // Every feature pair is apart and none touched at the last step (the
      // pair clearance, set_pair_clearance): no force, nothing ends.
      forces(k) = PairForce{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
      if constexpr (energy) lost_view(k) = ContactDissipation{0, 0};
      return;
    }
    const GrainPose gi = grain_pose(s, i), gj = grain_pose(s, j);
    const int begin = entries.begin(k), end = entries.end(k);
    const PairLaw law = laws(s.material_id(i), s.material_id(j));
    const Real mi = s.mass(i), mj = s.mass(j);
    const Real m_red = reduced_mass(mi, mj);
    const Vec3 vi = s.velocity(i), vj = s.velocity(j);
    const Vec3 wbi = s.angular_velocity(i), wbj = s.angular_velocity(j);
    const Vec3 wi = rotate(gi.orientation, wbi), wj = rotate(gj.orientation, wbj);
    ContactDissipation lost{0, 0};
    PairForce rec{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};

    if constexpr (friction) {
      // The geometry pass ran first, so that starting contacts can inherit
      // the history of stopping ones before any force is computed.
      bool starting = false, stopping = false;
      for (int a = begin; a < end && !(starting && stopping); ++a) {
        const int m = entries.entry(a);
        const bool now = touches(m);
        if (now && !fp.touching(m)) starting = true;
        if (!now && fp.touching(m)) stopping = true;
      }
      if (starting && stopping) hand_over(k);
    }

    for (int a = begin; a < end; ++a) {
      const int m = entries.entry(a);
      if (!touches(m)) {
        // Not touching: only a contact that touched at the last step ends.
        if constexpr (friction) {
          if (fp.touching(m)) {
            Vec3 xi = fp.xi(m);
            end_contact<friction, energy>(law, xi, lost);
            fp.xi(m) = xi;
            fp.touching(m) = 0;
          }
        }
        continue;
      }
      const PolyhedralContactGeometry c = geometry(m);
      Vec3 xi{0, 0, 0};
      if constexpr (friction) xi = fp.xi(m);
      const Vec3 arm_i = c.point - gi.position, arm_j = c.point - gj.position;
      const Vec3 v_rel = (vj + cross(wj, arm_j)) - (vi + cross(wi, arm_i));
      Real vn_predicted = 0;
      if constexpr (damping) {
        // Gravity acts on both grains alike and cancels in the relative velocity.
        const Vec3 zero{0, 0, 0};
        const Vec3 vpi = predicted_point_velocity(vi, wbi, gi.orientation, s.principal_inertia(i), mi, s.force(i),
                                                  s.torque(i), zero, arm_i, prediction_dt);
        const Vec3 vpj = predicted_point_velocity(vj, wbj, gj.orientation, s.principal_inertia(j), mj, s.force(j),
                                                  s.torque(j), zero, arm_j, prediction_dt);
        vn_predicted = dot(vpj - vpi, c.normal);
      }
      const Vec3 f = contact_force<friction, damping, energy>(law, m_red, c.normal, c.overlap, v_rel, vn_predicted,
                                                              history_dt, xi, lost);
      rec.force_on_second += f;
      rec.torque_on_first += cross(arm_i, -f);
      rec.torque_on_second += cross(arm_j, f);
      if constexpr (friction) {
        fp.touching(m) = 1;
        fp.last_point(m) = c.point;
        fp.xi(m) = xi;
      }
    }
    forces(k) = rec;
    if constexpr (energy) lost_view(k) = lost;
    // The pair clearance for the next step (the geometry pass renewed the
    // entries' clearances, this pass the touching flags).
    fp.pair_clearance(k) = entries.pair_clearance(k, friction);
  }
};

// Elastic energy, touching grain pairs and largest overlap over the feature
// pairs of a list (diagnostics).
struct PairMeasure {
  Real elastic = 0;
  Real max_overlap = 0;
  int touching_pairs = 0;
  int touching_feature_pairs = 0;
};

template <bool Friction>
PairMeasure measure_feature_pairs(const GrainState& s, const ShapeTable& t, const WorldFrameCache& cache,
                                  const PairList& list, const FeaturePairList& fp, const MaterialTable& table) {
  auto first = list.first;
  auto second = list.second;
  auto offset = fp.offset;
  auto ids = fp.id;
  auto xi_view = fp.xi;
  auto laws = table.grain_grain;
  auto material = s.material_id;
  const GrainState st = s;
  const ShapeTable shapes = t;
  using Policy = Kokkos::RangePolicy<ExecSpace>;
  PairMeasure r;
  const int np = list.pair_count;
  // Per pair: elastic energy, its largest overlap, its number of contacts.
  DeviceView<Real*> pair_elastic("pair_elastic", np), pair_max("pair_max_overlap", np);
  DeviceView<int*> pair_contacts("pair_contacts", np);
  Kokkos::parallel_for(
      "talus::feature_pair_measure", Policy(0, np), KOKKOS_LAMBDA(const int k) {
        (void)xi_view;  // nvcc: a capture may not be first used inside `if constexpr`
        const int i = first(k), j = second(k);
        const GrainPose gi = cached_pose(st, shapes, cache, i), gj = cached_pose(st, shapes, cache, j);
        const PairLaw law = laws(material(i), material(j));
        Real e = 0, mx = 0;
        int c = 0;
        for (int m = offset(k); m < offset(k + 1); ++m) {
          const PolyhedralContactGeometry g = feature_pair_contact(shapes, gi, gj, ids(m));
          if (g.overlap > 0) {
            Vec3 xi{0, 0, 0};
            if constexpr (Friction) xi = xi_view(m);
            e += contact_elastic_energy<Friction>(law, g.overlap, xi);
            if (g.overlap > mx) mx = g.overlap;
            ++c;
          }
        }
        pair_elastic(k) = e;
        pair_max(k) = mx;
        pair_contacts(k) = c;
      });
  Kokkos::parallel_reduce(
      "talus::feature_pair_elastic", Policy(0, np), KOKKOS_LAMBDA(const int k, Real& e) { e += pair_elastic(k); },
      r.elastic);
  Kokkos::parallel_reduce(
      "talus::feature_pair_max_overlap", Policy(0, np),
      KOKKOS_LAMBDA(const int k, Real& m) {
        if (pair_max(k) > m) m = pair_max(k);
      },
      Kokkos::Max<Real>(r.max_overlap));
  Kokkos::parallel_reduce(
      "talus::feature_pair_touching", Policy(0, np),
      KOKKOS_LAMBDA(const int k, int& c) { c += pair_contacts(k) > 0 ? 1 : 0; }, r.touching_pairs);
  Kokkos::parallel_reduce(
      "talus::feature_pair_contacts", Policy(0, np), KOKKOS_LAMBDA(const int k, int& c) { c += pair_contacts(k); },
      r.touching_feature_pairs);
  return r;
}

}  // namespace polyhedral

// Wall contacts of one polyhedral grain, evaluated inside the per-grain
// gather: one contact per core vertex within r of the plane (the lowest
// points of a convex core over a plane are among its vertices, so edges and
// faces need no test), history per (grain, vertex, wall), in vertex order.
template <class Physics>
struct PolyhedralWallContacts {
  int wall_count;
  DeviceView<PlaneWall*> walls;
  DeviceView<PairLaw**> laws;          // [wall][material]
  DeviceView<Vec3**> history;          // [vertex slot][wall], friction only
  DeviceView<int**> touching_vertices;  // [grain][wall]: vertices touching at the last step, friction only
  ShapeTable shapes;
  WorldFrameCache cache;  // this step's world-frame vertices; cache.vertex_slot indexes the history too
  GrainState s;
  Vec3 gravity;

  // Called before the gather stores the new force: s.force(i) and s.torque(i)
  // are still the previous step's, used to predict the dashpot's velocity.
  KOKKOS_INLINE_FUNCTION void add(const int i, const Real history_dt, const Real prediction_dt, Vec3& force,
                                  Vec3& torque, ContactDissipation& lost) const {
    const GrainPose g = cached_pose(s, shapes, cache, i);
    const Vec3 vel = s.velocity(i), wb = s.angular_velocity(i);
    const Vec3 w = rotate(g.orientation, wb);
    const Real m = s.mass(i), r = shapes.sphero_radius(g.shape), reach = shapes.core_radius(g.shape) + r;
    const int mat = s.material_id(i);
    const int v0 = shapes.vertex_begin(g.shape), v1 = shapes.vertex_begin(g.shape + 1);
    for (int k = 0; k < wall_count; ++k) {
      const PlaneWall wall = walls(k);
      const PairLaw law = laws(k, mat);
      const Real centre_height = dot(g.position - wall.point, wall.normal);
      if (centre_height > reach) {
        // No vertex within r: forget what touched at the last step, if any.
        if constexpr (Physics::friction) {
          if (touching_vertices(i, k) > 0) {
            for (int v = 0; v < v1 - v0; ++v) {
              Vec3 h = history(cache.vertex_slot(i) + v, k);
              end_contact<Physics::friction, Physics::track_energy>(law, h, lost);
              history(cache.vertex_slot(i) + v, k) = h;
            }
            touching_vertices(i, k) = 0;
          }
        }
        continue;
      }
      int touching = 0;
      for (int v = v0; v < v1; ++v) {
        const Vec3 p = narrow::world_vertex(shapes, g, v);
        const Real overlap = r - dot(p - wall.point, wall.normal);
        Vec3 h{0, 0, 0};
        if constexpr (Physics::friction) h = history(cache.vertex_slot(i) + (v - v0), k);
        if (overlap > 0) {
          // Contact point in the middle of the overlap, below the vertex.
          const Vec3 arm = (p - g.position) - (r - Real(0.5) * overlap) * wall.normal;
          const Vec3 v_contact = vel + cross(w, arm);
          Real vn_predicted = 0;
          if constexpr (Physics::damping)
            vn_predicted = dot(predicted_point_velocity(vel, wb, g.orientation, s.principal_inertia(i), m, s.force(i),
                                                        s.torque(i), gravity, arm, prediction_dt),
                               wall.normal);
          const Vec3 f = contact_force<Physics::friction, Physics::damping, Physics::track_energy>(
              law, m, wall.normal, overlap, v_contact, vn_predicted, history_dt, h, lost);
          force += f;
          torque += cross(arm, f);
          ++touching;
        } else {
          end_contact<Physics::friction, Physics::track_energy>(law, h, lost);
        }
        if constexpr (Physics::friction) history(cache.vertex_slot(i) + (v - v0), k) = h;
      }
      if constexpr (Physics::friction) touching_vertices(i, k) = touching;
      (void)touching;
    }
  }
};

template <class Physics>
class PolyhedralContacts {
 public:
  DeviceView<PairForce*> forces;              // one record per candidate grain pair
  DeviceView<ContactDissipation*> pair_lost;  // this step, per grain pair (TrackEnergy only)

  PolyhedralContacts(const GrainState& s, int pair_capacity, const std::vector<PlaneWall>& walls)
      : forces("pair_forces", pair_capacity), state_(s), pair_capacity_(pair_capacity),
        wall_count_(static_cast<int>(walls.size())) {
    const PolyhedralSetup* setup = detail::pending_polyhedral_setup;
    if (!setup)
      throw std::logic_error(
          "PolyhedralContacts: no PolyhedralSetup in scope; build the polyhedral step with make_polyhedral_step or "
          "inside a PolyhedralSetupScope");
    if (!(setup->margin > 0)) throw std::invalid_argument("PolyhedralContacts: the feature listing margin must be > 0");
    if (!(setup->feature_pair_capacity > 0))
      throw std::invalid_argument("PolyhedralContacts: the feature pair capacity must be > 0");
    shapes_ = setup->shapes;
    margin_ = setup->margin;
    skip_ = setup->skip_by_clearance;
    parallelism_ = setup->parallelism;
    polyhedral::check_shape_ids(s, shapes_);
    lists_[0] = FeaturePairList(pair_capacity, setup->feature_pair_capacity, Physics::friction);
    lists_[1] = FeaturePairList(pair_capacity, setup->feature_pair_capacity, Physics::friction);
    touches_ = DeviceView<std::uint8_t*>("feature_pair_touches", setup->feature_pair_capacity);
    geometry_ = DeviceView<PolyhedralContactGeometry*>("feature_pair_geometry", setup->feature_pair_capacity);
    if (parallelism_ == GrainPairParallelism::TeamPerPair) {
      exact_.entry = DeviceView<int*>("feature_pair_exact", setup->feature_pair_capacity);
      exact_.count = DeviceView<int>("feature_pair_exact_count");
      exact_.begin = DeviceView<int*>("feature_pair_exact_begin", pair_capacity);
      exact_.size = DeviceView<int*>("feature_pair_exact_size", pair_capacity);
      exact_.rest_clearance = DeviceView<Real*>("feature_pair_rest_clearance", pair_capacity);
    }
    cache_ = polyhedral::make_world_frame_cache(s, shapes_);
    motion_.path = DeviceView<Real*>("feature_vertex_path", s.count);
    motion_.listing_position = DeviceView<Vec3*>("feature_listing_position", s.count);
    motion_.listing_orientation = DeviceView<Quat*>("feature_listing_orientation", s.count);
    motion_.last_position = DeviceView<Vec3*>("feature_last_position", s.count);
    motion_.last_orientation = DeviceView<Quat*>("feature_last_orientation", s.count);
    counts_ = DeviceView<int*>("feature_pair_count", pair_capacity + 1);
    if constexpr (Physics::track_energy) pair_lost = DeviceView<ContactDissipation*>("pair_lost", pair_capacity);
    if constexpr (Physics::walls) {
      walls_ = DeviceView<PlaneWall*>("walls", walls.size());
      auto host = Kokkos::create_mirror_view(walls_);
      for (std::size_t k = 0; k < walls.size(); ++k) host(k) = walls[k];
      Kokkos::deep_copy(walls_, host);
      if constexpr (Physics::friction) {
        wall_history_ = DeviceView<Vec3**>("wall_history", cache_.vertices.extent(0), wall_count_);
        wall_touching_ = DeviceView<int**>("wall_touching", s.count, wall_count_);
      }
    }
  }

  // The candidate pairs were rebuilt from `old_list` into `new_list`: relist.
  HistoryStatus on_rebuild(const PairList& old_list, const PairList& new_list) {
    if (new_list.pair_count > pair_capacity_) return {false, new_list.pair_count, pair_capacity_};
    polyhedral::refresh_world_frame(state_, shapes_, cache_);
    relist(old_list, new_list);
    return {true, new_list.pair_count, pair_capacity_};
  }

  void evaluate(const GrainState& s, const PairList& list, const MaterialTable& table, const Real history_dt,
                const Real prediction_dt) {
    polyhedral::refresh_world_frame(s, shapes_, cache_);
    if (polyhedral::track_vertex_motion(s, shapes_, motion_) > Real(0.5) * margin_)
      relist(list, list);
    const FeaturePairList& fp = lists_[current_];
    using Range = Kokkos::RangePolicy<ExecSpace>;
    if (parallelism_ == GrainPairParallelism::ThreadPerPair) {
      polyhedral::FeaturePairGeometryPerPair pass{shapes_, s,            cache_,   list.first, list.second,
                                                  fp,      motion_.path, touches_, geometry_,  skip_};
      int exact = 0;
      Kokkos::parallel_reduce("talus::feature_pair_geometry", Range(0, list.pair_count), pass, exact);
      exact_evaluations_ += exact;
      polyhedral::PairEvaluation<Physics, polyhedral::AllEntries> eval{
          shapes_,    s,          list.first,    list.second,  table.grain_grain, fp,
          touches_,   geometry_,  forces,        pair_lost,    history_dt,        prediction_dt,
          motion_.path, skip_,    {fp}};
      Kokkos::parallel_for("talus::polyhedral_pairs", Range(0, list.pair_count), eval);
      return;
    }
    Kokkos::deep_copy(exact_.count, 0);
    polyhedral::ExactEvaluationScan scan{list.first, list.second, fp, motion_.path, touches_, exact_, skip_,
                                         Physics::friction};
    Kokkos::parallel_for("talus::feature_pair_scan", Kokkos::TeamPolicy<ExecSpace>(list.pair_count, grain_pair_lanes()),
                         scan);
    int exact = 0;
    Kokkos::deep_copy(exact, exact_.count);
    polyhedral::ExactFeaturePairGeometry geometry{shapes_, s,            cache_,   list.first, list.second,
                                                  fp,      motion_.path, touches_, geometry_,  exact_.entry};
    Kokkos::parallel_for("talus::feature_pair_geometry", Range(0, exact), geometry);
    exact_evaluations_ += exact;
    polyhedral::PairEvaluation<Physics, polyhedral::ExactEntries> eval{
        shapes_,    s,          list.first,    list.second,  table.grain_grain, fp,
        touches_,   geometry_,  forces,        pair_lost,    history_dt,        prediction_dt,
        motion_.path, skip_,    {fp, exact_}};
    Kokkos::parallel_for("talus::polyhedral_pairs", Range(0, list.pair_count), eval);
  }

  PolyhedralWallContacts<Physics> wall_contacts(const GrainState& s, const MaterialTable& table,
                                                const Vec3& gravity) const {
    return {wall_count_, walls_, table.wall_grain, wall_history_, wall_touching_, shapes_, cache_, s, gravity};
  }

  // Elastic energy, contact counts and the largest overlap. pair_contacts
  // counts touching grain pairs; wall_contacts touching (grain, wall) pairs.
  void measure(const GrainState& s, const PairList& list, const MaterialTable& table, EnergyReport& r) const {
    polyhedral::refresh_world_frame(s, shapes_, cache_);  // the views are shared handles: const only in name
    const polyhedral::PairMeasure pm =
        polyhedral::measure_feature_pairs<Physics::friction>(s, shapes_, cache_, list, lists_[current_], table);
    r.elastic += pm.elastic;
    r.pair_contacts += pm.touching_pairs;
    if (pm.max_overlap > r.max_overlap) r.max_overlap = pm.max_overlap;
    if constexpr (Physics::walls) measure_walls(s, table, r);
  }

  // Diagnostics of the current listing.
  int listed_feature_pairs() const { return lists_[current_].count; }
  long relist_count() const { return relists_; }
  ContactWork work() const { return {relists_, exact_evaluations_}; }
  const FeaturePairList& feature_pairs() const { return lists_[current_]; }
  const ShapeTable& shapes() const { return shapes_; }
  Real margin() const { return margin_; }

  // Wall contacts: touching (grain, wall) pairs and (grain, vertex, wall) contacts.
  void measure_walls(const GrainState& s, const MaterialTable& table, EnergyReport& r) const {
    auto walls = walls_;
    auto laws = table.wall_grain;
    auto history = wall_history_;
    const WorldFrameCache cache = cache_;
    const ShapeTable t = shapes_;
    const GrainState st = s;
    const int nw = wall_count_;
    using Policy = Kokkos::RangePolicy<ExecSpace>;
    DeviceView<Real*> grain_elastic("wall_elastic", s.count), grain_max("wall_max_overlap", s.count);
    DeviceView<int*> grain_touching("wall_touching", s.count);
    Kokkos::parallel_for(
        "talus::polyhedral_wall_measure", Policy(0, s.count), KOKKOS_LAMBDA(const int i) {
          (void)history;  // nvcc: a capture may not be first used inside `if constexpr`
          const GrainPose g = cached_pose(st, t, cache, i);
          const Real rad = t.sphero_radius(g.shape);
          const int v0 = t.vertex_begin(g.shape), v1 = t.vertex_begin(g.shape + 1);
          Real e = 0, mx = 0;
          int touching = 0;
          for (int k = 0; k < nw; ++k) {
            bool any = false;
            for (int v = v0; v < v1; ++v) {
              const Vec3 p = narrow::world_vertex(t, g, v);
              const Real overlap = rad - dot(p - walls(k).point, walls(k).normal);
              if (overlap > 0) {
                Vec3 xi{0, 0, 0};
                if constexpr (Physics::friction) xi = history(cache.vertex_slot(i) + (v - v0), k);
                e += contact_elastic_energy<Physics::friction>(laws(k, st.material_id(i)), overlap, xi);
                if (overlap > mx) mx = overlap;
                any = true;
              }
            }
            if (any) ++touching;
          }
          grain_elastic(i) = e;
          grain_max(i) = mx;
          grain_touching(i) = touching;
        });
    Real elastic = 0, max_overlap = 0;
    int touching = 0;
    Kokkos::parallel_reduce(
        "talus::polyhedral_wall_elastic", Policy(0, s.count),
        KOKKOS_LAMBDA(const int i, Real& e) { e += grain_elastic(i); }, elastic);
    Kokkos::parallel_reduce(
        "talus::polyhedral_wall_max", Policy(0, s.count),
        KOKKOS_LAMBDA(const int i, Real& m) {
          if (grain_max(i) > m) m = grain_max(i);
        },
        Kokkos::Max<Real>(max_overlap));
    Kokkos::parallel_reduce(
        "talus::polyhedral_wall_touching", Policy(0, s.count),
        KOKKOS_LAMBDA(const int i, int& c) { c += grain_touching(i); }, touching);
    r.elastic += elastic;
    r.wall_contacts += touching;
    if (max_overlap > r.max_overlap) r.max_overlap = max_overlap;
  }

  // Lists the feature pairs of new_pairs at the current poses into the other
  // buffer, carrying history from (old_pairs, current buffer). old_pairs may
  // be new_pairs (a relisting for rotation without a candidate pair rebuild).
  void relist(const PairList& old_pairs, const PairList& new_pairs) {
    FeaturePairList& fresh = lists_[1 - current_];
    const int np = new_pairs.pair_count;
    polyhedral::count_feature_pairs_per_pair(state_, shapes_, cache_, new_pairs, margin_, counts_);
    const int total = detail::exclusive_scan(counts_, fresh.offset, np);
    if (total > fresh.capacity)
      throw std::runtime_error("feature pair buffer full: " + std::to_string(np) + " candidate grain pairs list " +
                               std::to_string(total) + " feature pairs, capacity is " +
                               std::to_string(fresh.capacity) +
                               "; raise the feature pair capacity (feature pairs per grain) to at least " +
                               std::to_string(total) + " slots");
    polyhedral::fill_feature_pairs_per_pair(state_, shapes_, cache_, new_pairs, margin_, fresh);
    fresh.count = total;
    if constexpr (Physics::friction)
      polyhedral::carry_feature_history(old_pairs, lists_[current_], new_pairs, fresh);
    polyhedral::set_pair_clearance(new_pairs, fresh, Physics::friction);
    polyhedral::reset_motion_reference(state_, motion_);  // the poses are the new reference
    current_ = 1 - current_;
    ++relists_;
  }

 private:
  GrainState state_;  // the step's state views (shared handles)
  ShapeTable shapes_;
  Real margin_ = 0;
  bool skip_ = true;
  GrainPairParallelism parallelism_ = GrainPairParallelism::ThreadPerPair;
  int pair_capacity_ = 0;
  int wall_count_ = 0;
  int current_ = 0;
  long relists_ = 0;
  long exact_evaluations_ = 0;
  FeaturePairList lists_[2];
  // This step's overlap > 0 of every listed feature pair, and the geometry
  // of those that touch (kept apart: most entries are skipped, and the
  // per-pair loops then read one byte per entry, not the whole geometry).
  DeviceView<std::uint8_t*> touches_;
  DeviceView<PolyhedralContactGeometry*> geometry_;
  polyhedral::ExactEvaluations exact_;  // TeamPerPair: this step's exact evaluations (ExactEvaluationScan)
  WorldFrameCache cache_;                            // this step's world-frame vertices and normals
  polyhedral::MotionReference motion_;               // u_i and P_i since the listing
  DeviceView<int*> counts_;
  DeviceView<PlaneWall*> walls_;
  DeviceView<Vec3**> wall_history_;
  DeviceView<int**> wall_touching_;
 public:
  // Checkpoints (engine_state.hpp). Every listed feature pair of `list` that
  // carries history (xi with any bit set, or touching at the last step),
  // keyed by (i, j, FeaturePairId) in list order, with xi, touching and its
  // last contact point; the wall history [vertex slot][wall] and the wall
  // touching counts [grain][wall] whole. (The last point of a pair that did
  // not touch is never read: the hand-over reads it for stopping pairs only.)
  void export_history(const PairList& list, EngineState& out) const {
    if constexpr (Physics::friction) {
      const FeaturePairList& fp = lists_[current_];
      const std::vector<std::int64_t> listed = listed_keys(list);
      auto xi = state_io::host_prefix(fp.xi, fp.count);
      auto touching = state_io::host_prefix(fp.touching, fp.count);
      auto point = state_io::host_prefix(fp.last_point, fp.count);
      std::vector<std::int64_t> keys, flags;
      std::vector<double> xis, points;
      for (int m = 0; m < fp.count; ++m) {
        if (!touching(m) && !state_io::any_bit(xi(m))) continue;
        keys.insert(keys.end(), listed.begin() + 3 * m, listed.begin() + 3 * m + 3);
        flags.push_back(touching(m));
        state_io::put(xis, xi(m));
        state_io::put(points, point(m));
      }
      out.integers["contacts.feature_key"] = keys;
      out.integers["contacts.feature_touching"] = flags;
      out.reals["contacts.feature_xi"] = xis;
      out.reals["contacts.feature_last_point"] = points;
      if constexpr (Physics::walls) {
        out.reals["contacts.wall_history"] = state_io::export_vec3_table(wall_history_);
        auto wt = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), wall_touching_);
        std::vector<std::int64_t> counts;
        for (std::size_t a = 0; a < wt.extent(0); ++a)
          for (std::size_t b = 0; b < wt.extent(1); ++b) counts.push_back(wt(a, b));
        out.integers["contacts.wall_touching"] = counts;
      }
    }
    (void)list;
    (void)out;
  }

  // The inverse, into the feature pairs of `list` as relisted from the
  // imported poses: a feature pair not in the state starts at zero; a key of
  // the state that is not listed is an error (the listings differ).
  void import_history(const PairList& list, const EngineState& in) {
    if constexpr (Physics::friction) {
      const std::vector<std::int64_t>& keys = in.integer_block("contacts.feature_key");
      const state_io::SortedKeys sorted(keys, 3, "contacts.feature_key");
      const std::vector<std::int64_t>& flags = in.integer_block("contacts.feature_touching");
      const std::vector<double>& xis = in.real_block("contacts.feature_xi");
      const std::vector<double>& points = in.real_block("contacts.feature_last_point");
      if (flags.size() != sorted.size())
        throw std::runtime_error("engine state block 'contacts.feature_touching' does not match the keys");
      state_io::check_size(xis, 3 * sorted.size(), "contacts.feature_xi");
      state_io::check_size(points, 3 * sorted.size(), "contacts.feature_last_point");
      const FeaturePairList& fp = lists_[current_];
      const std::vector<std::int64_t> listed = listed_keys(list);
      auto xi = Kokkos::create_mirror_view(fp.xi);
      auto touching = Kokkos::create_mirror_view(fp.touching);
      auto point = Kokkos::create_mirror_view(fp.last_point);
      for (int m = 0; m < static_cast<int>(xi.extent(0)); ++m) {
        xi(m) = Vec3{0, 0, 0};
        touching(m) = 0;
        point(m) = Vec3{0, 0, 0};
      }
      std::size_t found = 0;
      for (int m = 0; m < fp.count; ++m) {
        const long at = sorted.find(listed.data() + 3 * m);
        if (at < 0) continue;
        const std::size_t a = static_cast<std::size_t>(at);
        xi(m) = state_io::vec3_at(xis, a);
        touching(m) = static_cast<std::uint8_t>(flags[a] != 0);
        point(m) = state_io::vec3_at(points, a);
        ++found;
      }
      if (found != sorted.size())
        throw std::runtime_error("engine state: " + std::to_string(sorted.size() - found) + " of " +
                                 std::to_string(sorted.size()) +
                                 " feature pair springs of the state are not listed at its poses");
      Kokkos::deep_copy(fp.xi, xi);
      Kokkos::deep_copy(fp.touching, touching);
      Kokkos::deep_copy(fp.last_point, point);
      polyhedral::set_pair_clearance(list, fp, true);  // the imported touching flags
      if constexpr (Physics::walls) {
        state_io::import_vec3_table(wall_history_, in.real_block("contacts.wall_history"), "contacts.wall_history");
        const std::vector<std::int64_t>& counts = in.integer_block("contacts.wall_touching");
        auto wt = Kokkos::create_mirror_view(wall_touching_);
        if (counts.size() != wt.extent(0) * wt.extent(1))
          throw std::runtime_error("engine state block 'contacts.wall_touching' does not match this scene");
        std::size_t c = 0;
        for (std::size_t a = 0; a < wt.extent(0); ++a)
          for (std::size_t b = 0; b < wt.extent(1); ++b) wt(a, b) = static_cast<int>(counts[c++]);
        Kokkos::deep_copy(wall_touching_, wt);
      }
    }
    (void)list;
    (void)in;
  }

 private:
  // Host copy of the key (i, j, FeaturePairId) of every listed feature pair
  // of `list`, three integers per entry, in list order.
  std::vector<std::int64_t> listed_keys(const PairList& list) const {
    const FeaturePairList& fp = lists_[current_];
    const int np = list.pair_count;
    auto first = state_io::host_prefix(list.first, np);
    auto second = state_io::host_prefix(list.second, np);
    auto offset = state_io::host_prefix(fp.offset, np + 1);
    auto id = state_io::host_prefix(fp.id, fp.count);
    std::vector<std::int64_t> keys;
    keys.reserve(3 * static_cast<std::size_t>(fp.count));
    for (int k = 0; k < np; ++k)
      for (int m = offset(k); m < offset(k + 1); ++m)
        keys.insert(keys.end(), {first(k), second(k), static_cast<std::int64_t>(id(m))});
    return keys;
  }
};

struct PolyhedronFamily {
  template <class Physics>
  using Contacts = PolyhedralContacts<Physics>;
  static constexpr const char* name = "polyhedra";
};

}  // namespace talus
