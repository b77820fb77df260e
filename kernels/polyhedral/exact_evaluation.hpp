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

// Is entry m on the step's list of exact evaluations: not proven apart?
// Every entry that touches now, or touched at the last step (its end is
// evaluated; set_pair_clearance), is on it, so PairEvaluation walks only the
// list (ExactEntries) and needs of the entries off it only their smallest
// clearance.
KOKKOS_INLINE_FUNCTION bool on_exact_list(const FeaturePairList& fp, const int m, const Real moved, const bool skip) {
  return !proven_apart(fp, m, moved, skip);
}

// The geometry pass, thread per grain pair (CPUs): a thread walks the
// entries of its grain pair in order, evaluates those on the exact list and
// writes the list in place, in the pair's own range of slots: [offset(k),
// offset(k) + size(k)). A grain pair whose pair clearance proves every entry
// apart is skipped whole (no entry is read; PairEvaluation skips it too).
struct FeaturePairGeometryPerPair {
  ShapeTable t;
  GrainState s;
  WorldFrameCache cache;
  DeviceView<int*> first, second;
  PairShift shift;  // of the second grain's image (periodic axes)
  FeaturePairList fp;
  DeviceView<Real*> path;                           // P_i
  DeviceView<std::uint8_t*> touches;               // entries on the exact list: overlap > 0
  DeviceView<PolyhedralContactGeometry*> geometry;  // entries with overlap > 0 only
  ExactEvaluations exact;
  bool skip;

  // Counts the exact evaluations into `evaluated`.
  KOKKOS_INLINE_FUNCTION void operator()(const int k, int& evaluated) const {
    const int i = first(k), j = second(k);
    const Real moved = path(i) + path(j);
    if (skip && moved < fp.pair_clearance(k)) return;
    const GrainPose gi = cached_pose(s, t, cache, i), gj = cached_pose(s, t, cache, j, shift(k));
    const Real reach = skip_reach(t, gi.shape, gj.shape);
    const int begin = fp.offset(k), end = fp.offset(k + 1);
    // First the list, then the evaluations of the entries on it. The list's
    // loop of loads and compares is most of the pass's time; its running
    // minimum is stored before the first evaluation (a call), so that it
    // lives in a register, not on the stack.
    int size = 0;
    Real rest = Real(1e300);
    for (int m = begin; m < end; ++m) {
      if (on_exact_list(fp, m, moved, skip)) {
        exact.entry(begin + size++) = m;
      } else {
        const Real c = fp.clearance(m);
        rest = c < rest ? c : rest;
      }
    }
    exact.begin(k) = begin;
    exact.size(k) = size;
    exact.rest_clearance(k) = rest;
    for (int n = begin; n < begin + size; ++n)
      evaluate_entry(t, gi, gj, reach, moved, exact.entry(n), fp, touches, geometry);
    evaluated += size;
  }
};

// The geometry pass, team per grain pair (GPUs), in two kernels, so that the
// exact evaluations, a few per cent of the entries, keep every lane busy
// instead of one lane of a warp that walks a grain pair.
//
// ExactEvaluationScan: one team per grain pair, its lanes over the pair's
// entries (consecutive lanes, consecutive entries: coalesced loads). Skips as
// FeaturePairGeometryPerPair and puts the pair's entries on the exact list
// (on_exact_list) into consecutive slots, in list order, from exact.begin(k)
// (where the pair's block lies depends on the order in which teams run,
// which changes no result), with rest_clearance(k) the smallest clearance of
// those off it.
struct ExactEvaluationScan {
  DeviceView<int*> first, second;
  FeaturePairList fp;
  DeviceView<Real*> path;              // P_i
  DeviceView<std::uint8_t*> touches;  // entries of a pair not skipped whole: 0 here, set by the exact pass
  ExactEvaluations exact;
  bool skip;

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
          if (on_exact_list(fp, m, moved, skip)) ++n;
        },
        needed);
    Real rest = 0;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, begin, end),
        [&](const int m, Real& lowest) {
          if (!on_exact_list(fp, m, moved, skip) && fp.clearance(m) < lowest) lowest = fp.clearance(m);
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
      if (!on_exact_list(fp, m, moved, skip)) return;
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
