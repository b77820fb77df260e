#!/usr/bin/env bash
# Two builds side by side on one machine (a GPU's, or any): the same scenes
# run with each, their checkpoints compared bit for bit (every engine block:
# grain state, contact history, dissipation; bench/agreement/compare_states.py
# --bitwise), then the polyhedral step timed with each on the paper's 25k
# column, then the kernel suites of the second build. For a change that must
# step alike (a restructuring) and for performance work measured against the
# previous commit in the same run.
#   bash bench/gpu/compare_builds.sh BASE NEW     (.carry/BASE.tar.xz, .carry/NEW.tar.xz from bench/gpu/pack.sh)
# Scenes: the default scene (173 polyhedra, 0.3 s), the 1600-grain column of
# 10 x 10 x 20 cells (4 ms), the five-sphere pyramid (0.2 s). Logs and a
# summary to $OUT (or /tmp/talus-compare). COLUMN_ARGS replaces the column
# bench's arguments (default "settle=200 steps=1000": the 25k column); TESTS
# the suites run (a glob, default test_*).
set -uo pipefail
base=${1:?BASE tarball name}; new=${2:?NEW tarball name}
root=/tmp/talus-compare
out=${OUT:-$root/out}
mkdir -p "$root" "$out"
summary=$out/summary.txt
: > "$summary"
say() { echo "$*" | tee -a "$summary"; }
for b in "$base" "$new"; do
  mkdir -p "$root/$b" && tar -C "$root/$b" -xJf ".carry/$b.tar.xz" || { say "cannot unpack .carry/$b.tar.xz"; exit 1; }
done
command -v nvidia-smi > /dev/null && nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | sed 's/^/card: /' | tee -a "$summary"
git log -1 --format='tree commit %H' 2>/dev/null | tee -a "$summary"
column_sets=(--set generators.column.side=0.02 --set generators.column.height=0.04
             --set generators.column.cell_size=0.002 --set generators.column.sphero_radius=0.0002
             --set simulation.duration=0.004 --set output.frame_interval=0.002)
run_with() {  # build name scene [sets...]
  local b=$1 name=$2 scene=$3; shift 3
  LD_LIBRARY_PATH=$root/$b/lib "$root/$b/bin/talus" run "$scene" "$@" --out "$root/runs/$b/$name" \
    > "$out/${b}_$name.log" 2>&1
  echo $?
}
status=0
for scene in default:configs/default.toml col1600:configs/default.toml pyramid:configs/examples/sphere_pyramid.toml; do
  name=${scene%%:*}; file=${scene#*:}
  sets=(); [ "$name" = col1600 ] && sets=("${column_sets[@]}")
  t0=$(date +%s.%N); rc_base=$(run_with "$base" "$name" "$file" "${sets[@]}"); t1=$(date +%s.%N)
  rc_new=$(run_with "$new" "$name" "$file" "${sets[@]}"); t2=$(date +%s.%N)
  verdict=$(python3 bench/agreement/compare_states.py --bitwise "$root/runs/$base/$name/checkpoint.bin" \
            "$root/runs/$new/$name/checkpoint.bin" 2>&1) || status=1
  say "$name: run rc $rc_base/$rc_new, $(awk "BEGIN {printf \"%.1f s / %.1f s\", $t1 - $t0, $t2 - $t1}"); $verdict"
done
# The 25k column's step: talus_polyhedra_column where the tarball has it,
# else `talus bench` on configs/bench/column_H10cm.toml (packing); each build
# twice, alternating, so that a drift of the card shows as a spread.
for round in 1 2; do
  for b in "$base" "$new"; do
    log=$out/${b}_column_bench_$round.log
    if [ -x "$root/$b/bin/talus_polyhedra_column" ]; then
      # shellcheck disable=SC2086
      LD_LIBRARY_PATH=$root/$b/lib timeout 200 "$root/$b/bin/talus_polyhedra_column" ${COLUMN_ARGS:-settle=200 steps=1000} \
        > "$log" 2>&1
    else
      LD_LIBRARY_PATH=$root/$b/lib timeout 200 "$root/$b/bin/talus" bench configs/bench/column_H10cm.toml \
        --warmup 100 --steps 1000 --profile-steps "$([ "$round" = 1 ] && echo 200 || echo 0)" \
        --json "$out/${b}_column_bench_$round.json" > "$log" 2>&1
    fi
    say "$b column bench ($round): $(grep -h 'particle-steps/s' "$log" | head -1)"
  done
done
for t in "$root/$new"/bin/${TESTS:-test_*}; do
  [ -x "$t" ] || continue
  LD_LIBRARY_PATH=$root/$new/lib timeout 200 "$t" > "$out/$(basename "$t").log" 2>&1
  say "$(basename "$t") rc=$? passed=$(grep -c '^\[       OK \]' "$out/$(basename "$t").log") failed=$(grep -c '^\[  FAILED  \] [A-Za-z]' "$out/$(basename "$t").log")"
done
exit $status
