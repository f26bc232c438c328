#!/usr/bin/env bash
# Install (if needed) and start a single-node SLURM on this machine, by hand (no systemd):
#   munged (as the munge user) -> [mariadbd -> slurmdbd] -> slurmctld -> slurmd -N localhost
# One node `localhost` with this machine's CPUs and memory, one default partition `debug`.
#
# Idempotent: running it again with everything up only re-checks the cluster (and restarts the
# SLURM daemons if the generated slurm.conf changed). Exits non-zero, with the daemons' logs,
# if the node does not come up idle or a trivial `srun hostname` / `sbatch --wrap` fails.
#
# Environment:
#   SABP_SLURM_ACCOUNTING=1   (default) run slurmdbd over a private MariaDB so that `sacct`
#                             works (the Snakemake SLURM plugin's default status path).
#                             0: no accounting; then Snakemake must be run with
#                             `--slurm-status-command squeue` (sacct fails without slurmdbd).
#   SABP_SLURM_DB_PORT=3307   TCP port of the private MariaDB (bound to 127.0.0.1 only).
#   SABP_SLURM_FORCE=1        overwrite an /etc/slurm/slurm.conf not written by this script.
#   SABP_SLURM_NO_INSTALL=1   never call apt-get (fail if packages are missing).
#
# Files: /etc/slurm/slurm.conf (the job step drops SLURM_CONF, so it must live there),
# /etc/slurm/slurmdbd.conf, state under /var/lib/sabp-slurm and /var/spool/slurm*, pid files
# under /run/sabp-slurm, logs under /var/log/slurm. Stop with tests/slurm/stop-local-slurm.sh.
set -euo pipefail

