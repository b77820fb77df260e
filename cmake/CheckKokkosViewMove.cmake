# Refuses, at configure time, a Kokkos in which assigning a View from a
# temporary crashes: every talus run does it at its first step. Kokkos'
# development branch of mid-2025 (4.6.99, commit 28848df) does (SIGSEGV in
# SharedAllocationRecord::decrement); its releases do not. Run only where the
# check can run here: Kokkos without a GPU backend.
if(NOT DEFINED TALUS_KOKKOS_VIEW_MOVE_CHECKED_FOR OR NOT TALUS_KOKKOS_VIEW_MOVE_CHECKED_FOR STREQUAL "${Kokkos_DIR}")
  if(Kokkos_DEVICES MATCHES "CUDA|HIP|SYCL|OPENMPTARGET")
    set(talus_view_move "not checked (a GPU backend)")
  else()
    try_run(talus_view_move_run talus_view_move_compiles ${CMAKE_BINARY_DIR}/kokkos_view_move_check
            ${CMAKE_CURRENT_LIST_DIR}/checks/view_move.cpp
            LINK_LIBRARIES Kokkos::kokkos
            CMAKE_FLAGS -DCMAKE_CXX_STANDARD=${CMAKE_CXX_STANDARD}
            COMPILE_OUTPUT_VARIABLE talus_view_move_compile_log
            RUN_OUTPUT_VARIABLE talus_view_move_run_log)
    if(NOT talus_view_move_compiles)
      message(FATAL_ERROR "Kokkos at ${Kokkos_DIR}: a ten-line Kokkos program (cmake/checks/view_move.cpp) does not "
                          "compile against it:\n${talus_view_move_compile_log}")
    endif()
    if(NOT talus_view_move_run EQUAL 0)
      message(FATAL_ERROR "Kokkos ${Kokkos_VERSION} at ${Kokkos_DIR}: assigning a View from a temporary "
                          "crashes or fails (cmake/checks/view_move.cpp exits with '${talus_view_move_run}'), so "
                          "every talus run would crash at its first step. Use a Kokkos release (3.4 to 4.6.01 "
                          "were tested: README.md, 'Your own Kokkos'), or leave Kokkos_ROOT unset for the one "
                          "cmake/bootstrap.sh builds.")
    endif()
    set(talus_view_move "passed")
  endif()
  message(STATUS "Kokkos View move-assignment check: ${talus_view_move}")
  set(TALUS_KOKKOS_VIEW_MOVE_CHECKED_FOR "${Kokkos_DIR}" CACHE INTERNAL "Kokkos whose View move check passed")
endif()
