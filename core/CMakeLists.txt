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
  shape.cpp
  voronoi_packing.cpp
)
target_include_directories(talus_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_geometry PUBLIC Eigen3::Eigen talus_voro)
talus_warnings(talus_geometry)

# talus_core: the time loop that drives the kernels, and everything above.
# One source per line.
add_library(talus_core STATIC
  simulation.cpp
  sphere_bed.cpp
)
target_link_libraries(talus_core PUBLIC talus_geometry talus_kernels)
talus_warnings(talus_core)

# talus_polyhedra: the polyhedral step's host side (shape tables from core
# shapes, Voronoi packings as grain state, the step variants). Its own target
# so that talus_core users do not compile the polyhedral kernels.
add_library(talus_polyhedra STATIC polyhedral_grains.cpp)
target_link_libraries(talus_polyhedra PUBLIC talus_core)
talus_warnings(talus_polyhedra)
