# GoogleTest suites. talus_add_test(name SOURCES a.cpp ... LIBS lib ...)
# builds one executable whose main initialises Kokkos (tests/kokkos_main.cpp).
# Discovery happens when ctest runs, so a CUDA build links here without a GPU.
include(GoogleTest)

# ctest -j N schedules by PROCESSORS: a suite that steps the engine (or runs
# talus) uses TALUS_TEST_THREADS OpenMP threads and is given that many slots,
# so it runs beside nothing on a machine of that many cores; the one-core
# checks (fuzzing, the report, the Slurm test, which mostly waits on its
# scheduler) take one slot and run side by side.
set(TALUS_TEST_THREADS 2 CACHE STRING "ctest slots of a suite that runs the engine (cmake/run-tests.sh sets OMP_NUM_THREADS to match)")

# Paths the suites need, as a generated header rather than -D string flags
# (Kokkos' compiler launcher drops the quotes of string definitions).
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/test_paths.hpp CONTENT
"#pragma once
#define TALUS_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\"
#define TALUS_BINARY \"$<TARGET_FILE:talus>\"
")

add_library(talus_test_main STATIC kokkos_main.cpp)
target_link_libraries(talus_test_main PUBLIC GTest::gtest talus_kernels)

function(talus_add_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE talus_test_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_BINARY_DIR}/tests/generated)
  talus_warnings(${name})
  set(label)
  if(T_LABEL)
    set(label LABELS ${T_LABEL})
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" PROCESSORS ${TALUS_TEST_THREADS} ${label})
endfunction()

# talus_add_test(... LABEL stability), and talus_add_host_test's, labels
# every test of the suite.

# talus_add_host_test(name SOURCES ... LIBS ...): a suite of host-only code
# (no Kokkos): plain GoogleTest main, so GPU builds compile it with the host
# compiler instead of nvcc/hipcc.
# Left out where TALUS_BUILD_HOST_TESTS is off (.ci/run's GPU variants: the
# host compiler alone compiles them, as in the OpenMP build). DEPENDS: targets
# the suite runs (the talus executable).
function(talus_add_host_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS;DEPENDS" ${ARGN})
  if(NOT TALUS_BUILD_HOST_TESTS)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  if(T_DEPENDS)
    add_dependencies(${name} ${T_DEPENDS})
  endif()
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_BINARY_DIR}/tests/generated ${PROJECT_SOURCE_DIR}/tests)
  talus_warnings(${name})
  set(label)
  if(T_LABEL)
    set(label LABELS ${T_LABEL})
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" PROCESSORS ${TALUS_TEST_THREADS} ${label})
endfunction()

