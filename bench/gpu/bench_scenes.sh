#!/usr/bin/env bash
# talus bench on the GPU machine: the standard scenes (configs/bench/), each
# result as JSON and as a measurement of the cost model, packed into
# $OUT/bench_results.tar.gz.
#   bash bench/gpu/bench_scenes.sh [TARBALL [SECONDS]]   (.carry/TARBALL.tar.xz, default bench,
#                                                       from bench/gpu/pack.sh build/cuda bench talus)
# In order, while SECONDS of wall time (default 540) last: the MechSys-
# equivalent column from its packing; the H = 2 cm column's mid-collapse
# checkpoint (bench/make_bench_checkpoints.sh) and the bench from it; the
# H = 10 cm column from its packing; the 1e5 octahedra in the drum from
# their placement; the H = 10 cm checkpoint, as far as
# time allows (its run directory goes back to $OUT, to go on with later);
# then bench/scaling.py, as far as time allows.
set -uo pipefail
name=${1:-bench}
budget=${2:-540}
root=/tmp/talus-bench
# At most 8 files come back from a device call: the results go to one
# directory, packed into $OUT/bench_results.tar.gz at the end.
back=${OUT:-$root/out}
out=$root/results
mkdir -p "$root" "$out" "$back"
tar -C "$root" -xJf ".carry/$name.tar.xz" || { echo "cannot unpack .carry/$name.tar.xz"; exit 1; }
export LD_LIBRARY_PATH=$root/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
export TALUS_COST_MODEL=$out/cost_model.toml
talus=$root/bin/talus
start=$(date +%s)
left() { echo $((budget - ($(date +%s) - start))); }
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | sed 's/^/card: /' | tee "$out/card.txt"
"$talus" --version | tee -a "$out/card.txt"
bench() {  # NAME SCENE [args...]
  local n=$1 scene=$2; shift 2
  echo "== $n ($(left) s left)"
  timeout "$(left)" "$talus" bench "$scene" "$@" --json "$out/$n.json" --record-cost > "$out/$n.txt" 2> "$out/$n.err"
  echo "rc=$?"; cat "$out/$n.txt"
}
bench mechsys_equivalent configs/bench/mechsys_equivalent.toml --warmup 200 --steps 2000 --profile-steps 200
[ "$(left)" -gt 60 ] && timeout "$(left)" bash bench/make_bench_checkpoints.sh --talus "$talus" --out "$root/runs" \
  column_H2cm > "$out/checkpoint_H2cm.log" 2>&1
echo "H2 checkpoint rc=$?"; grep -v '^t = ' "$out/checkpoint_H2cm.log" | tail -3
[ -f "$root/runs/column_H2cm/checkpoint.done" ] && [ "$(left)" -gt 30 ] &&
  bench column_H2cm configs/bench/column_H2cm.toml --from "$root/runs/column_H2cm/checkpoint.bin" \
    --warmup 200 --steps 2000 --profile-steps 200
[ "$(left)" -gt 60 ] && bench column_H10cm_packing configs/bench/column_H10cm.toml --warmup 100 --steps 1000 --profile-steps 200
[ "$(left)" -gt 90 ] && bench drum_octahedra_1e5 configs/bench/drum_octahedra_1e5.toml --warmup 20 --steps 200 --profile-steps 50
if [ "$(left)" -gt 90 ]; then
  bash bench/make_bench_checkpoints.sh --talus "$talus" --out "$root/runs" --stop-after $(( $(left) - 40 )) \
    column_H10cm > "$out/checkpoint_H10cm.log" 2>&1
  echo "H10 checkpoint rc=$?"; grep -v '^t = ' "$out/checkpoint_H10cm.log" | tail -3
  tar -C "$root/runs" -cf "$out/column_H10cm_run.tar" column_H10cm/checkpoint.bin column_H10cm/checkpoint.done 2>/dev/null
fi
if [ "$(left)" -gt 60 ]; then
  timeout "$(left)" python3 bench/scaling.py run --talus "$talus" --out "$out/scaling" --steps 200 > "$out/scaling.log" 2>&1
  echo "scaling rc=$?"; cat "$out/scaling.log"
fi
echo "done with $(left) s left"
tar -C "$root" -czf "$back/bench_results.tar.gz" results && ls -la "$back"
