#pragma once
// The skip (docs/polyhedral_step.md, "The skip"): an entry evaluated at step
// n0 with closed-feature distance s0 keeps the clearance s0 - (r_i + r_j) +
// P_i(n0) + P_j(n0) (motion_bound.hpp); while P_i + P_j stays below it the
// entry cannot touch and is not evaluated. A grain pair's clearance is the
// smallest of its entries'. The skip only omits work: with or without it
// every bit of a run is the same.
#include <kernels/config.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/polyhedral/exact_list.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>
#include <kernels/shape_table.hpp>

namespace talus::polyhedral {

// Relative slack of the skip test against roundoff in the distances.
inline constexpr Real kSkipSlack = 1e-9;

// What an entry of grains i, j must keep between its closed features to be
// skipped: r_i + r_j, plus the roundoff slack.
KOKKOS_INLINE_FUNCTION Real skip_reach(const ShapeTable& t, int shape_i, int shape_j) {
  return t.sphero_radius(shape_i) + t.sphero_radius(shape_j) +
         kSkipSlack * (t.core_radius(shape_i) + t.core_radius(shape_j));
}

// Pair clearance of a grain pair that must be evaluated at the next step
// (one of its feature pairs touched at the last step: its end is evaluated).
inline constexpr Real kNeverSkip = -1e300;

// The clearance of grain pair k: the smallest of its entries' (those the
// walk visits, and the rest clearance of those it leaves out), or kNeverSkip
// where an entry touched at the last step (history only); an empty grain
// pair is always skipped.
template <class Entries>
KOKKOS_INLINE_FUNCTION Real grain_pair_clearance(const FeaturePairList& f, const Entries& entries, const int k,
                                                 const bool with_history) {
  Real c = entries.rest_clearance(k);
  for (int n = entries.begin(k); n < entries.end(k); ++n) {
    const int m = entries.entry(n);
    if (with_history && f.touching(m)) return kNeverSkip;
    if (f.clearance(m) < c) c = f.clearance(m);
  }
  return c;
}

// After a listing (or an import of history): each entry that touched at the
// last step gets the clearance kNeverSkip, so that its end or continuation is
// evaluated at the next step (its listing distance may exceed r_i + r_j);
// then grain_pair_clearance of every grain pair of `list`. So an entry that
// touched at the last step is never proven apart: one that touched at an
// evaluation since the listing has a clearance below the P_i + P_j of then,
// and P_i + P_j only grows until the next listing.
inline void set_pair_clearance(const PairList& list, const FeaturePairList& fp, bool with_history) {
  const FeaturePairList f = fp;
  Kokkos::parallel_for(
      "talus::polyhedral::clearance::pair", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count),
      KOKKOS_LAMBDA(const int k) {
        if (with_history)
          for (int m = f.offset(k); m < f.offset(k + 1); ++m)
            if (f.touching(m)) f.clearance(m) = kNeverSkip;
        f.pair_clearance(k) = grain_pair_clearance(f, AllEntries{f}, k, with_history);
      });
}

// Is entry m proven apart (no overlap) by its clearance, while its grains
// have moved P_i + P_j = `moved` (motion_bound.hpp)?
KOKKOS_INLINE_FUNCTION bool proven_apart(const FeaturePairList& fp, const int m, const Real moved, const bool skip) {
  return skip && moved < fp.clearance(m);
}

}  // namespace talus::polyhedral
