#!/usr/bin/env bash
# The README's test command: installs what is missing (cmake/bootstrap.sh),
# builds the default (OpenMP) variant with tests and runs the whole suite.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"
bash cmake/bootstrap.sh openmp
# Each suite that runs the engine uses $threads OpenMP threads and takes as
# many of ctest's slots; one-core checks share the rest (tests/CMakeLists.txt).
cores=$(nproc)
threads=${OMP_NUM_THREADS:-$(( cores < 2 ? cores : 2 ))}
cmake --preset openmp -DTALUS_BUILD_TESTS=ON -DTALUS_WARNINGS_AS_ERRORS=ON -DTALUS_TEST_THREADS="$threads"
cmake --build --preset openmp -j "$cores"
export OMP_NUM_THREADS=$threads OMP_PROC_BIND=false
ctest --preset openmp -j "$cores" --timeout 900
