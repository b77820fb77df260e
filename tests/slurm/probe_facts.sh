#!/usr/bin/env bash
# probe_facts.sh [DIR] - start a private cluster in DIR (default: a new
# temporary directory, removed after a clean run) and check the Slurm
# behaviour the sweep's job scripts rely on (see README.md, "Measured facts").
# Prints one PASS/FAIL line per fact and a closing "N passed, N failed".
# Takes about 2 minutes, most of it waiting for a 1-minute time limit;
# PROBE_SKIP_TIMELIMIT=1 skips that check (then about 45 s).
set -euo pipefail

HERE=$(cd "$(dirname "$0")" && pwd)
DIR=${1:-}
[[ -n $DIR ]] || { DIR=$(mktemp -d /tmp/private_slurm.XXXXXX); MADE_DIR=1; }
T0=$EPOCHREALTIME
npass=0 nfail=0

pass() { echo "PASS $*"; npass=$((npass + 1)); }
fail() { echo "FAIL $*"; nfail=$((nfail + 1)); }
check() { local what=$1; shift; if "$@"; then pass "$what"; else fail "$what"; fi; }
# float comparison: fcmp "a < b"
fcmp() { awk "BEGIN { exit !($1) }"; }

finish() {
    local rc=$?
    "$HERE/private_slurm.sh" stop "$DIR" >/dev/null 2>&1 || true
    # A directory of our own goes away unless something failed.
    if [[ -n ${MADE_DIR:-} && $rc -eq 0 ]]; then rm -rf "$DIR"; fi
    [[ $rc -eq 0 ]] || echo "probe failed (rc=$rc); logs in $DIR/log"
    echo "probe wall time: $(awk "BEGIN { printf \"%.1f\", $EPOCHREALTIME - $T0 }") s"
}
trap finish EXIT

t=$EPOCHREALTIME
"$HERE/private_slurm.sh" start "$DIR"
echo "start took $(awk "BEGIN { printf \"%.2f\", $EPOCHREALTIME - $t }") s"
# shellcheck source=/dev/null
source "$DIR/env.sh"
sinfo --version
W=$DIR/probe
mkdir -p "$W"
cd "$W"
CPUS=$(sinfo -h -N -o %c | head -n 1)

# wait_done SECS JOBID...: until none of the jobs is in squeue.
wait_done() {
    local end=$((SECONDS + $1)); shift
    local ids; ids=$(IFS=,; echo "$*")
    while [[ -n $(squeue -h -j "$ids" -o %i 2>/dev/null) ]]; do
        ((SECONDS < end)) || { echo "timeout waiting for $ids" >&2; squeue >&2; return 1; }
        sleep 0.5
    done
}

# ---- a: array tasks run concurrently --------------------------------------
cat >a.sh <<'EOF'
#!/bin/bash
echo "$EPOCHREALTIME" >"a_$SLURM_ARRAY_TASK_ID.start"
sleep 4
echo "$EPOCHREALTIME" >"a_$SLURM_ARRAY_TASK_ID.end"
EOF
A=$(sbatch --parsable --array=0-3 --cpus-per-task=1 -o /dev/null a.sh)

# ---- b/c: requeue of one task, dependencies on the array -------------------
# Task 1 requeues itself on its first run; the others just run.
cat >b.sh <<'EOF'
#!/bin/bash
echo "run restart=${SLURM_RESTART_COUNT:-unset} start=$EPOCHREALTIME"
if [[ $SLURM_ARRAY_TASK_ID == 1 && -z ${SLURM_RESTART_COUNT:-} ]]; then
    sleep 2
    echo "requeue=$EPOCHREALTIME"
    scontrol requeue "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
    exit 0
fi
sleep 1
echo "end=$EPOCHREALTIME"
EOF
wait_done 60 "$A"   # keep a's concurrency measurement clean
B=$(sbatch --parsable --array=0-2 --open-mode=append -o 'b_%a.out' b.sh)
# Same script, default open mode: is the first run's output kept?
BT=$(sbatch --parsable --array=1 -o 'bt_%a.out' b.sh)
# shellcheck disable=SC2016  # expanded in the job
DANY=$(sbatch --parsable --dependency="afterany:$B" -o dany.out --wrap 'echo start=$(date +%s.%N)')
# shellcheck disable=SC2016
DOK=$(sbatch --parsable --dependency="afterok:$B" -o dok.out --wrap 'echo start=$(date +%s.%N)')

