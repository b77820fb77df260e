#!/usr/bin/env bash
# Makes the checkpoints that `talus bench` times the standard scenes from
# (configs/bench/): each column run to half the free-fall time of its top,
# 0.5 sqrt(2 H / g), where the collapse is in full flow; each sphere bed
# poured and run to rest (settled); the drum to half a second of turning. A
# scene whose checkpoint is there is skipped; one stopped by --stop-after is
# resumed, so a long one can be made in pieces (a GPU job limited in wall
# time).
#   bench/make_bench_checkpoints.sh [--talus BIN] [--out DIR] [--stop-after S] [NAME ...]
# NAME: column_H2cm column_H10cm column_H50cm sphere_bed_1e4 sphere_bed_1e5
# sphere_bed_1e6 drum_spheres_1e5 (default: all). Each checkpoint lands in
# DIR/NAME/checkpoint.bin (DIR default runs/bench), and the line that times
# it is printed:
#   talus bench configs/bench/NAME.toml --from DIR/NAME/checkpoint.bin
# Exit status: 0 when every named checkpoint is made, 75 when one was stopped
# by --stop-after (run the same command again), 1 on a failure.
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
talus=${TALUS:-$top/build/openmp/app/talus}
out=runs/bench
stop_after=()
names=()
while [ $# -gt 0 ]; do
  case $1 in
    --talus) talus=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --stop-after) stop_after=(--stop-after "$2"); shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) echo "make_bench_checkpoints.sh: unknown option $1 (--talus, --out, --stop-after)" >&2; exit 64 ;;
    *) names+=("$1"); shift ;;
  esac
done
[ ${#names[@]} -gt 0 ] || names=(column_H2cm column_H10cm column_H50cm sphere_bed_1e4 sphere_bed_1e5 sphere_bed_1e6 drum_spheres_1e5)
[ -x "$talus" ] || { echo "make_bench_checkpoints.sh: no talus at $talus (build it, or give --talus BIN)" >&2; exit 1; }

# Simulated time of the checkpoint: a column's mid-collapse; a bed's rest ("").
checkpoint_time() {
  case $1 in
    column_H2cm) echo 0.032 ;;   # 0.5 sqrt(2 x 0.02 m / 9.81 m/s^2)
    column_H10cm) echo 0.071 ;;
    column_H50cm) echo 0.16 ;;
    sphere_bed_*) echo "" ;;
    drum_spheres_1e5) echo 1.0 ;;  # half a second after the drum starts turning
    *) return 1 ;;
  esac
}

status=0
for name in "${names[@]}"; do
  scene=$top/configs/bench/$name.toml
  t=$(checkpoint_time "$name") || { echo "$name: not a standard scene (configs/bench/)" >&2; status=1; continue; }
  [ -f "$scene" ] || { echo "$name: $scene is missing" >&2; status=1; continue; }
  dir=$out/$name
  stop_at=(); [ -n "$t" ] && stop_at=(--stop-at "$t")
  # DIR/NAME/checkpoint.done: the checkpoint is at its time (written below).
  if [ -f "$dir/checkpoint.done" ] && [ -f "$dir/checkpoint.bin" ]; then
    echo "$name: checkpoint made already ($dir/checkpoint.bin)"
  else
    mkdir -p "$out"
    log=$out/$name.log
    if [ -f "$dir/checkpoint.bin" ]; then
      echo "$name: resuming from $dir/checkpoint.bin (log $log)"
      "$talus" run "$scene" --resume "$dir/checkpoint.bin" "${stop_at[@]}" "${stop_after[@]}" 2>&1 | tee -a "$log"
    else
      echo "$name: running to ${t:-rest}${t:+ s} (log $log)"
      "$talus" run "$scene" --out "$dir" --force "${stop_at[@]}" "${stop_after[@]}" 2>&1 | tee "$log"
    fi
    rc=${PIPESTATUS[0]}
    # 0: the end condition (rest); 75: --stop-at, or --stop-after (the log says which).
    if [ $rc -eq 75 ] && tail -n 5 "$log" | grep -q "stopped by --stop-after"; then
      echo "$name: stopped by --stop-after; run this again to go on"; [ $status -eq 0 ] && status=75
      continue
    elif [ $rc -ne 0 ] && [ $rc -ne 75 ]; then
      echo "$name: failed (exit $rc; $log)" >&2; status=1
      continue
    fi
    echo "${t:-rest}" > "$dir/checkpoint.done"
  fi
  echo "  talus bench configs/bench/$name.toml --from $dir/checkpoint.bin"
done
exit $status
