#pragma once
// Periodic boundaries along any of x, y, z of the domain
// (docs/periodic_boundaries.md). Along a periodic axis the domain [lo, hi)
// repeats with period L = hi - lo: a grain near hi meets the images of the
// grains near lo.
//
// Invariants the step keeps:
//   - a grain leaving [lo, hi) along a periodic axis is wrapped back in the
//     drift of that step (wrap_grain), so stored positions always lie in
//     [lo, hi]; when it is wrapped depends on its motion alone, never on
//     when lists are rebuilt or checkpoints written;
//   - per grain, `image` counts the periods its wraps removed (integer
//     valued): x + image * L is its unwrapped position;
//   - a listed pair (i, j) meets one image of j: x_j + (c + n_j - n_i) * L,
//     c the pair's integer `base` set at listing and n the grains' images,
//     so the pair keeps its identity and its image when either grain wraps;
//   - the period spans at least 3 cells of the grid (cells >= the largest
//     cutoff), so a grain meets at most one image of another, never its own.
// A zero shift leaves a coordinate bit for bit as it was (no `+ 0.0`), so a
// scene without periodicity runs exactly as before.
#include <kernels/vec3.hpp>

namespace talus {

struct PeriodicBox {
  int periodic[3] = {0, 0, 0};  // 1 where the axis is periodic
  Vec3 lo{0, 0, 0};
  Vec3 length{0, 0, 0};  // hi - lo

  KOKKOS_INLINE_FUNCTION bool any() const { return periodic[0] || periodic[1] || periodic[2]; }
};

KOKKOS_INLINE_FUNCTION Real& axis_of(Vec3& v, int a) { return a == 0 ? v.x : (a == 1 ? v.y : v.z); }
KOKKOS_INLINE_FUNCTION Real axis_of(const Vec3& v, int a) { return a == 0 ? v.x : (a == 1 ? v.y : v.z); }

// p moved by the image shift s; a zero component leaves p's bits untouched.
KOKKOS_INLINE_FUNCTION Vec3 shifted(const Vec3& p, const Vec3& s) {
  return {s.x != 0 ? p.x + s.x : p.x, s.y != 0 ? p.y + s.y : p.y, s.z != 0 ? p.z + s.z : p.z};
}

// A coordinate wrapped into [lo, lo + L]: unchanged inside [lo, lo + L);
// else moved by whole periods, `periods` (integer valued) counting what was
// removed. Rounding may leave it at lo + L (the last cell holds it) but never
// outside: the result is clamped to [lo, lo + L].
KOKKOS_INLINE_FUNCTION Real wrap_coordinate(Real p, const Real lo, const Real length, Real& periods) {
  periods = 0;
  if (p >= lo && p < lo + length) return p;
  periods = compat::floor((p - lo) / length);
  p -= periods * length;
  if (p < lo) p = lo;
  if (p > lo + length) p = lo + length;
  return p;
}

// Wraps one grain's position along the periodic axes; returns the periods
// removed (integer valued, 0 where it stayed) and adds them to n.
KOKKOS_INLINE_FUNCTION Vec3 wrap_grain(const PeriodicBox& box, Vec3& x, Vec3& n) {
  Vec3 removed{0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    if (!box.periodic[a]) continue;
    Real periods = 0;
    axis_of(x, a) = wrap_coordinate(axis_of(x, a), axis_of(box.lo, a), axis_of(box.length, a), periods);
    axis_of(n, a) += periods;
    axis_of(removed, a) = periods;
  }
  return removed;
}

// Integer-valued periods times the box's lengths.
KOKKOS_INLINE_FUNCTION Vec3 periods_length(const PeriodicBox& box, const Vec3& m) {
  return {m.x * box.length.x, m.y * box.length.y, m.z * box.length.z};
}

// Wraps every position (a scene's initial grains). Idempotent: a position
// inside [lo, hi) is left as it is.
inline void wrap_positions(const DeviceView<Vec3*>& position, const DeviceView<Vec3*>& image, const PeriodicBox& box) {
  Kokkos::parallel_for(
      "talus::periodic::wrap", Kokkos::RangePolicy<ExecSpace>(0, position.extent(0)), KOKKOS_LAMBDA(const int i) {
        Vec3 x = position(i), n = image(i);
        wrap_grain(box, x, n);
        position(i) = x;
        image(i) = n;
      });
}

// The unwrapped position x + image * L of grain i (x itself without images).
KOKKOS_INLINE_FUNCTION Vec3 unwrapped(const Vec3& x, const DeviceView<Vec3*>& image, const PeriodicBox& box,
                                      const int i) {
  if (image.extent(0) == 0) return x;
  return shifted(x, periods_length(box, image(i)));
}

// The image shift of the second grain of every listed pair (the header), or
// none (base without rows: every shift is zero).
struct PairShift {
  DeviceView<Vec3*> base;  // per pair: c, integer valued
  DeviceView<int*> first, second;
  DeviceView<Vec3*> image;  // per grain
  PeriodicBox box;
  KOKKOS_INLINE_FUNCTION Vec3 operator()(const int k) const {
    if (base.extent(0) == 0) return Vec3{0, 0, 0};
    const Vec3 ni = image(first(k)), nj = image(second(k)), c = base(k);
    return periods_length(box, Vec3{c.x + nj.x - ni.x, c.y + nj.y - ni.y, c.z + nj.z - ni.z});
  }
};

}  // namespace talus
