#!/usr/bin/env bash
# The paper's square column (5 cm, H = 10 cm, 24 999 grains, paper-equivalent
# contacts and dt = 4.5e-7 s, DESIGN.md) released on the base, run on the GPU
# machine across up to three device calls of one machine hold. The run goes on
# in the background between calls (setsid); each call ends by copying the
# latest checkpoint and the logs to $OUT, so nothing is lost if the machine
# goes back.
#   bash bench/gpu/paper_column.sh start  [SECONDS]  unpack, bench, start the run, companions, wait
#   bash bench/gpu/paper_column.sh wait   [SECONDS]  wait, report progress
#   bash bench/gpu/paper_column.sh finish [SECONDS]  wait for the end (SIGTERM at the limit), analyse
#   bash bench/gpu/paper_column.sh once   [SECONDS]  start and finish in one call (a short hold)
# Binaries come from .carry/gpu.tar.xz (bench/gpu/pack.sh build/gpu) and, for
# the OpenMP companion run, .carry/openmp.tar.xz (talus of an OpenMP build).
set -uo pipefail
phase=${1:?start, wait or finish}
budget=${2:-560}
root=/tmp/talus-gpu
run=$root/runs/square_H10
log=$root/logs
t0=$(date +%s)
elapsed() { echo $(( $(date +%s) - t0 )); }
mkdir -p "$log" "$root/runs"
export LD_LIBRARY_PATH=$root/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
talus=$root/bin/talus
scene=configs/paper/square_5cm.toml
paper_sets=(--set simulation.dt=4.5e-7 --set simulation.max_duration=1.0
            --set output.checkpoint_interval=0.02 --set 'output.fields=["position","quaternion","velocity"]')

collect() {
  # Latest state and logs back to this side (at most 8 files, 16 MiB each).
  [ -n "${OUT:-}" ] || return 0
  tail -c 2000000 "$log/paper.log" > "$OUT/paper.log" 2>/dev/null
  [ -f "$run/checkpoint.bin" ] && xz -T4 -3 -c "$run/checkpoint.bin" > "$OUT/checkpoint.bin.xz"
  tar -C "$log" --exclude paper.log -czf "$OUT/logs.tar.gz" . 2>/dev/null
}

running() { [ -f "$root/paper.pid" ] && kill -0 "$(cat "$root/paper.pid")" 2>/dev/null; }

wait_until() {
  local limit=$1
  while running && [ "$(elapsed)" -lt "$limit" ]; do
    sleep 20
    echo "[$(elapsed) s] $(grep -a -E 't = |step' "$log/paper.log" | tail -1 | tr -d '\r' | cut -c1-160)"
  done
}

start_run() {
    mkdir -p "$root" && tar -C "$root" -xJf .carry/gpu.tar.xz
    [ -f .carry/openmp.tar.xz ] && mkdir -p "$root/openmp" && tar -C "$root/openmp" -xJf .carry/openmp.tar.xz
    nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv | tee "$log/gpu.txt"
    git log -1 --format='commit %H' 2>/dev/null | tee -a "$log/gpu.txt"
    # 1. Speed of the step on the same column (untimed settle, then timed steps).
    timeout 240 "$root/bin/talus_polyhedra_column" settle=20 steps=400 2>&1 | tee "$log/bench_column.log"
    # 2. The run, in its own process session so that it outlives this call.
    setsid nohup "$talus" run "$scene" "${paper_sets[@]}" --out "$run" --force > "$log/paper.log" 2>&1 < /dev/null &
    echo $! > "$root/paper.pid"
    # 3. Companions on the same card while it runs: the kernel suites, and the
    #    default scene for 8 seeds (backend agreement, bench/agreement/).
    for t in "$root"/bin/test_*; do
      timeout 300 "$t" > "$log/$(basename "$t").log" 2>&1
      echo "$(basename "$t") rc=$? ok=$(grep -c '^\[       OK \]' "$log/$(basename "$t").log")" | tee -a "$log/suites.txt"
    done
    bash bench/agreement/ensemble.sh "$talus" configs/default.toml "$root/ensemble_cuda" 1 2 3 4 5 6 7 8 \
      > "$log/ensemble.log" 2>&1
    tar -C "$root" -czf "$log/ensemble_cuda.tar.gz" --exclude '*.h5' --exclude '*.xdmf' --exclude '*.bin' ensemble_cuda
    # 4. OpenMP on this machine's CPU cores, the same scene for the first
    #    0.0005 s (1111 steps): the same physics, step for step, at 25k grains.
    if [ -x "$root/openmp/bin/talus" ]; then
      (OMP_NUM_THREADS=14 OMP_PROC_BIND=false LD_LIBRARY_PATH=$root/openmp/lib timeout 900 "$root/openmp/bin/talus" run "$scene" \
        "${paper_sets[@]}" --set simulation.end=duration --set simulation.duration=0.0005 \
        --set output.frame_interval=0.0005 --out "$root/runs/openmp_short" --force > "$log/openmp_short.log" 2>&1
       "$talus" run "$scene" "${paper_sets[@]}" --set simulation.end=duration --set simulation.duration=0.0005 \
        --set output.frame_interval=0.0005 --out "$root/runs/cuda_short" --force > "$log/cuda_short.log" 2>&1
       cp "$root/runs/openmp_short/run.h5" "$log/openmp_short.h5"; cp "$root/runs/cuda_short/run.h5" "$log/cuda_short.h5"
      ) &
    fi
}

finish_run() {
    wait_until "$budget"
    if running; then
      kill -TERM "$(cat "$root/paper.pid")"
      for _ in $(seq 1 60); do running || break; sleep 2; done
    fi
    echo "paper run: $(tail -3 "$log/paper.log")"
    "$talus" analyze "$run" > "$log/analyze.log" 2>&1; echo "analyze rc=$?"
    cat "$log/analyze.log" | tail -20
    if [ -n "${OUT:-}" ]; then
      tar -C "$run" -czf "$OUT/analysis.tar.gz" --exclude run.h5 --exclude '*.bin' --exclude '*.part' . 2>/dev/null
      xz -T8 -6 -c "$run/run.h5" > "$OUT/run.h5.xz"
      [ "$(stat -c %s "$OUT/run.h5.xz")" -gt 16000000 ] && rm "$OUT/run.h5.xz" && echo "run.h5.xz over 16 MB: not returned"
    fi
}

case "$phase" in
  start) start_run; wait_until "$budget"; collect ;;
  wait) wait_until "$budget"; collect ;;
  finish) finish_run; collect ;;
  once) start_run; finish_run; collect ;;
  *) echo "unknown phase $phase: start, wait, finish or once" >&2; exit 2 ;;
esac
echo "phase $phase done after $(elapsed) s; run still going: $(running && echo yes || echo no)"
