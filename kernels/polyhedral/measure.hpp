#pragma once
// Diagnostics of the polyhedral contacts at the current poses: elastic
// energy, touching grain pairs and wall pairs, the largest overlap. Every
// listed feature pair is evaluated exactly (no skip): the values do not
// depend on the step's evaluation state.
#include <kernels/contact_law.hpp>
#include <kernels/energy.hpp>
#include <kernels/materials.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/rigid_wall.hpp>
#include <kernels/polyhedral/feature_pair_contact.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>
#include <kernels/polyhedral/world_frame.hpp>
#include <kernels/state.hpp>

namespace talus::polyhedral {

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
  const PairShift shift = list.shift;
  auto offset = fp.offset;
  auto ids = fp.id;
  auto touching = fp.touching;
  const FeaturePairHistory springs = fp.springs;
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
      "talus::polyhedral::measure::pairs", Policy(0, np), KOKKOS_LAMBDA(const int k) {
        (void)touching;  // nvcc: a capture may not be first used inside `if constexpr`
        (void)springs;
        const int i = first(k), j = second(k);
        const GrainPose gi = cached_pose(st, shapes, cache, i), gj = cached_pose(st, shapes, cache, j, shift(k));
        const PairLaw law = laws(material(i), material(j));
        Real e = 0, mx = 0;
        int c = 0;
        for (int m = offset(k); m < offset(k + 1); ++m) {
          const PolyhedralContactGeometry g = feature_pair_contact(shapes, gi, gj, ids(m));
          if (g.overlap > 0) {
            Vec3 xi{0, 0, 0};
            if constexpr (Friction)
              if (touching(m)) xi = springs.xi(k, springs.find(k, ids(m)));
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
      "talus::polyhedral::measure::elastic", Policy(0, np), KOKKOS_LAMBDA(const int k, Real& e) { e += pair_elastic(k); },
      r.elastic);
  Kokkos::parallel_reduce(
      "talus::polyhedral::measure::max_overlap", Policy(0, np),
      KOKKOS_LAMBDA(const int k, Real& m) {
        if (pair_max(k) > m) m = pair_max(k);
      },
      Kokkos::Max<Real>(r.max_overlap));
  Kokkos::parallel_reduce(
      "talus::polyhedral::measure::touching_pairs", Policy(0, np),
      KOKKOS_LAMBDA(const int k, int& c) { c += pair_contacts(k) > 0 ? 1 : 0; }, r.touching_pairs);
  Kokkos::parallel_reduce(
      "talus::polyhedral::measure::contacts", Policy(0, np), KOKKOS_LAMBDA(const int k, int& c) { c += pair_contacts(k); },
      r.touching_feature_pairs);
  return r;
}

// Elastic energy, touching (grain, wall) pairs and the largest overlap of the
// wall contacts (diagnostics); `history` is empty without friction.
template <bool Friction>
void measure_walls(const GrainState& s, const ShapeTable& shapes, const WorldFrameCache& world,
                 const DeviceView<RigidWall*>& wall_view, const DeviceView<Vec3**>& wall_history,
                 const MaterialTable& table, EnergyReport& r) {
  auto walls = wall_view;
  auto laws = table.wall_grain;
  auto history = wall_history;
  const WorldFrameCache cache = world;
  const ShapeTable t = shapes;
  const GrainState st = s;
  const int nw = static_cast<int>(wall_view.extent(0));
  using Policy = Kokkos::RangePolicy<ExecSpace>;
  DeviceView<Real*> grain_elastic("wall_elastic", s.count), grain_max("wall_max_overlap", s.count);
  DeviceView<int*> grain_touching("wall_touching", s.count);
  Kokkos::parallel_for(
      "talus::polyhedral::walls::measure", Policy(0, s.count), KOKKOS_LAMBDA(const int i) {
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
            const Real overlap = rad - wall_gap(walls(k), p).distance;
            if (overlap > 0) {
              Vec3 xi{0, 0, 0};
              if constexpr (Friction) xi = history(cache.vertex_slot(i) + (v - v0), k);
              e += contact_elastic_energy<Friction>(laws(k, st.material_id(i)), overlap, xi);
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
      "talus::polyhedral::walls::elastic", Policy(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& e) { e += grain_elastic(i); }, elastic);
  Kokkos::parallel_reduce(
      "talus::polyhedral::walls::max_overlap", Policy(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& m) {
        if (grain_max(i) > m) m = grain_max(i);
      },
      Kokkos::Max<Real>(max_overlap));
  Kokkos::parallel_reduce(
      "talus::polyhedral::walls::touching", Policy(0, s.count),
      KOKKOS_LAMBDA(const int i, int& c) { c += grain_touching(i); }, touching);
  r.elastic += elastic;
  r.wall_contacts += touching;
  if (max_overlap > r.max_overlap) r.max_overlap = max_overlap;
}

}  // namespace talus::polyhedral
