# talus_kernels: Kokkos device code. Knows nothing of files or scenes: it sees
# plain views and a physics policy. Headers live under kernels/ and are
# included as <kernels/...>.
add_library(talus_kernels STATIC
  backend_info.cpp
)
target_include_directories(talus_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_kernels PUBLIC Kokkos::kokkos)
talus_warnings(talus_kernels)
