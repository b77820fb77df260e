# Benchmarks (Google Benchmark) and performance/accuracy studies. Results are
# recorded with the machine they ran on in bench/README.md; never timed in tests.
find_package(benchmark REQUIRED)

add_executable(talus_packing_figures packing_figures.cpp)
target_link_libraries(talus_packing_figures PRIVATE talus_core)
talus_warnings(talus_packing_figures)

add_executable(talus_polyhedra_column polyhedra_column.cpp)
target_link_libraries(talus_polyhedra_column PRIVATE talus_core)
talus_warnings(talus_polyhedra_column)

# Kokkos Tools library timing every kernel by name (bench/tools/kernel_timer.cpp):
#   KOKKOS_PROFILE_LIBRARY=<build>/bench/libtalus_kernel_timer.so talus ...
add_library(talus_kernel_timer SHARED tools/kernel_timer.cpp)
talus_warnings(talus_kernel_timer)

# The frames of a run file without its shape tables (bench/tools/run_frames.cpp):
# bench/gpu/paper_column.sh returns a long run's pieces so.
add_executable(talus_run_frames tools/run_frames.cpp)
target_link_libraries(talus_run_frames PRIVATE talus_io)
talus_warnings(talus_run_frames)

# Narrow-phase micro-benchmarks: the feature distance routines, one grain
# pair's listing and evaluation, steps with and without a relisting.
add_executable(talus_narrow_phase_bench narrow_phase_bench.cpp)
target_link_libraries(talus_narrow_phase_bench PRIVATE talus_core benchmark::benchmark)
talus_warnings(talus_narrow_phase_bench)

# Broad-phase micro-benchmarks: binning and the candidate pair list build.
add_executable(talus_binning_bench binning_bench.cpp)
target_link_libraries(talus_binning_bench PRIVATE talus_core benchmark::benchmark)
talus_warnings(talus_binning_bench)
