# The stability suite (ctest -L stability; tests/stability/README.md): hard
# cases, each with its quantitative criterion stated in the test and in the
# README. One executable for the engine's cases (one link, one discovery).
talus_add_test(test_stability LABEL stability LIBS talus_io SOURCES
  degenerate_geometry_test.cpp
  deep_overlap_test.cpp
  fast_impact_test.cpp
  awkward_shapes_test.cpp
  long_rest_test.cpp
  far_from_origin_test.cpp
  collapse_energy_test.cpp
)
# Runs talus on 1 and 2 threads (a host suite).
talus_add_host_test(test_stability_threads SOURCES thread_independence_test.cpp LIBS talus_scene DEPENDS talus LABEL stability)
