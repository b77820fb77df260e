#!/usr/bin/env bash
# The GPU machine's job for issue 5: the polyhedral step's rate and kernel
# profile on the paper's 25k column, the kernel suites on CUDA, the CUDA half
# of the default-scene ensemble, a step-for-step CUDA/OpenMP comparison of the
# 25k column, and the paper's square column (5 cm, H = 10 cm, 24 999 grains,
# paper-equivalent contacts and dt = 4.5e-7 s, docs/contact_model.md) released on the
# base, in pieces that each end with a clean checkpoint (--stop-after).
#   bash bench/gpu/paper_column.sh start  [SECONDS]  unpack, measure, run the column for what is left
#   bash bench/gpu/paper_column.sh more   [SECONDS]  resume the column for SECONDS
#   bash bench/gpu/paper_column.sh short  [SECONDS]  a short hold: rate, profile and companions, no column
#   bash bench/gpu/paper_column.sh probe  [SECONDS]  rate and profile of both parallelisms, then the column
# Every call runs the column as a new piece (a probe from the start: two),
# a run directory of its own (segments/seg_STEP, STEP the step it starts
# at), resumed from the newest piece's checkpoint on this machine while it
# stays warm, else from .carry/square_H10.checkpoint.xz, else from the
# start. Each call returns to $OUT its last piece's checkpoint
# (square_H10.checkpoint.xz: put it in .carry/ for the next call), the
# frames of its run.h5 without the shape tables (seg_STEP_frames.h5.xz,
# bench/tools/run_frames.cpp) and the logs; a file over 15 MB comes in parts
# (.00, .01, ...: `cat` them). The pieces, kept in order, are analysed
# together here: `talus analyze PIECE_0 PIECE_1 ...` (app/cmd_analyze.cpp).
# Binaries come from .carry/gpu.tar.xz (bench/gpu/pack.sh build/gpu) and, for the OpenMP
# half of the comparison, .carry/openmp.tar.xz (bench/gpu/pack.sh build/poly
# openmp).
set -uo pipefail
phase=${1:?start, short, more or probe}
budget=${2:-560}
root=/tmp/talus-gpu
segments=$root/segments
log=$root/logs
t0=$(date +%s)
elapsed() { echo $(( $(date +%s) - t0 )); }
mkdir -p "$log" "$root/runs"
rm -f "$root/call_segments"
talus=$root/bin/talus
scene=configs/paper/square_5cm.toml
paper_sets=(--set simulation.dt=4.5e-7 --set simulation.max_duration=1.0
            --set output.checkpoint_interval=0.02 --set simulation.feature_pairs_per_grain=1400
            --set 'output.fields=["position","quaternion","velocity"]' --set output.surfaces=none)

unpack() {
  [ -x "$talus" ] && return 0
  tar -C "$root" -xJf .carry/gpu.tar.xz
  if [ -f .carry/openmp.tar.xz ]; then mkdir -p "$root/openmp" && tar -C "$root/openmp" -xJf .carry/openmp.tar.xz; fi
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv | tee "$log/gpu.txt"
  git log -1 --format='commit %H' 2>/dev/null | tee -a "$log/gpu.txt"
}
export LD_LIBRARY_PATH=$root/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}

# A value of a talus checkpoint (step, time, ...), read by
# bench/agreement/compare_states.py.
checkpoint_value() {
  python3 -c "import sys; sys.path.insert(0, 'bench/agreement'); import compare_states as c; print(repr(c.read_checkpoint(sys.argv[1], False)[sys.argv[2]][0]))" "$1" "$2"
}

# Files over 15 MB go back in parts NAME.00, NAME.01, ... (`cat` them).
ship() {
  local file=$1 name=$2
  if [ "$(stat -c %s "$file")" -gt 15000000 ]; then split -b 15M -d "$file" "$OUT/$name."; else cp "$file" "$OUT/$name"; fi
}