if [[ $EUID -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
        exec sudo -E "$0" "$@"
    fi
    echo "start-local-slurm.sh: must run as root (or with sudo available)" >&2
    exit 1
fi

ACCOUNTING=${SABP_SLURM_ACCOUNTING:-1}
DB_PORT=${SABP_SLURM_DB_PORT:-3307}
MARKER="# Written by sabp tests/slurm/start-local-slurm.sh"
STATE=/var/lib/sabp-slurm
RUN=/run/sabp-slurm
LOGDIR=/var/log/slurm
CONF=/etc/slurm/slurm.conf
DBD_CONF=/etc/slurm/slurmdbd.conf
CLUSTER=sabp
ACCOUNT=sabp

log() { echo "[start-local-slurm] $*" >&2; }

dump_logs() {
    echo "================ daemon logs (tail) ================" >&2
    for f in /var/log/munge/munged.log "$LOGDIR/mariadb.log" "$LOGDIR/slurmdbd.log" \
        "$LOGDIR/slurmctld.log" "$LOGDIR/slurmd.log"; do
        if [[ -f $f ]]; then
            echo "---------------- $f ----------------" >&2
            tail -n 40 "$f" >&2 || true
        fi
    done
    echo "---------------- processes ----------------" >&2
    ps -eo pid,user,args | grep -E 'munged|mariadbd|slurm(dbd|ctld|d)' | grep -v grep >&2 || true
}

fail() {
    log "FAILED: $*"
    dump_logs
    exit 1
}

trap 'rc=$?; if [[ $rc -ne 0 ]]; then log "error (exit $rc) at line $LINENO"; dump_logs; fi' EXIT

# pid_alive PIDFILE: the pid file exists and names a live process
pid_alive() {
    [[ -s $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null
}

# wait_for SECONDS DESCRIPTION COMMAND...: poll COMMAND every 0.5 s
wait_for() {
    local secs=$1 what=$2
    shift 2
    local i
    for ((i = 0; i < secs * 2; i++)); do
        if "$@" >/dev/null 2>&1; then
            return 0
        fi
        sleep 0.5
    done
    fail "timed out after ${secs}s waiting for $what"
}

# ---------------------------------------------------------------- install
need=(slurmctld slurmd sbatch srun sinfo munged munge)
pkgs=(slurmctld slurmd slurm-client munge)
if [[ $ACCOUNTING == 1 ]]; then
    need+=(slurmdbd sacct sacctmgr mariadbd mariadb-install-db mariadb)
    pkgs+=(slurmdbd mariadb-server mariadb-client)
fi
missing=()
for c in "${need[@]}"; do
    command -v "$c" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin command -v "$c" >/dev/null 2>&1 ||
        missing+=("$c")
done
export PATH=$PATH:/usr/sbin:/sbin
if ((${#missing[@]})); then
    [[ ${SABP_SLURM_NO_INSTALL:-0} == 1 ]] && fail "missing commands: ${missing[*]}"
    log "installing ${pkgs[*]} (missing: ${missing[*]})"
    # Keep the packages' init scripts / systemd units from starting daemons: we start them by
    # hand below, with our own configuration.
    policy_created=0
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
        chmod +x /usr/sbin/policy-rc.d
        policy_created=1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq || fail "apt-get update"
    apt-get install -y -qq --no-install-recommends "${pkgs[@]}" >/tmp/sabp-slurm-apt.log 2>&1 ||
        { tail -n 30 /tmp/sabp-slurm-apt.log >&2; fail "apt-get install ${pkgs[*]}"; }
    ((policy_created)) && rm -f /usr/sbin/policy-rc.d
fi

mkdir -p "$STATE" "$RUN" "$LOGDIR" /etc/slurm /var/spool/slurmctld /var/spool/slurmd
chown slurm:slurm "$RUN" "$LOGDIR" /var/spool/slurmctld
chmod 755 "$RUN"

# ---------------------------------------------------------------- munge
mkdir -p /run/munge /var/log/munge /var/lib/munge /etc/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
chmod 755 /run/munge
if [[ ! -s /etc/munge/munge.key ]]; then
    log "creating /etc/munge/munge.key"
    mungekey --create --keyfile=/etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
if ! pid_alive /run/munge/munged.pid || ! (munge -n | unmunge) >/dev/null 2>&1; then
    log "starting munged"
    rm -f /run/munge/munged.pid
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid ||
        fail "munged did not start"
    wait_for 20 "munge to answer" bash -c 'munge -n | unmunge'
fi

# ---------------------------------------------------------------- slurm.conf
# (written before slurmdbd starts: sacctmgr reads it to find slurmdbd)
if [[ $ACCOUNTING == 1 ]]; then
    ACCT_LINES="AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=30"
else
    ACCT_LINES="AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none"
fi
# The node line is what slurmd detects on this hardware, renamed to `localhost`.
hw=$(slurmd -C | head -n 1) || fail "slurmd -C"
node_line=$(echo "$hw" | sed -E 's/^NodeName=[^ ]+/NodeName=localhost/; s/ UpTime=.*$//')
ncpus=$(echo "$hw" | sed -nE 's/.* CPUs=([0-9]+).*/\1/p')
new_conf=$(
    cat <<EOF
$MARKER
# Single-node SLURM for the sabp SLURM test: one node localhost with this machine's CPUs.
ClusterName=$CLUSTER
SlurmctldHost=localhost
SlurmUser=slurm
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
ReturnToService=2
MinJobAge=300
KillWait=5
InactiveLimit=0
SlurmdTimeout=300
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=$RUN/slurmctld.pid
SlurmdPidFile=$RUN/slurmd.pid
SlurmctldLogFile=$LOGDIR/slurmctld.log
SlurmdLogFile=$LOGDIR/slurmd.log
JobCompType=jobcomp/none
$ACCT_LINES
DefMemPerCPU=1000
$node_line State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
)
if [[ -f $CONF ]] && ! grep -qF "$MARKER" "$CONF" && [[ ${SABP_SLURM_FORCE:-0} != 1 ]]; then
    fail "$CONF exists and was not written by this script (set SABP_SLURM_FORCE=1)"
fi
if [[ ! -f $CONF ]] || [[ "$(cat "$CONF")" != "$new_conf" ]]; then
    if pid_alive "$RUN/slurmctld.pid" || pid_alive "$RUN/slurmd.pid"; then
        log "slurm.conf changed: restarting slurmctld and slurmd"
        for p in "$RUN/slurmd.pid" "$RUN/slurmctld.pid"; do
            pid_alive "$p" && kill "$(cat "$p")"
            for _ in $(seq 40); do pid_alive "$p" || break; sleep 0.5; done
        done
    fi
    printf '%s\n' "$new_conf" >"$CONF"
fi
chmod 644 "$CONF"

# ---------------------------------------------------------------- accounting
if [[ $ACCOUNTING == 1 ]]; then
    DATADIR=$STATE/mysql
    SOCK=$RUN/mysql/mysqld.sock
    mkdir -p "$RUN/mysql"
    chown mysql:mysql "$RUN/mysql"
    touch "$LOGDIR/mariadb.log"
    chown mysql:mysql "$LOGDIR/mariadb.log"
    if [[ ! -d $DATADIR/mysql ]]; then
        log "initialising a private MariaDB in $DATADIR"
        mkdir -p "$DATADIR"
        chown mysql:mysql "$DATADIR"
        mariadb-install-db --no-defaults --user=mysql --datadir="$DATADIR" \
            --auth-root-authentication-method=socket --skip-test-db \
            >"$LOGDIR/mariadb-install.log" 2>&1 || fail "mariadb-install-db"
    fi
    if ! pid_alive "$RUN/mysql/mariadbd.pid"; then
        log "starting mariadbd on 127.0.0.1:$DB_PORT"
        setsid mariadbd --no-defaults --user=mysql --datadir="$DATADIR" --socket="$SOCK" \
            --pid-file="$RUN/mysql/mariadbd.pid" --port="$DB_PORT" --bind-address=127.0.0.1 \
            --skip-name-resolve --log-error="$LOGDIR/mariadb.log" \
            --innodb-buffer-pool-size=128M --innodb-lock-wait-timeout=900 \
            </dev/null >>"$LOGDIR/mariadb.log" 2>&1 &
        wait_for 60 "mariadbd" mariadb-admin --socket="$SOCK" ping
    fi
    if [[ ! -s $STATE/dbpass ]]; then
        (umask 077 && head -c 18 /dev/urandom | base64 | tr -d '/+=' >"$STATE/dbpass")
    fi
    DBPASS=$(cat "$STATE/dbpass")
    mariadb --socket="$SOCK" -u root <<SQL || fail "creating the slurm database user"
CREATE DATABASE IF NOT EXISTS slurm_acct_db;
CREATE USER IF NOT EXISTS 'slurm'@'127.0.0.1' IDENTIFIED BY '$DBPASS';
ALTER USER 'slurm'@'127.0.0.1' IDENTIFIED BY '$DBPASS';
GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';
FLUSH PRIVILEGES;
SQL
    new_dbd=$(
        cat <<EOF
$MARKER
AuthType=auth/munge
DbdHost=localhost
SlurmUser=slurm
DebugLevel=info
LogFile=$LOGDIR/slurmdbd.log
PidFile=$RUN/slurmdbd.pid
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$DB_PORT
StorageUser=slurm
StoragePass=$DBPASS
StorageLoc=slurm_acct_db
EOF
    )
    if [[ -f $DBD_CONF ]] && ! grep -qF "$MARKER" "$DBD_CONF" && [[ ${SABP_SLURM_FORCE:-0} != 1 ]]; then
        fail "$DBD_CONF exists and was not written by this script (set SABP_SLURM_FORCE=1)"
    fi
    dbd_changed=0
    if [[ ! -f $DBD_CONF ]] || [[ "$(cat "$DBD_CONF")" != "$new_dbd" ]]; then
        printf '%s\n' "$new_dbd" >"$DBD_CONF"
        dbd_changed=1
    fi
    chown slurm:slurm "$DBD_CONF"
    chmod 600 "$DBD_CONF"
    if ((dbd_changed)) && pid_alive "$RUN/slurmdbd.pid"; then
        log "slurmdbd.conf changed: restarting slurmdbd"
        kill "$(cat "$RUN/slurmdbd.pid")"
        for _ in $(seq 40); do pid_alive "$RUN/slurmdbd.pid" || break; sleep 0.5; done
    fi
    if ! pid_alive "$RUN/slurmdbd.pid"; then
        log "starting slurmdbd"
        slurmdbd || fail "slurmdbd did not start"
    fi
    wait_for 60 "slurmdbd (sacctmgr list cluster)" sacctmgr -n list cluster
    if [[ -z $(sacctmgr -n -P list cluster "$CLUSTER" format=cluster) ]]; then
        sacctmgr -i add cluster "$CLUSTER" >/dev/null || fail "sacctmgr add cluster"
    fi
    if [[ -z $(sacctmgr -n -P list account "$ACCOUNT" format=account) ]]; then
        sacctmgr -i add account "$ACCOUNT" cluster="$CLUSTER" \
            Description="sabp local test" Organization=sabp >/dev/null ||
            fail "sacctmgr add account"
    fi
    users=(root)
    [[ -n ${SUDO_USER:-} && ${SUDO_USER} != root ]] && users+=("$SUDO_USER")
    for u in "${users[@]}"; do
        if [[ -z $(sacctmgr -n -P list assoc user="$u" account="$ACCOUNT" format=user) ]]; then
            sacctmgr -i add user "$u" account="$ACCOUNT" cluster="$CLUSTER" \
                DefaultAccount="$ACCOUNT" >/dev/null || fail "sacctmgr add user $u"
        fi
    done
fi

# ---------------------------------------------------------------- slurmctld, slurmd
if ! pid_alive "$RUN/slurmctld.pid"; then
    log "starting slurmctld"
    slurmctld || fail "slurmctld did not start"
fi
wait_for 60 "slurmctld to answer" scontrol ping
if ! pid_alive "$RUN/slurmd.pid"; then
    log "starting slurmd -N localhost"
    slurmd -N localhost || fail "slurmd did not start"
fi

node_state() { sinfo -h -N -n localhost -o %T 2>/dev/null | head -n 1; }
for ((i = 0; i < 120; i++)); do
    st=$(node_state)
    case $st in
    idle | mixed | allocated | completing) break ;;
    down* | drain* | fail*)
        # e.g. left down by an earlier run; ReturnToService=2 usually handles it
        scontrol update nodename=localhost state=resume >/dev/null 2>&1 || true
        ;;
    esac
    sleep 0.5
done
[[ $st == idle || $st == mixed || $st == allocated || $st == completing ]] ||
    fail "node localhost is '$st', not idle"
log "node localhost is $st ($ncpus CPUs)"

# ---------------------------------------------------------------- smoke test
out=$(timeout 60 srun -N 1 -n 1 -t 1 hostname 2>&1) || fail "srun hostname: $out"
smoke=$(mktemp -d /tmp/sabp-slurm-smoke.XXXXXX)
chmod 777 "$smoke"
jobid=$(timeout 120 sbatch --parsable --wait -t 1 -o "$smoke/out.txt" \
    --wrap 'srun hostname && echo sbatch-ok' 2>"$smoke/err.txt") ||
    fail "sbatch --wrap 'srun hostname' failed: $(cat "$smoke/err.txt" "$smoke/out.txt" 2>/dev/null)"
grep -q sbatch-ok "$smoke/out.txt" ||
    fail "sbatch job $jobid did not write its output: $(cat "$smoke/out.txt" 2>/dev/null)"
if [[ $ACCOUNTING == 1 ]]; then
    # slurmctld sends the job record to slurmdbd asynchronously
    for ((i = 0; i < 40; i++)); do
        state=$(sacct -n -X -P -j "$jobid" -o State 2>/dev/null | head -n 1)
        [[ $state == COMPLETED ]] && break
        sleep 0.5
    done
    [[ $state == COMPLETED ]] || fail "sacct reports job $jobid as '$state', not COMPLETED"
fi
rm -rf "$smoke"
log "SLURM is up: partition debug, node localhost, accounting=$ACCOUNTING (smoke job $jobid ok)"
trap - EXIT
