#!/usr/bin/env bash
# A short GPU check for a short machine hold (about 4 minutes): the polyhedral
# step's rate on the paper's 25k column, the polyhedral and narrow-phase
# suites on CUDA, and as many seeds of the default-scene ensemble
# (bench/agreement/) as fit; results to $OUT.
#   bash bench/gpu/quick.sh        (after bench/gpu/pack.sh build/gpu)
set -uo pipefail
r=/tmp/talus-gpu
mkdir -p "$r" && tar -C "$r" -xJf .carry/gpu.tar.xz
export LD_LIBRARY_PATH=$r/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv
timeout 80 "$r/bin/talus_polyhedra_column" settle=20 steps=400
for t in "$r"/bin/test_narrow_pairs "$r"/bin/test_polyhedra_placed "$r"/bin/test_polyhedra_cubes \
         "$r"/bin/test_polyhedra_history "$r"/bin/test_polyhedra_pile; do
  [ -x "$t" ] || continue
  timeout 50 "$t" > "/tmp/$(basename "$t").log" 2>&1
  echo "$(basename "$t") rc=$? ok=$(grep -c '^\[       OK \]' "/tmp/$(basename "$t").log")"
done
timeout 90 bash bench/agreement/ensemble.sh "$r/bin/talus" configs/default.toml "$r/ens" 1 2 3 4 5 6 7 8
[ -n "${OUT:-}" ] && tar -C "$r" -czf "$OUT/ensemble_cuda.tar.gz" --exclude '*.h5' --exclude '*.xdmf' --exclude '*.bin' ens
