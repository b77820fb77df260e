#!/usr/bin/env bash
# The README's test command: installs what is missing (cmake/bootstrap.sh),
# builds the default (OpenMP) variant with tests and runs the whole suite.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"
bash cmake/bootstrap.sh openmp
cmake --preset openmp -DTALUS_BUILD_TESTS=ON -DTALUS_WARNINGS_AS_ERRORS=ON
cmake --build --preset openmp -j "$(nproc)"
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-$(nproc)} OMP_PROC_BIND=false
ctest --preset openmp -j 1 --timeout 900
