// KernelTimer charges each kernel its own run: on a GPU a launch returns at
// once, so a timer without fences would record the launch and hand the run to
// whatever blocks next. Built into test_backend, the suite CI compiles for CUDA.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <type_traits>

#include "core/kernel_timer.hpp"
#include "kernels/config.hpp"

namespace {

// A dependent multiply-add chain per entry: long enough on either kind of
// space that its run dwarfs its launch (about 0.1 ms on an H100, 50 ms on two
// CPU cores), short on both.
void SlowThenQuick(talus::DeviceView<double*> values) {
  const int n = static_cast<int>(values.extent(0));
  const int chain = std::is_same_v<talus::ExecSpace::memory_space, Kokkos::HostSpace> ? (1 << 12) : (1 << 17);
  Kokkos::parallel_for(
      "talus_test::slow", Kokkos::RangePolicy<talus::ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
        double x = 1.0 + 1e-9 * i;
        for (int k = 0; k < chain; ++k) x = x * 0.999999 + 1e-7;
        values(i) = x;
      });
  Kokkos::parallel_for(
      "talus_test::quick", Kokkos::RangePolicy<talus::ExecSpace>(0, 1),
      KOKKOS_LAMBDA(const int i) { values(i) += 1.0; });
}

const talus::KernelTime* Row(const std::vector<talus::KernelTime>& rows, const std::string& name) {
  for (const talus::KernelTime& r : rows)
    if (r.name == name) return &r;
  return nullptr;
}

TEST(KernelTimer, AKernelsTimeIsItsRunNotItsLaunch) {
  talus::DeviceView<double*> values("values", 1 << 14);
  SlowThenQuick(values);  // warm-up: first-launch costs out of the window
  Kokkos::fence();
  talus::KernelTimer timer;
  timer.start();
  const auto start = std::chrono::steady_clock::now();
  SlowThenQuick(values);
  Kokkos::fence();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  timer.stop();
  const auto rows = timer.times();
  const talus::KernelTime* slow = Row(rows, "talus_test::slow");
  const talus::KernelTime* quick = Row(rows, "talus_test::quick");
  ASSERT_NE(slow, nullptr);
  ASSERT_NE(quick, nullptr);
  EXPECT_EQ(slow->calls, 1);
  EXPECT_EQ(quick->calls, 1);
  // The slow kernel's row holds most of the window, the quick one's does not
  // inherit it.
  EXPECT_GT(slow->seconds, 0.5 * wall) << "wall " << wall << " s";
  EXPECT_LT(quick->seconds, 0.5 * slow->seconds);
}

}  // namespace
