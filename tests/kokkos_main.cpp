// GoogleTest main for every talus suite: Kokkos lives for the whole process.
#include <Kokkos_Core.hpp>
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // Without OMP_PROC_BIND, Kokkos' OpenMP backend prints a warning on start;
  // ctest's test discovery (--gtest_list_tests) would read its lines as test
  // names. Tests need no thread binding: default it to false (a value the
  // caller set is kept).
  setenv("OMP_PROC_BIND", "false", 0);
  Kokkos::ScopeGuard kokkos(argc, argv);
  return RUN_ALL_TESTS();
}
