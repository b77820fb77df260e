#!/usr/bin/env bash
# Every test suite of an unpacked CUDA build on the GPU machine, one line
# each (rc, tests passed and failed, time), the logs as one archive in $OUT.
#   bash bench/gpu/suites.sh ROOT [SECONDS_PER_SUITE]   (ROOT: where bench/gpu/pack.sh's tarball was unpacked)
set -uo pipefail
root=${1:?unpacked tarball}
limit=${2:-150}
logs=$(mktemp -d)
export LD_LIBRARY_PATH=$root/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} OMP_PROC_BIND=false
for t in "$root"/bin/test_*; do
  name=$(basename "$t")
  start=$(date +%s%N)
  timeout "$limit" "$t" > "$logs/$name.log" 2>&1
  rc=$?
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  printf '%-28s rc=%-3s ok=%-3s failed=%-3s %7d ms\n' "$name" "$rc" "$(grep -c '^\[       OK \]' "$logs/$name.log")" \
    "$(grep -c '^\[  FAILED  \] [A-Za-z]' "$logs/$name.log")" "$ms" | tee -a "$logs/summary.txt"
  [ "$rc" -ne 0 ] && grep -E 'Failure|error:|FAILED' "$logs/$name.log" | head -8
done
[ -n "${OUT:-}" ] && tar -C "$logs" -czf "$OUT/suite-logs.tar.gz" . && cp "$logs/summary.txt" "$OUT/suites.txt"
