# talus_core: host model (Eigen): shapes and mass properties, packings, the
# time loop that drives the kernels. One source per line.
add_library(talus_core STATIC
  convex_hull.cpp
  cross_section.cpp
  erosion.cpp
  mass_properties.cpp
  packing_report.cpp
  shape.cpp
  simulation.cpp
  sphere_bed.cpp
  voronoi_packing.cpp
)
target_include_directories(talus_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_core PUBLIC talus_kernels Eigen3::Eigen talus_voro)
talus_warnings(talus_core)

# talus_polyhedra: the polyhedral step's host side (shape tables from core
# shapes, Voronoi packings as grain state, the step variants). Its own target
# so that talus_core users do not compile the polyhedral kernels.
add_library(talus_polyhedra STATIC polyhedral_grains.cpp)
target_link_libraries(talus_polyhedra PUBLIC talus_core)
talus_warnings(talus_polyhedra)
