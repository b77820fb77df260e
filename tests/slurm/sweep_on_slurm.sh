#!/usr/bin/env bash
# A sweep through a real Slurm: four small CPU runs of the default scene as a
# job array written by `talus sweep slurm`, the last one given a time limit
# (1 minute) shorter than its run, so that it stops on time with a
# checkpoint, requeues itself and resumes; the report job runs after the
# array. Then the same sweep run locally without interruption: the results
# must be byte for byte the same (each run's run-out table and the report's
# tables; the engine state of each final checkpoint, block by block).
#   tests/slurm/sweep_on_slurm.sh TALUS [WORK_DIR]
# Needs root or sudo the first time (tests/slurm/private_slurm.sh installs
# Debian's slurm-wlm and munge); about 3 minutes on 2 cores.
set -euo pipefail
talus=$(readlink -f "${1:?the talus executable}")
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
work=${2:-$(mktemp -d /tmp/talus_slurm_sweep.XXXXXX)}
mkdir -p "$work"
cluster=$work/cluster
python=/usr/bin/python3; [ -x "$python" ] || python=python3
export OMP_PROC_BIND=false
fail() { echo "sweep_on_slurm: FAILED: $*" >&2; exit 1; }
cleanup() { bash "$here/private_slurm.sh" stop "$cluster" > /dev/null 2>&1 || true; }
trap cleanup EXIT

cat > "$work/sweep.toml" <<EOF
description = "three short runs and one that outlasts its Slurm time limit"
[[series]]
name = "short"
scene = "$repo/configs/default.toml"
set = ["simulation.duration=0.03"]
[[series.axis]]
key = "generators.column.height"
label = "H"
values = [0.025, 0.05, 0.075]
[[series]]
name = "long"
scene = "$repo/configs/default.toml"
set = ["simulation.duration=0.45"]
[[series.axis]]
key = "generators.column.height"
label = "H"
values = [0.075]
EOF

start=$(date +%s)
PRIVATE_SLURM_CPUS=4 bash "$here/private_slurm.sh" start "$cluster"
# shellcheck disable=SC1091
source "$cluster/env.sh"

# A 10-minute limit for the array; the margin leaves 40 s of each 1-minute piece to run.
"$talus" sweep slurm "$work/sweep.toml" --out "$work/on_slurm" --time 10 --margin 20 > "$work/slurm_plan.log" 2>&1 ||
  { cat "$work/slurm_plan.log"; fail "talus sweep slurm"; }
grep -q "submit     bash" "$work/slurm_plan.log" || fail "sweep slurm printed no submit command"
# Submitted held, so that the last element's limit is cut before it starts.
array=$(sbatch --parsable --hold "$work/on_slurm/slurm/runs.sbatch"); array=${array%%;*}
scontrol update JobId="${array}_3" TimeLimit=1
scontrol release "$array"
report=$(sbatch --parsable --dependency=afterany:"$array" "$work/on_slurm/slurm/report.sbatch"); report=${report%%;*}
echo "sweep_on_slurm: array $array, report job $report"

# Until the report job has ended (bounded).
for _ in $(seq 1 600); do
  [ -z "$(squeue -h -j "$array,$report" 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$array,$report" 2>/dev/null)" ] || { squeue; fail "the jobs did not end within 10 minutes"; }
slurm_seconds=$(( $(date +%s) - start ))

"$talus" sweep status "$work/on_slurm" | tee "$work/status.txt"
grep -q "4 runs: 4 done" "$work/status.txt" || { tail -n 30 "$work"/on_slurm/slurm/logs/*; fail "not every run is done"; }
# The long run went through in pieces: a requeued second piece that resumed.
grep -q "restart 1" "$work/on_slurm/slurm/logs/run_3.out" || { cat "$work/on_slurm/slurm/logs/run_3.out"; fail "the long run was not requeued"; }
grep -q "resum" "$work/on_slurm/logs/long_H0.075.log" || fail "the long run did not resume from its checkpoint"
[ -f "$work/on_slurm/report/runout_directions.csv" ] || { cat "$work/on_slurm/slurm/logs/report.out"; fail "the report job wrote no report"; }

# The same sweep here, uninterrupted.
"$talus" sweep run "$work/sweep.toml" --out "$work/local" --jobs 2 > "$work/local.log" 2>&1 ||
  { cat "$work/local.log"; fail "the local sweep"; }
"$talus" report "$work/local" > "$work/local_report.log" 2>&1 || { cat "$work/local_report.log"; fail "the local report"; }
for id in short_H0.025 short_H0.05 short_H0.075 long_H0.075; do
  cmp "$work/on_slurm/runs/$id/runout_directions.csv" "$work/local/runs/$id/runout_directions.csv" ||
    fail "$id: the run-out tables differ"
  "$python" "$repo/bench/agreement/compare_states.py" --bitwise "$work/on_slurm/runs/$id/checkpoint.bin" \
    "$work/local/runs/$id/checkpoint.bin" || fail "$id: the final engine states differ"
done
for table in runout_directions.csv runout_classes.csv; do
  cmp "$work/on_slurm/report/$table" "$work/local/report/$table" || fail "the reports' $table differ"
done
echo "sweep_on_slurm: passed (Slurm part ${slurm_seconds} s, all $(( $(date +%s) - start )) s)"
# The daemons' pid files live under $work: stop them before it goes.
cleanup; trap - EXIT
rm -rf "$work"
