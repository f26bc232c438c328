#!/usr/bin/env bash
# Stop the daemons started by tests/slurm/start-local-slurm.sh, by their pid files
# (slurmd, slurmctld, slurmdbd, mariadbd, munged). Leaves configuration, accounting database
# and packages in place, so a later start is quick. Safe to run when nothing is running.
set -uo pipefail

if [[ $EUID -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
        exec sudo -E "$0" "$@"
    fi
    echo "stop-local-slurm.sh: must run as root (or with sudo available)" >&2
    exit 1
fi

RUN=/run/sabp-slurm
rc=0

stop_pidfile() {
    local name=$1 pidfile=$2 pid i
    if [[ ! -s $pidfile ]]; then
        echo "[stop-local-slurm] $name: no pid file ($pidfile)" >&2
        return 0
    fi
    pid=$(cat "$pidfile")
    if ! kill -0 "$pid" 2>/dev/null; then
        echo "[stop-local-slurm] $name: pid $pid not running" >&2
        rm -f "$pidfile"
        return 0
    fi
    echo "[stop-local-slurm] stopping $name (pid $pid)" >&2
    kill -TERM "$pid"
    for ((i = 0; i < 60; i++)); do
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.5
    done
    if kill -0 "$pid" 2>/dev/null; then
        echo "[stop-local-slurm] $name (pid $pid) ignored SIGTERM for 30 s: SIGKILL" >&2
        kill -KILL "$pid" 2>/dev/null || true
        sleep 1
        if kill -0 "$pid" 2>/dev/null; then
            echo "[stop-local-slurm] could not stop $name (pid $pid)" >&2
            rc=1
            return
        fi
    fi
    rm -f "$pidfile"
}

stop_pidfile slurmd "$RUN/slurmd.pid"
stop_pidfile slurmctld "$RUN/slurmctld.pid"
stop_pidfile slurmdbd "$RUN/slurmdbd.pid"
stop_pidfile mariadbd "$RUN/mysql/mariadbd.pid"
stop_pidfile munged /run/munge/munged.pid
exit $rc
