#!/usr/bin/env bash
# The GPU machine's job for issue 5: the polyhedral step's rate and kernel
# profile on the paper's 25k column, the kernel suites on CUDA, the CUDA half
# of the default-scene ensemble, a step-for-step CUDA/OpenMP comparison of the
# 25k column, and the paper's square column (5 cm, H = 10 cm, 24 999 grains,
# paper-equivalent contacts and dt = 4.5e-7 s, DESIGN.md) released on the
# base, in pieces that each end with a clean checkpoint (--stop-after).
#   bash bench/gpu/paper_column.sh start  [SECONDS]  unpack, measure, run the column for what is left
#   bash bench/gpu/paper_column.sh more   [SECONDS]  resume the column for SECONDS
#   bash bench/gpu/paper_column.sh finish [SECONDS]  resume, then analyse whatever has been run
#   bash bench/gpu/paper_column.sh short  [SECONDS]  a short hold: rate, profile and companions, no column
#   bash bench/gpu/paper_column.sh probe  [SECONDS]  rate and profile of both parallelisms, then the column
# Each phase returns to $OUT the run directory of the column
# (square_H10.tar.xz: run.h5, checkpoint.bin, scene.resolved.toml, run.xdmf)
# and its logs. `more` and `finish` resume from the machine's own copy while
# it stays warm, else from .carry/square_H10.tar.xz, or from the checkpoint
# alone, .carry/square_H10.checkpoint.xz, into a new run directory (put the
# returned file there). Binaries come from .carry/gpu.tar.xz (bench/gpu/pack.sh build/gpu)
# and, for the OpenMP half of the comparison, .carry/openmp.tar.xz
# (bench/gpu/pack.sh build/poly openmp).
set -uo pipefail
phase=${1:?start, more or finish}
budget=${2:-560}
root=/tmp/talus-gpu
run=$root/runs/square_H10
log=$root/logs
t0=$(date +%s)
elapsed() { echo $(( $(date +%s) - t0 )); }
mkdir -p "$log" "$root/runs"
talus=$root/bin/talus
scene=configs/paper/square_5cm.toml
paper_sets=(--set simulation.dt=4.5e-7 --set simulation.max_duration=1.0
            --set output.checkpoint_interval=0.02 --set simulation.feature_pairs_per_grain=1400
            --set 'output.fields=["position","quaternion","velocity"]')

unpack() {
  [ -x "$talus" ] && return 0
  tar -C "$root" -xJf .carry/gpu.tar.xz
  if [ -f .carry/openmp.tar.xz ]; then mkdir -p "$root/openmp" && tar -C "$root/openmp" -xJf .carry/openmp.tar.xz; fi
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv | tee "$log/gpu.txt"
  git log -1 --format='commit %H' 2>/dev/null | tee -a "$log/gpu.txt"
}
export LD_LIBRARY_PATH=$root/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}

collect() {
  [ -n "${OUT:-}" ] || return 0
  if [ -f "$run/checkpoint.bin" ]; then
    tar -C "$run" -cf - run.h5 checkpoint.bin scene.resolved.toml run.xdmf 2>/dev/null | xz -T8 -3 > "$OUT/square_H10.tar.xz"
    [ "$(stat -c %s "$OUT/square_H10.tar.xz")" -gt 16000000 ] && {
      echo "square_H10.tar.xz over 16 MB: returning the checkpoint alone (square_H10.checkpoint.xz)"
      xz -T8 -6 -c "$run/checkpoint.bin" > "$OUT/square_H10.checkpoint.xz"; rm "$OUT/square_H10.tar.xz"; }
  fi
  tar -C "$log" -czf "$OUT/logs.tar.gz" . 2>/dev/null
}

# The column for `seconds`, fresh or from its checkpoint; returns at the stop.
column() {
  local seconds=$1 from=()
  [ "$seconds" -ge 10 ] || { echo "[$(elapsed) s] column: no time left in this call"; return 0; }
  if [ ! -f "$run/checkpoint.bin" ] && [ -f .carry/square_H10.tar.xz ]; then
    mkdir -p "$run" && tar -C "$run" -xJf .carry/square_H10.tar.xz
  fi
  if [ -f "$run/checkpoint.bin" ]; then
    from=(--resume "$run/checkpoint.bin")  # in place: run.h5 goes on
  elif [ -f .carry/square_H10.checkpoint.xz ]; then
    # A checkpoint alone (its run.h5 was too large to return): resume into
    # a new run directory, whose run.h5 starts at the checkpoint's step.
    mkdir -p "$root/carried" && xz -dc .carry/square_H10.checkpoint.xz > "$root/carried/checkpoint.bin"
    from=(--resume "$root/carried/checkpoint.bin")
  else
    from=(--force)
  fi
  echo "[$(elapsed) s] column: ${from[*]} for $seconds s" | tee -a "$log/paper.log"
  "$talus" run "$scene" "${paper_sets[@]}" --out "$run" "${from[@]}" --stop-after "$seconds" >> "$log/paper.log" 2>&1
  local rc=$?
  echo "[$(elapsed) s] column exit $rc (75: stopped, resumable): $(grep -a -E '^t = ' "$log/paper.log" | tail -1)" |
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
  timeout 90 "$root/bin/test_polyhedra_pile" 2>&1 | grep -E '^\[ +(OK|FAILED|PASSED) ' | tee "$log/probe_pile.log"
  for tp in 0 1; do
    timeout 60 "$root/bin/talus_polyhedra_column" settle=200 steps=200 team_per_pair=$tp 2>&1 | tee "$log/probe_rate_$tp.log"
    CUDA_LAUNCH_BLOCKING=1 KOKKOS_PROFILE_LIBRARY=$root/lib/libtalus_kernel_timer.so \
      timeout 60 "$root/bin/talus_polyhedra_column" settle=200 steps=200 team_per_pair=$tp > "$log/probe_profile_$tp.log" 2>&1
    grep -A 14 "^kernel timer" "$log/probe_profile_$tp.log"
  done
  [ -n "${OUT:-}" ] && cp "$log"/probe_*.log "$OUT/"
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
  probe) unpack; probe; column $(( budget - $(elapsed) - 40 )) ;;
  finish)
    unpack; column $(( budget - $(elapsed) - 90 ))
    "$talus" analyze "$run" > "$log/analyze.log" 2>&1; echo "analyze rc=$?"; tail -20 "$log/analyze.log"
    [ -n "${OUT:-}" ] && tar -C "$run" -czf "$OUT/analysis.tar.gz" --exclude run.h5 --exclude '*.bin' --exclude '*.part' . 2>/dev/null
    ;;
  *) echo "unknown phase $phase: start, short, more or finish" >&2; exit 2 ;;
esac
collect
echo "phase $phase done after $(elapsed) s"
