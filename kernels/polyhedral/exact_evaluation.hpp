#pragma once
// The geometry pass (docs/polyhedral_step.md, "Evaluation"): each entry not
// proven apart by its clearance is evaluated exactly, its touch flag, contact
// geometry and new clearance written. On CPUs a thread walks a grain pair's
// entries; on GPUs a team per grain pair puts the entries to evaluate onto
// the exact list, which a thread per entry evaluates.
#include <kernels/config.hpp>
#include <kernels/polyhedral/clearance.hpp>
#include <kernels/polyhedral/exact_list.hpp>
#include <kernels/polyhedral/feature_pair_contact.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>
#include <kernels/polyhedral/world_frame.hpp>
#include <kernels/state.hpp>

#include <cstdint>

namespace talus::polyhedral {

using TeamMember = Kokkos::TeamPolicy<ExecSpace>::member_type;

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
  PairShift shift;  // of the second grain's image (periodic axes)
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
    const GrainPose gi = cached_pose(s, t, cache, i), gj = cached_pose(s, t, cache, j, shift(k));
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
// list order, from exact.begin(k) (where the pair's block lies depends on the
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
  PairShift shift;
  FeaturePairList fp;
  DeviceView<Real*> path;
  DeviceView<std::uint8_t*> touches;
  DeviceView<PolyhedralContactGeometry*> geometry;
  DeviceView<int*> entry;  // ExactEvaluations::entry

  KOKKOS_INLINE_FUNCTION void operator()(const int w) const {
    const int m = entry(w);
    const int k = fp.pair_of(m);
    const int i = first(k), j = second(k);
    const GrainPose gi = cached_pose(s, t, cache, i), gj = cached_pose(s, t, cache, j, shift(k));
    evaluate_entry(t, gi, gj, skip_reach(t, gi.shape, gj.shape), path(i) + path(j), m, fp, touches, geometry);
  }
};

}  // namespace talus::polyhedral
