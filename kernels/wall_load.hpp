#pragma once
// The load the grains put on each wall (docs/contact_model.md, "Walls"):
// per (grain, wall), the force of the grain's contacts on the wall and its
// torque about the wall's point, written by the step's gather on the steps
// that record it, summed per wall on demand. Recorded only where the scene
// asks (a moving wall, or output.wall_loads): the grain-by-wall array costs
// 48 bytes per grain and wall.
#include <kernels/state.hpp>

#include <vector>

namespace talus {

struct WallLoad {
  Vec3 force{0, 0, 0};   // on the wall, N
  Vec3 torque{0, 0, 0};  // of that force about the wall's point, N m
};

// Handed to a family's wall contacts for one gather: `record` false (or no
// array) stores nothing.
struct WallLoadRecorder {
  DeviceView<WallLoad**> loads;  // [grain][wall]
  bool record = false;

  KOKKOS_INLINE_FUNCTION void store(const int i, const int k, const WallLoad& load) const {
    if (record) loads(i, k) = load;
  }
};

// The recorded loads summed over the grains, per wall.
inline std::vector<WallLoad> sum_wall_loads(const DeviceView<WallLoad**>& loads) {
  const int n = static_cast<int>(loads.extent(0)), walls = static_cast<int>(loads.extent(1));
  std::vector<WallLoad> out(static_cast<std::size_t>(walls));
  for (int k = 0; k < walls; ++k) {
    Real sums[6];
    for (int c = 0; c < 6; ++c) {
      Real total = 0;
      Kokkos::parallel_reduce(
          "talus::walls::load_sum", Kokkos::RangePolicy<ExecSpace>(0, n),
          KOKKOS_LAMBDA(const int i, Real& sum) {
            const WallLoad& l = loads(i, k);
            const Vec3& v = c < 3 ? l.force : l.torque;
            const int a = c % 3;
            sum += a == 0 ? v.x : (a == 1 ? v.y : v.z);
          },
          total);
      sums[c] = total;
    }
    out[static_cast<std::size_t>(k)] = {{sums[0], sums[1], sums[2]}, {sums[3], sums[4], sums[5]}};
  }
  return out;
}

}  // namespace talus
