#!/usr/bin/env bash
# Runs one scene for several packing seeds and analyses each run, so that two
# backends (or two builds) can be compared statistically with compare.py:
#   bench/agreement/ensemble.sh TALUS SCENE OUTDIR SEED... [-- --set key=value ...]
# writes OUTDIR/seed_<k>/ (run.h5, runout.json, runout_directions.csv) and
# OUTDIR/timings.txt (wall seconds per seed).
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 TALUS SCENE OUTDIR SEED... [-- --set key=value ...]" >&2
  exit 2
fi
talus=$1 scene=$2 out=$3
shift 3
seeds=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do seeds+=("$1"); shift; done
[ $# -gt 0 ] && shift
mkdir -p "$out"
: > "$out/timings.txt"
for k in "${seeds[@]}"; do
  dir="$out/seed_$k"
  start=$(date +%s%N)
  "$talus" run "$scene" --set simulation.seed="$k" "$@" --out "$dir" --force > "$dir.log" 2>&1 ||
    { echo "seed $k: talus run failed, see $dir.log" >&2; tail -5 "$dir.log" >&2; exit 1; }
  "$talus" analyze "$dir" > "$dir.analyze.log" 2>&1 ||
    { echo "seed $k: talus analyze failed, see $dir.analyze.log" >&2; exit 1; }
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  echo "seed $k $((ms / 1000)).$(printf '%03d' $((ms % 1000))) s" | tee -a "$out/timings.txt"
done
