# talus_geometry: the host-only shape model (Eigen, voro++; no Kokkos):
# shapes and mass properties, erosion, packings, cross-sections. Kept apart
# from Kokkos so the CUDA build compiles it with the host compiler.
# One source per line.
add_library(talus_geometry STATIC
  convex_hull.cpp
  cross_section.cpp
  erosion.cpp
  mass_properties.cpp
  packing_report.cpp
  random_placement.cpp
  shape.cpp
  sphere_lattice.cpp
  voronoi_packing.cpp
)
target_include_directories(talus_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_geometry PUBLIC Eigen3::Eigen talus_voro)
talus_warnings(talus_geometry)

# talus_core: the scene description, the one pipeline from it to the step
# (core/simulation.hpp), each shape family's step variants in its own source,
# and the time loop. One source per line.
add_library(talus_core STATIC
  scene_description.cpp
  simulation.cpp
  impact_bound.cpp
  sphere_step.cpp
  polyhedral_step.cpp
  polyhedral_grains.cpp
  sphere_bed.cpp
  kernel_timer.cpp
  allocation_tracker.cpp
)
target_link_libraries(talus_core PUBLIC talus_geometry talus_kernels)
talus_warnings(talus_core)
