# The `talus` command line and the host-side run-out analysis.
# Run-out analysis (host only, no Kokkos): a library so tests link it too.
add_library(talus_analysis STATIC
  analysis/runout.cpp
)
target_include_directories(talus_analysis PUBLIC ${PROJECT_SOURCE_DIR})
talus_warnings(talus_analysis)

configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/version.hpp @ONLY)
# The commit a build is made from, stamped at every build (results carry it).
add_custom_target(talus_commit_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/app/commit.hpp -P ${PROJECT_SOURCE_DIR}/cmake/commit_header.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/app/commit.hpp
  COMMENT "Stamping the commit")
add_executable(talus
  main.cpp
  threads_option.cpp
  predicted_cost.cpp
  cmd_analyze.cpp
  cmd_bench.cpp
  cmd_inspect.cpp
  cmd_run.cpp
  cmd_sweep.cpp
  cmd_report.cpp
  sweep_task.cpp
  sweep_local.cpp
  child_process.cpp
)
target_include_directories(talus PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(talus PRIVATE talus_io talus_analysis CLI11::CLI11)
add_dependencies(talus talus_commit_header)
talus_warnings(talus)
