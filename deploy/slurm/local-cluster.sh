#!/usr/bin/env bash
# A real, single-node Slurm cluster on localhost, for CI and for trying
# deploy/slurm/sweep.sbatch without access to a real cluster.
#
#   sudo deploy/slurm/local-cluster.sh          # start (idempotent), print sinfo
#   sudo deploy/slurm/local-cluster.sh check    # start + run a 3-task test array job
#   sudo deploy/slurm/local-cluster.sh stop     # kill slurmd, slurmctld, munged
#   sudo deploy/slurm/local-cluster.sh status   # sinfo / squeue
#
# Needs root (it writes /etc/slurm, /var/spool/slurm*, /var/log/slurm and starts
# daemons). Debian/Ubuntu only (apt-get). No systemd needed: the daemons are
# started directly, which also works in containers and gVisor-style sandboxes.
# Cgroups are deliberately not used (proctrack/linuxproc, task/none,
# jobacct_gather/none), so nothing here needs a writable cgroup hierarchy.
#
# Environment knobs:
#   SLURM_WAIT_SECS  how long to wait for the node to become idle (default 60)
#   SLURM_CONF_DIR   where slurm.conf goes (default /etc/slurm)
set -euo pipefail

MODE=${1:-start}
CONF_DIR=${SLURM_CONF_DIR:-/etc/slurm}
CONF=$CONF_DIR/slurm.conf
LOG_DIR=/var/log/slurm
CTLD_SPOOL=/var/spool/slurmctld
D_SPOOL=/var/spool/slurmd
RUN_DIR=/run/slurm
WAIT_SECS=${SLURM_WAIT_SECS:-60}
HOST=$(hostname -s)

log() { printf '[local-cluster] %s\n' "$*" >&2; }
die() { printf '[local-cluster] ERROR: %s\n' "$*" >&2; exit 1; }

