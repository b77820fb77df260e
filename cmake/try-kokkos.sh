#!/usr/bin/env bash
# talus against another Kokkos, OpenMP: builds that Kokkos from its source
# tree (a release or a clone; nothing of it enters this repository), builds
# talus and the suites named below against it, and runs the checks that an
# ABI or configuration mismatch breaks first.
#   bash cmake/try-kokkos.sh KOKKOS_SOURCE_DIR [WORK_DIR]     (WORK_DIR default /tmp/talus-kokkos-<version>)
# A Kokkos already installed: KOKKOS_ROOT=/its/prefix bash cmake/try-kokkos.sh - [WORK_DIR]
set -euo pipefail
src=${1:?Kokkos source directory, or - with KOKKOS_ROOT set}
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=$(nproc)
suites=(test_backend test_physics_determinism test_narrow_shape_table test_polyhedra_pile)
if [ "$src" = - ]; then
  prefix=${KOKKOS_ROOT:?set KOKKOS_ROOT to the installed Kokkos}
  work=${2:-/tmp/talus-kokkos-installed}
  mkdir -p "$work"
else
  version=$(sed -n 's/^set(Kokkos_VERSION_\(MAJOR\|MINOR\|PATCH\) \([0-9]*\))/\2/p' "$src/CMakeLists.txt" | paste -sd.)
  work=${2:-/tmp/talus-kokkos-$version}
  prefix=$work/kokkos
  mkdir -p "$work"
  if [ ! -e "$prefix/.installed" ]; then
    echo "[try-kokkos] Kokkos $version from $src (OpenMP + Serial) into $prefix"
    cmake -S "$src" -B "$work/kokkos-build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix" \
      -DKokkos_ENABLE_OPENMP=ON -DKokkos_ENABLE_SERIAL=ON -DKokkos_ENABLE_TESTS=OFF > "$work/kokkos-configure.log"
    cmake --build "$work/kokkos-build" -j "$jobs" > "$work/kokkos-build.log"
    cmake --install "$work/kokkos-build" > /dev/null
    touch "$prefix/.installed"
  fi
fi
echo "[try-kokkos] talus against $prefix in $work/talus"
cmake -S "$top" -B "$work/talus" -DCMAKE_BUILD_TYPE=Release -DKokkos_ROOT="$prefix" -DTALUS_BUILD_TESTS=ON \
  -DTALUS_WARNINGS_AS_ERRORS=ON > "$work/talus-configure.log" 2>&1 ||
  { tail -n 20 "$work/talus-configure.log"; echo "[try-kokkos] failed: talus does not configure against $prefix" >&2; exit 1; }
cmake --build "$work/talus" -j "$jobs" --target talus "${suites[@]}"
export OMP_PROC_BIND=false OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
talus=$work/talus/app/talus
"$talus" --version
"$talus" selftest
"$talus" run "$top/configs/default.toml" --set simulation.duration=0.05 --out "$work/default" --force
"$talus" analyze "$work/default" --no-plots > /dev/null
for suite in "${suites[@]}"; do
  "$work/talus/tests/$suite" --gtest_brief=1
done
echo "[try-kokkos] passed: talus, its default scene and ${suites[*]} on $("$talus" --version | sed -n 2p)"