talus_add_test(test_backend SOURCES backend_test.cpp core/kernel_timer_test.cpp LIBS talus_core)
talus_add_host_test(test_runout SOURCES analysis/runout_test.cpp LIBS talus_analysis)
talus_add_host_test(test_core_shape SOURCES core/shape_test.cpp LIBS talus_geometry)
talus_add_host_test(test_core_mass_properties SOURCES core/mass_properties_test.cpp LIBS talus_geometry)
talus_add_test(test_physics_impact SOURCES physics/sphere_impact_test.cpp LIBS talus_core)
talus_add_test(test_physics_moving_wall SOURCES physics/moving_wall_test.cpp LIBS talus_core)
talus_add_test(test_physics_mesh_wall SOURCES physics/mesh_wall_test.cpp LIBS talus_core)
talus_add_test(test_core_step_pipeline SOURCES core/step_pipeline_test.cpp LIBS talus_io)
talus_add_host_test(test_core_erosion SOURCES core/erosion_test.cpp LIBS talus_geometry)
talus_add_host_test(test_core_cross_section SOURCES core/cross_section_test.cpp LIBS talus_geometry)
talus_add_host_test(test_core_voronoi_packing SOURCES core/voronoi_packing_test.cpp LIBS talus_geometry)
talus_add_test(test_narrow_distance SOURCES narrow/feature_distance_test.cpp)
talus_add_test(test_narrow_pairs SOURCES narrow/feature_pairs_test.cpp)
talus_add_test(test_narrow_shape_table SOURCES narrow/shape_table_test.cpp)
talus_add_test(test_polyhedra_placed SOURCES polyhedra/placed_contacts_test.cpp LIBS talus_core)
talus_add_test(test_polyhedra_cubes SOURCES polyhedra/cube_physics_test.cpp LIBS talus_core)
talus_add_host_test(test_io_scene SOURCES io/scene_parser_test.cpp LIBS talus_scene)
talus_add_host_test(test_io_accuracy_findings SOURCES io/accuracy_findings_test.cpp LIBS talus_scene)
talus_add_test(test_io_sphere_bed SOURCES io/sphere_bed_scene_test.cpp LIBS talus_io)
talus_add_host_test(test_io_cost_model SOURCES io/cost_model_test.cpp LIBS talus_scene)
talus_add_host_test(test_io_triangle_mesh_file SOURCES io/triangle_mesh_file_test.cpp LIBS talus_scene)
talus_add_host_test(test_io_shape_scene SOURCES io/shape_scene_test.cpp LIBS talus_scene)
talus_add_test(test_io_mesh_wall SOURCES io/mesh_wall_scene_test.cpp LIBS talus_io)
talus_add_host_test(test_core_random_placement SOURCES core/random_placement_test.cpp LIBS talus_geometry)
talus_add_test(test_io_watchdog SOURCES io/watchdog_test.cpp LIBS talus_io)
talus_add_test(test_io_memory_estimate SOURCES io/memory_estimate_test.cpp LIBS talus_io)
talus_add_test(test_io_time_step_choice SOURCES io/time_step_choice_test.cpp LIBS talus_io)
talus_add_host_test(test_io_output SOURCES io/h5_writer_test.cpp io/checkpoint_test.cpp LIBS talus_scene)
talus_add_test(test_physics_oblique SOURCES physics/oblique_impact_test.cpp LIBS talus_core)
talus_add_test(test_physics_incline SOURCES physics/incline_test.cpp LIBS talus_core)
talus_add_test(test_physics_energy SOURCES physics/energy_balance_test.cpp LIBS talus_core)
talus_add_test(test_physics_determinism SOURCES physics/determinism_test.cpp LIBS talus_core)
talus_add_test(test_physics_broad_phase SOURCES physics/broad_phase_test.cpp LIBS talus_core)
talus_add_test(test_physics_bed SOURCES physics/bed_settling_test.cpp LIBS talus_core)
talus_add_test(test_physics_periodic SOURCES physics/periodic_test.cpp LIBS talus_core)
talus_add_test(test_polyhedra_pile SOURCES polyhedra/voronoi_pile_test.cpp LIBS talus_core)
talus_add_test(test_polyhedra_history SOURCES polyhedra/feature_history_test.cpp LIBS talus_core)
add_subdirectory(stability)
talus_add_host_test(test_app_cli SOURCES app/cli_test.cpp LIBS talus_scene DEPENDS talus)
talus_add_host_test(test_app_sweep SOURCES app/sweep_cli_test.cpp LIBS talus_scene DEPENDS talus)
talus_add_host_test(test_io_sweep SOURCES io/sweep_test.cpp LIBS talus_scene)
if(TALUS_BUILD_HOST_TESTS)
  find_program(TALUS_TEST_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(TALUS_TEST_PYTHON NAMES python3)
  # A sweep through a real Slurm started for the test (tests/slurm/README.md): ctest -L slurm.
  add_test(NAME Slurm.SweepRequeuesAndMatchesALocalSweep
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/sweep_on_slurm.sh $<TARGET_FILE:talus>)
  set_tests_properties(Slurm.SweepRequeuesAndMatchesALocalSweep PROPERTIES LABELS slurm PROCESSORS 1 TIMEOUT 900)
  # The paper's qualitative findings on a coarse square column at three heights (configs/sweeps/ci_reduced.toml).
  add_test(NAME Reproduction.ReducedSquareStudy
           COMMAND ${TALUS_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reproduction/reduced_study.py $<TARGET_FILE:talus>)
  set_tests_properties(Reproduction.ReducedSquareStudy PROPERTIES LABELS reproduction PROCESSORS ${TALUS_TEST_THREADS} TIMEOUT 900)
  # The scene parser, the checkpoint reader and the triangle mesh reader fuzzed for 20 s each (tests/fuzz/run_fuzz.sh; Debian's clang).
  add_test(NAME Fuzz.SceneParserAndCheckpointReader COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh 20)
  set_tests_properties(Fuzz.SceneParserAndCheckpointReader PROPERTIES LABELS fuzz PROCESSORS 1 TIMEOUT 600)
  # The study report (app/plots/report.py) on a synthetic study of known finite-size scaling.
  add_test(NAME Report.SyntheticStudy COMMAND ${TALUS_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.py)
  set_tests_properties(Report.SyntheticStudy PROPERTIES PROCESSORS 1)
  # bench/accuracy/study.py stability: the probe, its counts in findings.toml and talus inspect's line.
  add_test(NAME Accuracy.StabilityProbe
           COMMAND ${TALUS_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/accuracy/test_stability_probe.py $<TARGET_FILE:talus>)
  set_tests_properties(Accuracy.StabilityProbe PROPERTIES PROCESSORS 1 ENVIRONMENT "OMP_NUM_THREADS=1")
endif()