pid_alive() { # pidfile
    [[ -s $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null
}

dump_logs() {
    local f
    local n
    for f in "$LOG_DIR/slurmctld.log" "$LOG_DIR/slurmd.log" /var/log/munge/munged.log; do
        n=40
        [[ $f == */munged.log ]] && n=10
        if [[ -f $f ]]; then
            printf '\n===== tail -n %s %s =====\n' "$n" "$f" >&2
            tail -n "$n" "$f" >&2 || true
        fi
    done
}

stop_daemon() { # name pidfile
    local name=$1 pidfile=$2 pid i
    if pid_alive "$pidfile"; then
        pid=$(cat "$pidfile")
        log "stopping $name (pid $pid)"
        kill "$pid" 2>/dev/null || true
        for i in $(seq 1 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.2
        done
        if kill -0 "$pid" 2>/dev/null; then
            log "$name did not exit, sending SIGKILL"
            kill -9 "$pid" 2>/dev/null || true
        fi
    fi
    rm -f "$pidfile"
}

do_stop() {
    stop_daemon slurmd "$RUN_DIR/slurmd.pid"
    stop_daemon slurmctld "$RUN_DIR/slurmctld.pid"
    stop_daemon munged /run/munge/munged.pid
    log "stopped"
}

need_root() {
    [[ $(id -u) -eq 0 ]] || die "must run as root (it writes /etc/slurm and starts daemons)"
}

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
        command -v sbatch >/dev/null && command -v munged >/dev/null; then
        return
    fi
    log "installing slurm-wlm + munge via apt-get"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq slurm-wlm munge >/dev/null
}

start_munge() {
    install -d -m 0700 -o munge -g munge /etc/munge
    install -d -m 0755 -o munge -g munge /run/munge /var/lib/munge /var/log/munge
    if [[ ! -s /etc/munge/munge.key ]]; then
        log "creating /etc/munge/munge.key"
        if command -v mungekey >/dev/null; then
            mungekey --create --keyfile=/etc/munge/munge.key --force
        else
            dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
        fi
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
    if pid_alive /run/munge/munged.pid && munge -n </dev/null | unmunge >/dev/null 2>&1; then
        return
    fi
    log "starting munged"
    rm -f /run/munge/munged.pid
    # munged refuses to run as root; run it as its own user like the service does.
    runuser -u munge -- /usr/sbin/munged
    local i
    for i in $(seq 1 50); do
        munge -n </dev/null | unmunge >/dev/null 2>&1 && return
        sleep 0.2
    done
    dump_logs
    die "munged did not come up (munge -n | unmunge fails)"
}

write_conf() {
    local cpus mem tmp
    cpus=$(nproc)
    # RealMemory must not exceed what slurmd detects, or the node is drained
    # ("Low RealMemory"). Leave ~5% (at least 256 MB) of headroom.
    mem=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -n1)
    [[ -n $mem ]] || mem=$(awk '/MemTotal/ {print int($2/1024)}' /proc/meminfo)
    mem=$((mem - (mem / 20 > 256 ? mem / 20 : 256)))
    ((mem > 100)) || mem=100

    install -d -m 0755 "$CONF_DIR"
    tmp=$(mktemp)
    cat >"$tmp" <<EOF
# Written by deploy/slurm/local-cluster.sh -- single-node test cluster.
ClusterName=gnprl-ci
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
SlurmctldPidFile=$RUN_DIR/slurmctld.pid
SlurmdPidFile=$RUN_DIR/slurmd.pid
StateSaveLocation=$CTLD_SPOOL
SlurmdSpoolDir=$D_SPOOL
SlurmctldLogFile=$LOG_DIR/slurmctld.log
SlurmdLogFile=$LOG_DIR/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
MinJobAge=300
KillWait=10
Waittime=0
MaxArraySize=100001
MaxJobCount=100000
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
    if ! cmp -s "$tmp" "$CONF"; then
        log "writing $CONF (CPUs=$cpus RealMemory=$mem)"
        install -m 0644 "$tmp" "$CONF"
        CONF_CHANGED=1
    fi
    rm -f "$tmp"
    # cgroup.conf is only read by cgroup plugins, which this config does not
    # load; keep a harmless one so nothing complains if it looks for it.
    if [[ ! -f $CONF_DIR/cgroup.conf ]]; then
        printf '# local-cluster.sh: cgroup plugins are not used (proctrack/linuxproc, task/none)\nCgroupPlugin=autodetect\n' \
            >"$CONF_DIR/cgroup.conf"
    fi
    install -d -m 0755 "$LOG_DIR" "$CTLD_SPOOL" "$D_SPOOL" "$RUN_DIR"
}

node_state() {
    sinfo -h -N -n "$HOST" -o '%T' 2>/dev/null | head -n1
}

do_start() {
    need_root
    install_packages
    start_munge
    CONF_CHANGED=0
    write_conf
    export SLURM_CONF=$CONF

    if ((CONF_CHANGED)) && { pid_alive "$RUN_DIR/slurmctld.pid" || pid_alive "$RUN_DIR/slurmd.pid"; }; then
        log "config changed: restarting daemons"
        stop_daemon slurmd "$RUN_DIR/slurmd.pid"
        stop_daemon slurmctld "$RUN_DIR/slurmctld.pid"
    fi
    if ! pid_alive "$RUN_DIR/slurmctld.pid"; then
        log "starting slurmctld"
        # -c: start clean (ignore saved state from earlier runs of this script)
        slurmctld -c -f "$CONF" || { dump_logs; die "slurmctld failed to start"; }
    fi
    if ! pid_alive "$RUN_DIR/slurmd.pid"; then
        log "starting slurmd"
        slurmd -N "$HOST" -f "$CONF" || { dump_logs; die "slurmd failed to start"; }
    fi

    local i state=""
    for ((i = 0; i < WAIT_SECS * 2; i++)); do
        state=$(node_state || true)
        case $state in
        idle* | mixed* | allocated* | completing*) break ;;
        down* | drain*) scontrol update NodeName="$HOST" State=RESUME >/dev/null 2>&1 || true ;;
        esac
        sleep 0.5
    done
    case $state in
    idle* | mixed* | allocated* | completing*) ;;
    *)
        sinfo -N -l >&2 || true
        scontrol show node "$HOST" >&2 || true
        dump_logs
        die "node $HOST not ready after ${WAIT_SECS}s (state: '${state:-no answer from slurmctld}')"
        ;;
    esac
    log "cluster up (node $HOST: $state)"
    sinfo
}

do_check() {
    local dir out i ok=1
    dir=$(mktemp -d /tmp/local-cluster-check.XXXXXX)
    # shellcheck disable=SC2016 # expanded by the job, not here
    out=$(sbatch --parsable --wait --array=0-2 --cpus-per-task=1 --chdir="$dir" \
        --output="$dir/check-%A_%a.out" \
        --wrap 'echo $SLURM_ARRAY_TASK_ID $SLURM_ARRAY_TASK_COUNT $SLURM_CPUS_PER_TASK') ||
        { dump_logs; die "test array job failed (sbatch: $out)"; }
    log "test array job $out finished"
    for i in 0 1 2; do
        local f=("$dir"/check-*_"$i".out)
        if [[ -f ${f[0]} ]] && [[ $(cat "${f[0]}") == "$i 3 1" ]]; then
            printf '  task %s: %s\n' "$i" "$(cat "${f[0]}")"
        else
            printf '  task %s: unexpected output: %s\n' "$i" "$(cat "${f[0]}" 2>/dev/null || echo '<missing>')"
            ok=0
        fi
    done
    rm -rf "$dir"
    ((ok)) || { dump_logs; die "test array job produced wrong output"; }
    log "test array job OK"
}

case $MODE in
start) do_start ;;
check) do_start && do_check ;;
stop) need_root && do_stop ;;
status) SLURM_CONF=$CONF sinfo && SLURM_CONF=$CONF squeue ;;
*) die "usage: $0 [start|check|stop|status]" ;;
esac
