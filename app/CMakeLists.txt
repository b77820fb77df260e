# The `talus` command line and the host-side run-out analysis.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/version.hpp @ONLY)
add_executable(talus
  main.cpp
)
target_include_directories(talus PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(talus PRIVATE talus_io CLI11::CLI11)
talus_warnings(talus)
