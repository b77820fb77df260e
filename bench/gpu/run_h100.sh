#!/usr/bin/env bash
# One GPU session's work, run on the GPU machine from the repository root:
# every test suite of the CUDA build, then the benchmarks. Logs go to $OUT.
#   bash bench/gpu/run_h100.sh        (after bench/gpu/pack.sh here)
set -uo pipefail
out=/tmp/talus-gpu/logs
mkdir -p "$out" && tar -C /tmp/talus-gpu -xJf .carry/gpu.tar.xz
export LD_LIBRARY_PATH=/tmp/talus-gpu/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
bin=/tmp/talus-gpu/bin
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.sm --format=csv | tee "$out/gpu.txt"
git log -1 --format='commit %H' 2>/dev/null | tee -a "$out/gpu.txt"
summary=()
for t in "$bin"/test_*; do
  name=$(basename "$t")
  start=$(date +%s%N)
  timeout 300 "$t" > "$out/$name.log" 2>&1
  rc=$?
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  passed=$(grep -c '^\[       OK \]' "$out/$name.log")
  failed=$(grep -c '^\[  FAILED  \] [A-Za-z]' "$out/$name.log")
  summary+=("$(printf '%-28s rc=%-3s ok=%-3s failed=%-3s %7d ms' "$name" "$rc" "$passed" "$failed" "$ms")")
  [ "$rc" -ne 0 ] && grep -E 'Failure|error|FAILED' "$out/$name.log" | head -5
done
if [ -x "$bin/talus" ]; then
  # The settled bed of 1e5 spheres (configs/bench/), poured to rest, then timed.
  TALUS="$bin/talus" timeout 400 bash bench/make_bench_checkpoints.sh --talus "$bin/talus" --out "$out/runs" \
    sphere_bed_1e5 > "$out/sphere_bed_checkpoint.log" 2>&1 &&
    timeout 200 "$bin/talus" bench configs/bench/sphere_bed_1e5.toml --from "$out/runs/sphere_bed_1e5/checkpoint.bin" \
      --json "$out/sphere_bed_1e5.json" > "$out/sphere_bed_bench.log" 2>&1
  echo "sphere bed bench rc=$?"
  tail -15 "$out/sphere_bed_bench.log"
fi
if [ -x "$bin/talus_polyhedra_column" ]; then
  timeout 400 "$bin/talus_polyhedra_column" ${TALUS_POLY_ARGS:-} > "$out/polyhedra_column.log" 2>&1; echo "polyhedra column rc=$?"
  tail -15 "$out/polyhedra_column.log"
fi
echo "=== test suites on the GPU ==="
printf '%s\n' "${summary[@]}" | tee "$out/summary.txt"
# The device tool brings back at most 8 files: one archive of all logs.
if [ -n "${OUT:-}" ]; then tar -C "$out" -czf "$OUT/gpu-logs.tar.gz" . && cp "$out/summary.txt" "$OUT/"; fi
