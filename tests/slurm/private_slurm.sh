#!/usr/bin/env bash
# private_slurm.sh - a throwaway one-node Slurm cluster for tests.
#
#   private_slurm.sh start  DIR   install what is missing, start munged,
#                                 slurmctld and slurmd, wait for the node
#   private_slurm.sh stop   DIR   cancel its jobs, stop exactly those daemons
#   private_slurm.sh status DIR   show which of them are alive
#
# After `start`, a test does `source DIR/env.sh`; that sets SLURM_CONF so
# sbatch/squeue/scontrol/scancel/sinfo talk to the private cluster only.
# Everything the cluster writes (key, sockets, state, spool, logs) lives
# under DIR; no system configuration is written and no service is started.
#
# Knobs (environment):
#   PRIVATE_SLURM_CPUS     advertise this many CPUs instead of the real count
#                          (slurmd runs with config_overrides); lets a test
#                          run more 1-CPU array tasks at once than cores exist
#   PRIVATE_SLURM_TIMEOUT  seconds `start` waits for the node (default 60)
#
# The daemons run as the invoking user (SlurmUser/SlurmdUser = that user),
# root or not; as a non-root user slurmd can run only that user's jobs,
# which is all a test needs.  Only the one-time package installation needs
# root, through sudo when not root.
set -euo pipefail

PATH="$PATH:/usr/sbin:/sbin"
PARTITION=cpu
UNITS=(munge slurmctld slurmd)

die() { echo "private_slurm: error: $*" >&2; exit 1; }
log() { echo "private_slurm: $*" >&2; }

as_root() {
    if [[ $(id -u) -eq 0 ]]; then "$@"; else sudo "$@"; fi
}

# ---------------------------------------------------------------- install --

# True if the init system would start UNIT at boot (systemd or sysv links).
unit_enabled() {
    local u=$1
    compgen -G "/etc/systemd/system/*.wants/$u.service" >/dev/null ||
        compgen -G "/etc/rc[2-5].d/S[0-9][0-9]$u" >/dev/null
}

