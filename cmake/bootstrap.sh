#!/usr/bin/env bash
# Installs what talus needs on Debian 12 and builds Kokkos into .deps/.
#   cmake/bootstrap.sh [openmp|cuda|hip ...]     (default: openmp)
# Idempotent: Debian packages already present are not reinstalled, a Kokkos
# variant already installed in .deps/ is not rebuilt. A Kokkos of your own is
# used instead when Kokkos_ROOT (or CMAKE_PREFIX_PATH) points at it: then this
# script only installs the Debian packages.
# The machine's apt configuration is never touched: Kokkos' source comes from
# Debian's trilinos source package through a private source list and state
# folder under .deps/apt.
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
deps="$top/.deps"
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=(openmp)

log() { printf '[bootstrap] %s\n' "$*"; }
die() { printf '[bootstrap] error: %s\n' "$*" >&2; exit 1; }

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# --- Debian packages ---------------------------------------------------------
packages=(build-essential cmake pkg-config ca-certificates
          libeigen3-dev libhdf5-dev libcli11-dev libgtest-dev libgmock-dev
          libbenchmark-dev voro++-dev libtomlplusplus-dev
          python3 python3-numpy python3-matplotlib python3-h5py
          clang libclang-rt-14-dev)  # clang: libFuzzer for tests/fuzz/run_fuzz.sh
for v in "${variants[@]}"; do
  case "$v" in
    openmp|cuda) ;;
    hip) packages+=(hipcc) ;;
    *) die "unknown variant '$v' (accepted: openmp, cuda, hip)" ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  log "installing Debian packages: ${missing[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -q
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  log "Debian packages present"
fi

# --- Kokkos ------------------------------------------------------------------
if [ -n "${Kokkos_ROOT:-}" ]; then
  log "using your Kokkos at Kokkos_ROOT=$Kokkos_ROOT (nothing built)"
  exit 0
fi

kokkos_version=3.4.01
src="$deps/src/kokkos-$kokkos_version"
fetch_kokkos_source() {
  [ -f "$src/.extracted" ] && return 0
  local apt="$deps/apt"
  mkdir -p "$apt/lists/partial" "$apt/cache/archives/partial" "$apt/dl"
  echo 'deb-src http://deb.debian.org/debian bookworm main' > "$apt/sources.list"
  local opts=(-o "Dir::Etc::SourceList=$apt/sources.list" -o Dir::Etc::SourceParts=/dev/null
              -o "Dir::State=$apt" -o "Dir::State::Lists=$apt/lists" -o "Dir::Cache=$apt/cache"
              -o Debug::NoDropPrivs=true -o APT::Sandbox::User=root)
  log "fetching Debian's trilinos source (Kokkos $kokkos_version lives in packages/kokkos)"
  apt-get "${opts[@]}" -q update >/dev/null
  (cd "$apt/dl" && apt-get "${opts[@]}" -q source --download-only trilinos >/dev/null)
  local tarball
  tarball=$(ls "$apt"/dl/trilinos_*.orig.tar.gz | head -n 1)
  rm -rf "$src" "$deps/src/tmp" && mkdir -p "$deps/src/tmp"
  tar -xzf "$tarball" -C "$deps/src/tmp" --wildcards '*/packages/kokkos/*'
  mv "$deps"/src/tmp/*/packages/kokkos "$src"
  rm -rf "$deps/src/tmp" "$apt/dl"
  grep -q 'Kokkos_VERSION_MINOR 4' "$src/CMakeLists.txt" || die "trilinos' Kokkos is not $kokkos_version"
  # CUDA 13 and Hopper need small changes; harmless for the other backends.
  patch -d "$src" -p1 -s < "$top/cmake/kokkos-$kokkos_version-cuda13.patch"
  touch "$src/.extracted"
}

build_kokkos() {
  local variant=$1
  local prefix="$deps/kokkos-$variant" build="$deps/build/kokkos-$variant"
  if [ -f "$prefix/.installed" ]; then log "Kokkos $variant cached in $prefix"; return 0; fi
  fetch_kokkos_source
  local args=(-DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_STANDARD=17 -DCMAKE_INSTALL_PREFIX="$prefix"
              -DKokkos_ENABLE_SERIAL=ON -DKokkos_ENABLE_TESTS=OFF)
  case "$variant" in
    openmp) args+=(-DKokkos_ENABLE_OPENMP=ON) ;;
    cuda)   if ! command -v nvcc >/dev/null && [ -x /usr/local/cuda/bin/nvcc ]; then export PATH="$PATH:/usr/local/cuda/bin"; fi
            command -v nvcc >/dev/null || die "nvcc not found: install the CUDA toolkit (13.x) for the cuda variant"
            args+=(-DKokkos_ENABLE_CUDA=ON -DKokkos_ENABLE_CUDA_LAMBDA=ON -DKokkos_ARCH_HOPPER90=ON
                   -DCMAKE_CXX_COMPILER="$src/bin/nvcc_wrapper") ;;
    hip)    args+=(-DKokkos_ENABLE_HIP=ON -DKokkos_ARCH_VEGA908=ON -DCMAKE_CXX_COMPILER=hipcc) ;;
  esac
  log "building Kokkos $kokkos_version ($variant) into $prefix"
  rm -rf "$build"
  cmake -S "$src" -B "$build" "${args[@]}" > "$deps/kokkos-$variant.log" 2>&1 \
    || die "Kokkos $variant configure failed: see $deps/kokkos-$variant.log"
  cmake --build "$build" -j "$(nproc)" >> "$deps/kokkos-$variant.log" 2>&1 \
    || die "Kokkos $variant build failed: see $deps/kokkos-$variant.log"
  cmake --install "$build" >> "$deps/kokkos-$variant.log" 2>&1
  rm -rf "$build"
  touch "$prefix/.installed"
}

for v in "${variants[@]}"; do build_kokkos "$v"; done
log "done"