collect() {
  [ -n "${OUT:-}" ] || return 0
  local seg
  seg=$(cat "$root/current_segment" 2>/dev/null)
  if [ -n "$seg" ] && [ -f "$seg/checkpoint.bin" ]; then
    xz -T8 -6 -c "$seg/checkpoint.bin" > "$root/checkpoint.xz" && ship "$root/checkpoint.xz" square_H10.checkpoint.xz
    cp "$seg/scene.resolved.toml" "$log/" 2>/dev/null
  fi
  # The frames of every piece this call ran, without the shape tables
  # (about 43 MB a piece; the resolved scene regenerates them).
  for seg in $(cat "$root/call_segments" 2>/dev/null); do
    local h5=$seg/run.h5
    [ -f "$h5" ] || h5=$seg/run.h5.part
    [ -f "$h5" ] || continue
    "$root/bin/talus_run_frames" "$h5" "$root/frames.h5" &&
      xz -T8 -6 -c "$root/frames.h5" > "$root/frames.h5.xz" && ship "$root/frames.h5.xz" "$(basename "$seg")_frames.h5.xz"
  done
  tar -C "$log" -czf "$OUT/logs.tar.gz" . 2>/dev/null
  ls -la "$OUT"
}

# The column for `seconds` as a new piece, from the newest checkpoint;
# returns at the stop.
column() {
  local seconds=$1 stop_at=${2:-} from=() prev seg
  [ "$seconds" -ge 10 ] || { echo "[$(elapsed) s] column: no time left in this call"; return 0; }
  mkdir -p "$segments"
  prev=$(ls -d "$segments"/seg_* 2>/dev/null | sort | tail -1)
  if [ -n "$prev" ] && [ -f "$prev/checkpoint.bin" ]; then
    from=(--resume "$prev/checkpoint.bin")
  elif [ -f .carry/square_H10.checkpoint.xz ]; then
    mkdir -p "$root/carried" && xz -dc .carry/square_H10.checkpoint.xz > "$root/carried/checkpoint.bin"
    from=(--resume "$root/carried/checkpoint.bin")
  else
    from=(--force)
  fi
  # Pieces are numbered by the step they start at: they sort in run order
  # however many machines they were run on.
  local start_step=0
  [ "${from[0]}" = --resume ] && start_step=$(checkpoint_value "${from[1]}" step)
  seg=$segments/seg_$(printf '%08d' "$start_step")
  echo "$seg" > "$root/current_segment"
  echo "$seg" >> "$root/call_segments"
  echo "[$(elapsed) s] column: ${from[*]} into $seg for $seconds s" | tee -a "$log/paper.log"
  "$talus" run "$scene" "${paper_sets[@]}" --out "$seg" "${from[@]}" --stop-after "$seconds" \
    ${stop_at:+--stop-at "$stop_at"} >> "$log/paper.log" 2>&1
  local rc=$?
  echo "[$(elapsed) s] column exit $rc (75: stopped, resumable; 0: at rest or at the 1 s cap): $(grep -a -E '^t = ' "$log/paper.log" | tail -1)" |
    tee -a "$log/paper.log"
}

measure() {
  local long=${1:-yes}
  # 1. Rate of the step on the column: right after the first listing, and
  #    over a longer window; then the kernel profile (launches made blocking
  #    so that each kernel's own time is measured, bench/tools/kernel_timer.cpp).
  timeout 100 "$root/bin/talus_polyhedra_column" settle=20 steps=400 2>&1 | tee "$log/bench_column.log"
  [ "$long" = yes ] && timeout 100 "$root/bin/talus_polyhedra_column" settle=1000 steps=1000 2>&1 | tee "$log/bench_column_long.log"
  CUDA_LAUNCH_BLOCKING=1 KOKKOS_PROFILE_LIBRARY=$root/lib/libtalus_kernel_timer.so \
    timeout 90 "$root/bin/talus_polyhedra_column" settle=200 steps=200 > "$log/profile_column.log" 2>&1
  grep -A 22 "^kernel timer" "$log/profile_column.log"  # the table is sorted by time: its head
}

# Rate and kernel profile with a thread and with a team per grain pair
# (GrainPairParallelism), on the 25k column's fresh packing.
probe() {
  for t in test_polyhedra_pile test_polyhedra_history; do
    timeout 90 "$root/bin/$t" 2>&1 | grep -E '^\[ +(OK|FAILED|PASSED) ' | tee "$log/probe_$t.log"
  done
  for tp in 0 1; do
    timeout 60 "$root/bin/talus_polyhedra_column" settle=200 steps=200 team_per_pair=$tp 2>&1 | tee "$log/probe_rate_$tp.log"
    CUDA_LAUNCH_BLOCKING=1 KOKKOS_PROFILE_LIBRARY=$root/lib/libtalus_kernel_timer.so \
      timeout 60 "$root/bin/talus_polyhedra_column" settle=200 steps=200 team_per_pair=$tp > "$log/probe_profile_$tp.log" 2>&1
    grep -A 14 "^kernel timer" "$log/probe_profile_$tp.log"
  done
}

