#!/usr/bin/env bash
# Packs a build's test and bench binaries and talus (and the shared libraries
# the GPU machine may lack) into .carry/NAME.tar.xz for bench/gpu/*.sh.
#   bench/gpu/pack.sh [BUILD [NAME [talus]]]     (default build/cuda, gpu)
#   PACK_EXCLUDE='talus_.*|test_physics_bed' bench/gpu/pack.sh build/cuda head   (leaving some out)
# A third argument `talus` packs the talus command alone (a small carry, for
# bench/gpu/bench_scenes.sh beside another build's tarball).
# e.g. `bench/gpu/pack.sh build/gpu` (CUDA) and `bench/gpu/pack.sh build/poly
# openmp` (the OpenMP build, for CPU runs on that machine).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$top/build/cuda}
name=${2:-gpu}
only_talus=${3:-}
stage=$(mktemp -d)
mkdir -p "$stage/bin" "$stage/lib" "$top/.carry"
# Suites that run kernels (the host-only ones -- core geometry, analysis, io,
# cli -- prove nothing on a GPU and look for the source tree by its path here).
binaries=("$build"/tests/test_{backend,narrow_*,physics_*,polyhedra_*,core_step_pipeline} "$build"/tests/stability/test_stability "$build"/bench/talus_* "$build"/app/talus)
[ "$only_talus" = talus ] && binaries=("$build"/app/talus)
# PACK_EXCLUDE: an extended regex of binary names to leave out (a carry is
# at most 64 MiB: a CUDA build's suites and talus come to about 80 MB).
if [ -n "${PACK_EXCLUDE:-}" ]; then
  kept=()
  for f in "${binaries[@]}"; do [[ "$(basename "$f")" =~ ^(${PACK_EXCLUDE})$ ]] || kept+=("$f"); done
  binaries=("${kept[@]}")
fi
for f in "${binaries[@]}"; do
  [ -x "$f" ] && [ -f "$f" ] && cp "$f" "$stage/bin/"
done
# Libraries outside the C/C++ runtime and CUDA (HDF5, toml++, voro++ and theirs).
for f in "$stage"/bin/*; do
  ldd "$f" | awk '/=> \// {print $3}'
done | sort -u | grep -v -E '/(libc|libm|libdl|libpthread|librt|libresolv|libnsl|libutil|libanl|libstdc\+\+|libgcc_s|libcudart)\.so' |
  while read -r lib; do cp -L "$lib" "$stage/lib/"; done
# The kernel timer (bench/tools/kernel_timer.cpp), if built.
[ -f "$build/bench/libtalus_kernel_timer.so" ] && cp "$build/bench/libtalus_kernel_timer.so" "$stage/lib/"
tar -C "$stage" -cJf "$top/.carry/$name.tar.xz" bin lib
rm -rf "$stage"
ls -la "$top/.carry/$name.tar.xz"