install_missing() {
    local pkgs=()
    { command -v munged && command -v mungekey && command -v munge; } \
        >/dev/null || pkgs+=(munge)
    command -v slurmctld >/dev/null || pkgs+=(slurmctld)
    command -v slurmd >/dev/null || pkgs+=(slurmd)
    command -v sbatch >/dev/null || pkgs+=(slurm-client)
    [[ ${#pkgs[@]} -eq 0 ]] && return 0
    log "installing ${pkgs[*]} (Debian packages)"

    # The postinst scripts would start system munged/slurmctld/slurmd:
    # a policy-rc.d that denies every start prevents it (kept if present).
    local policy=/usr/sbin/policy-rc.d own_policy=0
    if [[ ! -e $policy ]]; then
        as_root sh -c "printf '#!/bin/sh\nexit 101\n' > $policy && chmod 755 $policy"
        own_policy=1
        trap 'as_root rm -f /usr/sbin/policy-rc.d' EXIT   # also if interrupted
    fi
    local -A was_enabled=()
    local u
    for u in "${UNITS[@]}"; do
        unit_enabled "$u" && was_enabled[$u]=1
    done

    local rc=0 apt=(env DEBIAN_FRONTEND=noninteractive apt-get -q -y
        -o DPkg::Lock::Timeout=300
        -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold
        install --no-install-recommends "${pkgs[@]}")
    as_root "${apt[@]}" >&2 ||
        { as_root apt-get -q update >&2 && as_root "${apt[@]}" >&2; } || rc=$?

    if [[ $own_policy -eq 1 ]]; then as_root rm -f "$policy"; trap - EXIT; fi

    # The postinst scripts also enable the units for boot (systemd links
    # and sysv rc links).  Disable the ones that were not enabled before;
    # `update-rc.d disable` is Debian's way (it also runs systemctl disable)
    # and keeps them disabled across package upgrades.
    for u in "${UNITS[@]}"; do
        if [[ -z ${was_enabled[$u]:-} ]] && unit_enabled "$u"; then
            as_root update-rc.d "$u" disable >/dev/null 2>&1 || true
        fi
    done
    [[ $rc -eq 0 ]] || die "apt-get install ${pkgs[*]} failed (rc=$rc)"
}

# ---------------------------------------------------------------- helpers --

# A TCP port on 127.0.0.1 that nothing uses (listening or connected).
free_port() {
    local p
    for _ in $(seq 1 100); do
        p=$((20000 + RANDOM % 40000))
        if command -v ss >/dev/null; then
            [[ -z $(ss -Htan "( sport = :$p or dport = :$p )") ]] && { echo "$p"; return; }
        elif ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
            echo "$p"; return
        fi
    done
    die "no free TCP port found"
}

# PID from pid file $2 if that process is alive and belongs to cluster $1
# (its command line names the cluster's directory; guards against reuse).
live_pid() {
    local dir=$1 pidfile=$2 pid
    [[ -s $pidfile ]] || return 1
    pid=$(<"$pidfile")
    [[ $pid =~ ^[0-9]+$ ]] && [[ -r /proc/$pid/cmdline ]] || return 1
    tr '\0' ' ' </proc/"$pid"/cmdline | grep -qF -- "$dir/" || return 1
    echo "$pid"
}

log_tails() {
    local dir=$1 f
    for f in "$dir"/log/munged.log "$dir"/log/slurmctld.log "$dir"/log/slurmd.log; do
        [[ -e $f ]] || continue
        echo "----- tail $f" >&2
        tail -n 25 "$f" >&2 || true
    done
}

# Wait up to $1 seconds for command "$2..." to succeed.
wait_for() {
    local limit=$1; shift
    local end=$((SECONDS + limit))
    until "$@" >/dev/null 2>&1; do
        ((SECONDS < end)) || return 1
        sleep 0.2
    done
}

node_idle() {
    [[ $(timeout 10 sinfo -h -N -n "$NODE" -o %T 2>/dev/null) == idle ]]
}

# ------------------------------------------------------------------ start --

write_conf() {
    local dir=$1 user ctld_port slurmd_port node_line
    user=$(id -un)
    ctld_port=$(free_port)
    slurmd_port=$(free_port)
    while [[ $slurmd_port == "$ctld_port" ]]; do slurmd_port=$(free_port); done

    # Real hardware of this machine, as slurmd itself sees it.
    node_line=$(SLURM_CONF=/dev/null slurmd -C 2>/dev/null | head -n 1)
    [[ $node_line == NodeName=* ]] || die "slurmd -C gave: $node_line"
    node_line="NodeName=$NODE ${node_line#NodeName=* }"
    local overrides=""
    if [[ -n ${PRIVATE_SLURM_CPUS:-} ]]; then
        [[ $PRIVATE_SLURM_CPUS =~ ^[1-9][0-9]*$ ]] || die "PRIVATE_SLURM_CPUS=$PRIVATE_SLURM_CPUS"
        node_line="NodeName=$NODE CPUs=$PRIVATE_SLURM_CPUS $(grep -o 'RealMemory=[0-9]*' <<<"$node_line")"
        overrides="SlurmdParameters=config_overrides"
    fi

    : >"$dir/plugstack.conf"   # keeps slurm from reading /etc/slurm/plugstack.conf
    cat >"$dir/slurm.conf" <<EOF
# Private test cluster written by private_slurm.sh; see tests/slurm/README.md
ClusterName=talustest
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port

AuthType=auth/munge
CredType=cred/munge
# cred_expire also sets how long a requeued job is held (BeginTime =
# requeue time + cred_expire + 1 s); the default 120 s would stall tests.
AuthInfo=socket=$dir/munge/munge.socket,cred_expire=10

StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
MailProg=/bin/true

# No cgroups: works in containers/gVisor; jobs are tracked by /proc.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
# One line per finished job (sacct needs slurmdbd, which we do not run).
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.log
MpiDefault=none
SwitchType=switch/none

# Each 1-CPU task gets its own core, so several run at once.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Re-evaluate pending jobs every few seconds instead of the 30-60 s default.
SchedulerParameters=bf_interval=2,sched_interval=2
JobRequeue=1
ReturnToService=2
KillWait=5
MinJobAge=30
InactiveLimit=0
OverTimeLimit=0
Waittime=0
SlurmctldTimeout=30
SlurmdTimeout=30
MessageTimeout=10
$overrides

$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=$PARTITION Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF

    cat >"$dir/env.sh" <<EOF
# source me: points the Slurm client commands at the private cluster
export SLURM_CONF='$dir/slurm.conf'
export PRIVATE_SLURM_DIR='$dir'
export PRIVATE_SLURM_PARTITION='$PARTITION'
export PRIVATE_SLURM_NODE='$NODE'
export PRIVATE_SLURM_MUNGE_SOCKET='$dir/munge/munge.socket'
EOF
}

start_failed() {
    local dir=$1; shift
    echo "private_slurm: error: $*" >&2
    log_tails "$dir"
    cmd_stop "$dir" >/dev/null 2>&1 || true
    exit 1
}

cmd_start() {
    local dir=$1 t0=$SECONDS t0r=$EPOCHREALTIME limit=${PRIVATE_SLURM_TIMEOUT:-60}
    install_missing

    if live_pid "$dir" "$dir/run/slurmctld.pid" >/dev/null ||
        live_pid "$dir" "$dir/run/slurmd.pid" >/dev/null ||
        live_pid "$dir" "$dir/munge/munged.pid" >/dev/null; then
        die "a cluster is already running in $dir (run: $0 stop $dir)"
    fi
    mkdir -p "$dir"/{munge,state,spool,run,log}
    chmod 0700 "$dir/state" "$dir/spool"
    chmod 0755 "$dir/munge"   # munged refuses a group/world-writable socket dir
    rm -f "$dir"/log/*.log "$dir"/munge/munge.socket*

    # munged with its own key and socket.
    local key=$dir/munge/munge.key
    if [[ ! -s $key ]]; then
        (umask 077; mungekey --create --keyfile="$key" 2>/dev/null ||
            dd if=/dev/urandom of="$key" bs=1024 count=1 status=none)
    fi
    chmod 0600 "$key"
    # DAEMON marks the daemons' environment; slurmstepd inherits it.
    local -a DAEMON=(env "PRIVATE_SLURM_DAEMON_OF=$dir")
    # --force: DIR may be private (mktemp -d makes it 0700), and munged
    # refuses a socket that other users cannot reach; only this user needs it.
    "${DAEMON[@]}" munged --force --socket="$dir/munge/munge.socket" --key-file="$key" \
        --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" \
        --seed-file="$dir/munge/munged.seed" ||
        start_failed "$dir" "munged did not start"
    wait_for 10 sh -c "munge -n --socket='$dir/munge/munge.socket' |
        unmunge --socket='$dir/munge/munge.socket'" ||
        start_failed "$dir" "munged does not answer on $dir/munge/munge.socket"

    write_conf "$dir"
    export SLURM_CONF=$dir/slurm.conf

    # -c: start from empty state even if DIR held an earlier cluster.
    "${DAEMON[@]}" slurmctld -c -f "$SLURM_CONF" || start_failed "$dir" "slurmctld did not start"
    wait_for "$limit" sh -c 'timeout 10 scontrol ping | grep -q UP' ||
        start_failed "$dir" "slurmctld does not answer scontrol ping"
    "${DAEMON[@]}" slurmd -f "$SLURM_CONF" || start_failed "$dir" "slurmd did not start"

    local left=$((limit - (SECONDS - t0)))
    ((left > 5)) || left=5
    wait_for "$left" node_idle || {
        timeout 10 sinfo -N -l >&2 || true
        timeout 10 scontrol show node "$NODE" >&2 || true
        start_failed "$dir" "node $NODE not idle after ${limit}s"
    }
    log "cluster up in $(awk "BEGIN { printf \"%.1f\", $EPOCHREALTIME - $t0r }") s: source $dir/env.sh"
}

# ------------------------------------------------------------------- stop --

# Processes that belong to cluster DIR although no pid file names them:
# slurmstepd (carries the daemon marker) and job processes (SLURM_CONF of
# this cluster plus a SLURM_JOB_ID).  Used only as a last resort.
stray_pids() {
    local dir=$1 files=()
    mapfile -t files < <(grep -lszxF "SLURM_CONF=$dir/slurm.conf" /proc/[0-9]*/environ)
    {
        grep -lszxF "PRIVATE_SLURM_DAEMON_OF=$dir" /proc/[0-9]*/environ
        [[ ${#files[@]} -eq 0 ]] || grep -lsz '^SLURM_JOB_ID=' "${files[@]}"
    } | sed -n 's|^/proc/\([0-9]*\)/environ$|\1|p' | grep -vx "$$" | sort -u || true
}

# True while process $1 exists and is not a zombie (PID 1 here may reap late).
running() {
    local st
    read -r st 2>/dev/null </proc/"$1"/stat || return 1
    st=${st##*) }
    [[ ${st%% *} != Z ]]
}

# terminate SECS PID...: TERM, wait up to SECS, then KILL what is left.
terminate() {
    local secs=$1 p alive=(); shift
    [[ $# -gt 0 ]] || return 0
    kill -TERM "$@" 2>/dev/null || true
    for _ in $(seq 1 $((secs * 10))); do
        alive=()
        for p in "$@"; do running "$p" && alive+=("$p"); done
        [[ ${#alive[@]} -eq 0 ]] && return 0
        sleep 0.1
    done
    kill -KILL "${alive[@]}" 2>/dev/null || true
}

cmd_stop() {
    local dir=$1 ctld slurmd munged jobs
    if ! compgen -G "$dir/run/*.pid" >/dev/null && [[ ! -e $dir/munge/munged.pid ]]; then
        log "nothing to stop in $dir"; return 0
    fi
    ctld=$(live_pid "$dir" "$dir/run/slurmctld.pid" || true)
    slurmd=$(live_pid "$dir" "$dir/run/slurmd.pid" || true)
    munged=$(live_pid "$dir" "$dir/munge/munged.pid" || true)

    # Cancel jobs first: slurmd leaves running job steps alone on shutdown.
    if [[ -n $ctld && -n $slurmd ]]; then
        export SLURM_CONF=$dir/slurm.conf
        mapfile -t jobs < <(timeout 10 squeue -h -o %A 2>/dev/null || true)
        if [[ ${#jobs[@]} -gt 0 ]]; then
            timeout 10 scancel "${jobs[@]}" 2>/dev/null || true
            # shellcheck disable=SC2016  # expanded by sh, on each try
            wait_for 15 sh -c '[ -z "$(timeout 10 squeue -h -t R,CG -o %A)" ]' || true
        fi
    fi
    # Slurm daemons first, then the munged they authenticate with.
    # shellcheck disable=SC2086  # zero or more pids
    terminate 10 $slurmd $ctld
    # shellcheck disable=SC2086
    terminate 10 $munged
    # Leftovers if slurmd died before its jobs (slurmstepd ignores TERM).
    mapfile -t jobs < <(stray_pids "$dir")
    terminate 2 "${jobs[@]}"
    rm -f "$dir"/run/*.pid "$dir"/munge/munged.pid "$dir"/munge/munge.socket*
    log "stopped cluster in $dir"
}

cmd_status() {
    local dir=$1 f pid rc=0
    for f in munge/munged.pid run/slurmctld.pid run/slurmd.pid; do
        if pid=$(live_pid "$dir" "$dir/$f"); then
            echo "$(basename "$f" .pid): running (pid $pid)"
        else
            echo "$(basename "$f" .pid): not running"; rc=1
        fi
    done
    if [[ $rc -eq 0 ]]; then SLURM_CONF=$dir/slurm.conf timeout 10 sinfo -N -l || true; fi
    return $rc
}

# ------------------------------------------------------------------- main --

[[ $# -eq 2 ]] || die "usage: $0 start|stop|status DIR"
NODE=$(hostname -s)
DIR=$(realpath -m -- "$2")
# The path goes into slurm.conf and AuthInfo, whose parser splits at commas.
[[ $DIR =~ ^[A-Za-z0-9._/+-]+$ ]] || die "DIR must match [A-Za-z0-9._/+-]+: $DIR"
case $1 in
    start) cmd_start "$DIR" ;;
    stop) cmd_stop "$DIR" ;;
    status) cmd_status "$DIR" ;;
    *) die "usage: $0 start|stop|status DIR" ;;
esac
