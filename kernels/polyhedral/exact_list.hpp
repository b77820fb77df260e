#pragma once
// The list of a step's exact evaluations, and the two walks over a grain
// pair's entries: every listed entry, or the pair's block of the exact list
// (docs/polyhedral_step.md, "Evaluation").
#include <kernels/config.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>

namespace talus::polyhedral {

// The list of exact evaluations of a step: grain pair k's entries in the
// block [begin(k), begin(k) + size(k)) of entry (thread per grain pair: the
// pair's own range of slots; team per grain pair: blocks taken in turn, count
// the entries taken), and the smallest clearance of k's entries off the list.
struct ExactEvaluations {
  DeviceView<int*> entry;           // feature pair capacity
  DeviceView<int> count;
  DeviceView<int*> begin, size;     // pair capacity
  DeviceView<Real*> rest_clearance; // pair capacity
};

// The entries PairEvaluation walks for grain pair k, in list order:
// AllEntries every listed one (the pair clearance after a listing); ExactEntries the
// pair's block of the exact list, which holds every entry that touches now
// or touched at the last step (the others add no force and end nothing, so
// both walks give the same sums in the same order: bitwise the same run).
struct AllEntries {
  FeaturePairList fp;
  KOKKOS_INLINE_FUNCTION int begin(const int k) const { return fp.offset(k); }
  KOKKOS_INLINE_FUNCTION int end(const int k) const { return fp.offset(k + 1); }
  KOKKOS_INLINE_FUNCTION int entry(const int n) const { return n; }
  KOKKOS_INLINE_FUNCTION Real rest_clearance(const int) const { return Real(1e300); }
};

struct ExactEntries {
  FeaturePairList fp;
  ExactEvaluations exact;
  KOKKOS_INLINE_FUNCTION int begin(const int k) const { return exact.begin(k); }
  KOKKOS_INLINE_FUNCTION int end(const int k) const { return exact.begin(k) + exact.size(k); }
  KOKKOS_INLINE_FUNCTION int entry(const int n) const { return exact.entry(n); }
  // The entries off the list kept their clearances and touch neither now
  // nor at the last step.
  KOKKOS_INLINE_FUNCTION Real rest_clearance(const int k) const { return exact.rest_clearance(k); }
};

}  // namespace talus::polyhedral