# Most tasks running at one moment: for each task's start, count the tasks
# that have started and not yet ended.
overlap=$(for i in 0 1 2 3; do echo "$(<"a_$i.start") $(<"a_$i.end")"; done | awk '
    { s[NR] = $1; e[NR] = $2 }
    END { for (i in s) { c = 0; for (j in s) if (s[j] <= s[i] && s[i] < e[j]) c++
                         if (c > m) m = c }
          print m }')
want=$((CPUS < 4 ? CPUS : 4))
check "a: --array=0-3 --cpus-per-task=1 on $CPUS CPUs runs $overlap tasks at once (want $want)" \
    test "$overlap" -eq "$want"

wait_done 90 "$B" "$BT" "$DANY" "$DOK"
b1=$(cat b_1.out)
req=$(sed -n 's/^requeue=//p' b_1.out)
restart=$(grep 'restart=1' b_1.out | sed 's/.*start=//')
end1=$(sed -n 's/^end=//p' b_1.out)
echo "--- b_1.out (task 1, --open-mode=append):"; echo "$b1"
echo "--- bt_1.out (task 1, default open mode):"; cat bt_1.out
check "b: requeue of ${B}_1 from inside reruns only that task" \
    test "$(grep -c '^run' b_0.out)$(grep -c '^run' b_1.out)$(grep -c '^run' b_2.out)" = 121
restarts=$(grep -o 'restart=[^ ]*' b_1.out | tr '\n' ' ')
check "b: SLURM_RESTART_COUNT unset on first run, 1 on the rerun ($restarts)" \
    test "$restarts" = "restart=unset restart=1 "
delay=$(awk "BEGIN { printf \"%.1f\", $restart - $req }")
check "b: requeued task restarts after ${delay} s (cred_expire=10 -> ~11 s)" fcmp "$delay < 20"
check "b: --open-mode=append keeps both runs; default mode keeps only the rerun" \
    test "$(grep -c '^run' bt_1.out)" -eq 1
dany=$(sed -n 's/^start=//p' dany.out)
dok=$(sed -n 's/^start=//p' dok.out)
check "c: afterany job starts at $dany, after the requeued task's rerun ended at $end1" fcmp "$dany > $end1"
check "c: afterok job starts at $dok, after the requeued task's rerun ended at $end1" fcmp "$dok > $end1"

# ---- b2: the task whose job id IS the array id -----------------------------
# `scontrol requeue $SLURM_JOB_ID` from that task requeues the whole array.
cat >b2.sh <<'EOF'
#!/bin/bash
echo "run restart=${SLURM_RESTART_COUNT:-unset}"
echo "squeue -j \$SLURM_JOB_ID lines: $(squeue -h -j "$SLURM_JOB_ID" -o %i | wc -l)"
if [[ $SLURM_JOB_ID == "$SLURM_ARRAY_JOB_ID" && -z ${SLURM_RESTART_COUNT:-} ]]; then
    sleep 1
    scontrol requeue "$SLURM_JOB_ID"
    exit 0
fi
sleep 3
EOF
B2=$(sbatch --parsable --array=0-1 --open-mode=append -o 'b2_%a.out' b2.sh)
wait_done 60 "$B2"
check "b2: requeue \$SLURM_JOB_ID from the task with SLURM_JOB_ID == SLURM_ARRAY_JOB_ID reruns every task" \
    test "$(cat b2_0.out b2_1.out | grep -c 'restart=1')" -eq 2
check "b2: squeue -j \$SLURM_JOB_ID lists all tasks for that task" \
    grep -q 'lines: 2' b2_0.out b2_1.out

# ---- d: a time limit for one array element ---------------------------------
if [[ ${PROBE_SKIP_TIMELIMIT:-0} != 1 ]]; then
    cat >d.sh <<'EOF'
#!/bin/bash
me=${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}
echo "start=$EPOCHREALTIME limit=$(squeue -h -j "$me" -o %l) left=$(squeue -h -j "$me" -o %L)"
trap 'echo "term=$EPOCHREALTIME left=$(squeue -h -j "$me" -o %L)"' TERM
[[ $SLURM_ARRAY_TASK_ID == 0 ]] && exit 0
for _ in $(seq 300); do sleep 1; echo "$EPOCHREALTIME" >"d_beat_$SLURM_ARRAY_TASK_ID"; done
EOF
    D=$(sbatch --parsable --hold --array=0-1 --time=10 -o 'd_%a.out' d.sh)
    scontrol update JobId="${D}_1" TimeLimit=1
    scontrol release "$D"
    wait_done 150 "$D"
    echo "--- d_1.out:"; cat d_1.out
    dstart=$(sed -n 's/^start=\([^ ]*\).*/\1/p' d_1.out)
    dterm=$(sed -n 's/^term=\([^ ]*\).*/\1/p' d_1.out)
    dbeat=$(cat d_beat_1)
    limits=$(cat d_0.out d_1.out | grep -o 'limit=[^ ]*' | tr '\n' ' ')
    check "d: scontrol update JobId=${D}_1 TimeLimit=1 on the held array sets only that element ($limits)" \
        test "$limits" = "limit=10:00 limit=1:00 "
    st=$(grep "ArrayJobId=$D ArrayTaskId=1 " "$DIR/log/jobcomp.log" |
        grep -o 'JobState=[A-Z]*' | tail -n 1 || true)
    after=$(awk "BEGIN { printf \"%.1f\", $dterm - $dstart }")
    grace=$(awk "BEGIN { printf \"%.1f\", $dbeat - $dterm }")
    check "d: 1-minute limit: SIGTERM ${after} s after start (limit checked every 30 s)" \
        fcmp "$after >= 59 && $after <= 95"
    check "d: last heartbeat ${grace} s after SIGTERM (KillWait=5, then SIGKILL)" \
        fcmp "$grace >= 3 && $grace <= 7"
    check "d: element ends as $st" test "$st" = JobState=TIMEOUT
fi

echo "$npass passed, $nfail failed"
[[ $nfail -eq 0 ]]