companions() {
  # While the column runs: the 25k column for 1111 steps (0.5 ms, stopped
  # there with its checkpoint) with OpenMP on this machine's CPUs and on
  # CUDA, compared grain by grain; the default scene for 8 seeds
  # (bench/agreement/); the kernel suites.
  local omp=
  if [ -x "$root/openmp/bin/talus" ]; then
    OMP_NUM_THREADS=14 OMP_PROC_BIND=false LD_LIBRARY_PATH=$root/openmp/lib timeout 400 "$root/openmp/bin/talus" run \
      "$scene" "${paper_sets[@]}" --stop-at 0.0005 --out "$root/runs/openmp_short" --force > "$log/openmp_short.log" 2>&1 &
    omp=$!
  fi
  bash bench/agreement/ensemble.sh "$talus" configs/default.toml "$root/ensemble_cuda" 1 2 3 4 5 6 7 8 \
    > "$log/ensemble.log" 2>&1
  tar -C "$root" -czf "$log/ensemble_cuda.tar.gz" --exclude '*.h5' --exclude '*.xdmf' --exclude '*.bin' ensemble_cuda
  "$talus" run "$scene" "${paper_sets[@]}" --stop-at 0.0005 --out "$root/runs/cuda_short" --force > "$log/cuda_short.log" 2>&1
  if [ -n "$omp" ]; then
    wait "$omp"
    # The checkpoints stay out of $log: with their contact history they are
    # larger than what a device call returns.
    python3 bench/agreement/compare_states.py "$root/runs/openmp_short/checkpoint.bin" "$root/runs/cuda_short/checkpoint.bin" \
      --length 0.002 --no-checksum 2>&1 | tee "$log/short_compare.txt"
  fi
  for t in "$root"/bin/test_*; do
    timeout 60 "$t" > "$log/$(basename "$t").log" 2>&1
    echo "$(basename "$t") rc=$? ok=$(grep -c '^\[       OK \]' "$log/$(basename "$t").log")" | tee -a "$log/suites.txt"
  done
}

case "$phase" in
  start)
    unpack
    measure
    companions > "$log/companions.log" 2>&1 &
    helper=$!
    column $(( budget - $(elapsed) - 45 ))
    while kill -0 "$helper" 2>/dev/null && [ "$(elapsed)" -lt $(( budget - 25 )) ]; do sleep 5; done
    kill -0 "$helper" 2>/dev/null && { echo "companions cut off at $(elapsed) s"; pkill -P "$helper"; kill "$helper"; }
    cat "$log/suites.txt" "$log/short_compare.txt" 2>/dev/null
    tail -3 "$log/ensemble.log"
    ;;
  short)
    unpack
    measure no
    companions > "$log/companions.log" 2>&1 &
    helper=$!
    while kill -0 "$helper" 2>/dev/null && [ "$(elapsed)" -lt $(( budget - 15 )) ]; do sleep 5; done
    kill -0 "$helper" 2>/dev/null && { echo "companions cut off at $(elapsed) s"; pkill -P "$helper"; kill "$helper"; }
    cat "$log/suites.txt" "$log/short_compare.txt" 2>/dev/null
    tail -9 "$log/ensemble.log"
    ;;
  more) unpack; column $(( budget - $(elapsed) - 40 )) ;;
  probe)
    unpack; probe
    # A fresh column is first run to the step of the earlier binaries'
    # checkpoint (.carry/square_H10_reference.checkpoint.xz, if carried) and
    # compared with it grain by grain; the rest of the call runs on.
    ref=.carry/square_H10_reference.checkpoint.xz
    if [ ! -f .carry/square_H10.checkpoint.xz ] && [ -f "$ref" ]; then
      xz -dc "$ref" > "$root/reference.bin"
      ref_time=$(checkpoint_value "$root/reference.bin" time)
      column $(( budget - $(elapsed) - 40 )) "$ref_time"
      python3 bench/agreement/compare_states.py "$root/reference.bin" "$(cat "$root/current_segment")/checkpoint.bin" \
        --length 0.002 --no-checksum 2>&1 | tee "$log/reference_compare.txt"
      cmp -s "$root/reference.bin" "$(cat "$root/current_segment")/checkpoint.bin" && echo "checkpoints: identical bytes"
    fi
    column $(( budget - $(elapsed) - 40 )) ;;
  *) echo "unknown phase $phase: start, short, more or probe" >&2; exit 2 ;;
esac
collect
echo "phase $phase done after $(elapsed) s"
