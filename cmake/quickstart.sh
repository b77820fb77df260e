#!/usr/bin/env bash
# The README's main command: installs what is missing, builds talus (OpenMP)
# and runs the default scene with its run-out analysis.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"
bash cmake/bootstrap.sh openmp
cmake --preset openmp
cmake --build --preset openmp --target talus -j "$(nproc)"
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-$(nproc)} OMP_PROC_BIND=${OMP_PROC_BIND:-spread} OMP_PLACES=${OMP_PLACES:-threads}
talus=build/openmp/app/talus
"$talus" --version
"$talus" selftest
# The default scene (configs/default.toml): a small square column collapse.
out=${TALUS_OUT:-runs/default}
"$talus" run configs/default.toml --out "$out" --force
# Its run-out analysis: table on screen, runout.json/csv and PNG plots in $out.
"$talus" analyze "$out"
echo "[quickstart] results in $out: run.h5 (open run.xdmf in ParaView), runout.json, *.png"
