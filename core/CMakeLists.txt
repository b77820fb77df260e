# talus_core: host model (Eigen): shapes and mass properties, packings, the
# time loop that drives the kernels.
add_library(talus_core INTERFACE)
target_link_libraries(talus_core INTERFACE talus_kernels Eigen3::Eigen talus_voro)
