// The backend works: kernels run on the default execution space, reductions and
// scans give exact integer results, views round-trip between host and device.
// Built for CUDA this is the GPU smoke test (see README, "GPU").
#include <gtest/gtest.h>

#include "kernels/backend_info.hpp"
#include "kernels/config.hpp"

namespace {

TEST(Backend, ReportsKokkosVersionAndSpaces) {
  EXPECT_FALSE(talus::kokkos_version().empty());
  const auto spaces = talus::enabled_execution_spaces();
  ASSERT_FALSE(spaces.empty());
  EXPECT_EQ(spaces.front(), talus::default_execution_space());
  std::cout << "default execution space: " << spaces.front() << ", Kokkos " << talus::kokkos_version()
            << "\n";
}

TEST(Backend, ParallelForAndReduceAreExact) {
  const int n = 1 << 20;
  talus::DeviceView<double*> values("values", n);
  Kokkos::parallel_for(
      "fill", Kokkos::RangePolicy<talus::ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) { values(i) = 2.0 * i; });
  double sum = 0.0;
  Kokkos::parallel_reduce(
      "sum", Kokkos::RangePolicy<talus::ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i, double& acc) { acc += values(i); }, sum);
  EXPECT_EQ(sum, static_cast<double>(n) * static_cast<double>(n - 1));

  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), values);
  EXPECT_EQ(host(12345), 2.0 * 12345);
}

TEST(Backend, ExclusiveScanIsExact) {
  const int n = 100000;
  talus::DeviceView<int*> offsets("offsets", n + 1);
  Kokkos::parallel_scan(
      "scan", Kokkos::RangePolicy<talus::ExecSpace>(0, n + 1), KOKKOS_LAMBDA(const int i, int& partial, const bool final) {
        if (final) offsets(i) = partial;
        partial += (i % 3);
      });
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), offsets);
  int expected = 0;
  for (int i = 0; i < n; ++i) expected += i % 3;
  EXPECT_EQ(host(n), expected);
}

}  // namespace
