// The backend works: kernels run on the default execution space, reductions and
// scans give exact integer results, views round-trip between host and device.
// Built for CUDA this is the GPU smoke test (see README, "GPU").
//
// Note for CUDA: nvcc refuses device lambdas inside a TEST body (a private
// member function), so every kernel launch lives in a free function.
#include <gtest/gtest.h>

#include <iostream>

#include "kernels/backend_info.hpp"
#include "kernels/config.hpp"

namespace {

// values(i) = 2 i on the device, then their sum.
double FillAndSum(talus::DeviceView<double*> values) {
  const int n = static_cast<int>(values.extent(0));
  Kokkos::parallel_for(
      "fill", Kokkos::RangePolicy<talus::ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) { values(i) = 2.0 * i; });
  double sum = 0.0;
  Kokkos::parallel_reduce(
      "sum", Kokkos::RangePolicy<talus::ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int i, double& acc) { acc += values(i); }, sum);
  return sum;
}

// offsets = exclusive scan of (i mod 3).
void ScanModThree(talus::DeviceView<int*> offsets) {
  const int n = static_cast<int>(offsets.extent(0));
  Kokkos::parallel_scan(
      "scan", Kokkos::RangePolicy<talus::ExecSpace>(0, n), KOKKOS_LAMBDA(const int i, int& partial, const bool final) {
        if (final) offsets(i) = partial;
        partial += (i % 3);
      });
}

TEST(Backend, ReportsKokkosVersionAndSpaces) {
  EXPECT_FALSE(talus::kokkos_version().empty());
  const auto spaces = talus::enabled_execution_spaces();
  ASSERT_FALSE(spaces.empty());
  EXPECT_EQ(spaces.front(), talus::default_execution_space());
  std::cout << "default execution space: " << spaces.front() << ", Kokkos " << talus::kokkos_version() << "\n";
}

TEST(Backend, ParallelForAndReduceAreExact) {
  const int n = 1 << 20;
  talus::DeviceView<double*> values("values", n);
  EXPECT_EQ(FillAndSum(values), static_cast<double>(n) * static_cast<double>(n - 1));
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), values);
  EXPECT_EQ(host(12345), 2.0 * 12345);
}

TEST(Backend, ExclusiveScanIsExact) {
  const int n = 100000;
  talus::DeviceView<int*> offsets("offsets", n + 1);
  ScanModThree(offsets);
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), offsets);
  int expected = 0;
  for (int i = 0; i < n; ++i) expected += i % 3;
  EXPECT_EQ(host(n), expected);
}

}  // namespace
