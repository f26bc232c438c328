#!/usr/bin/env bash
# CI step for the SLURM test alone: start a local single-node SLURM, run tests/test_slurm.py
# against it, stop SLURM again (only if this script started it). Exits non-zero on failure.
# Expects the project installed in .venv (pip install -e '.[workflow,test]'), as .ci/run does.
set -uo pipefail
cd "$(dirname "$0")/.."

if [[ -f .venv/bin/activate ]]; then
    # shellcheck disable=SC1091
    . .venv/bin/activate
fi

was_up=0
if pgrep -F /run/sabp-slurm/slurmctld.pid >/dev/null 2>&1; then
    was_up=1
fi
if ! bash tests/slurm/start-local-slurm.sh; then
    echo "ci/slurm: the local SLURM did not start (logs above)" >&2
    exit 1
fi

export SABP_TEST_SLURM=1
timeout -s INT 2400 python -m pytest -m slurm -v -s tests/test_slurm.py
rc=$?

if [[ $was_up == 0 ]]; then
    bash tests/slurm/stop-local-slurm.sh || { [[ $rc -eq 0 ]] && rc=1; }
fi
if [[ $rc -ne 0 ]]; then
    echo "ci/slurm: SLURM test failed (rc $rc)" >&2
fi
exit $rc
