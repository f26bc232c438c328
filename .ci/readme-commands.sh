#!/usr/bin/env bash
# The README as a new user reads it. In a temporary copy of the repository (so that no
# results/, .snakemake/ or report.html is left behind), a fresh virtual environment with
# only the README's reproduction install (`pip install -e '.[workflow]'`), then the README's
# other commands: the tiny workflow run, the report, the recovery commands, the command line
# (`train`, `rollout`, `--help`), the SLURM profile's dry run, and a dry run of every other
# `snakemake` command of the README. The tests' environment (`.[workflow,test]`) cannot show
# a package that only the test extra brings in (pygments, for `--report`, was one).
#
#   bash .ci/readme-commands.sh          # called by .ci/run after pytest; a few minutes
#   SABP_README_KEEP=1 bash .ci/readme-commands.sh   # keep the temporary copy to inspect
#
# Every command is written here as the README has it, and checked to be in README.md or
# config/README.md (the shipped configs' commands) word for word (continuation lines joined),
# so that editing one without the other fails here. Where the README runs the default config
# (the paper: 19 minutes), the run is on config/tiny.yaml instead (`--configfile
# config/tiny.yaml` appended), or a dry run (`-n` appended).
# Exits non-zero, with the failing command's output, on the first failure.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
tiny=(--configfile config/tiny.yaml)

# README.md and config/README.md with their backslash-continued lines joined, to look
# commands up in
readme=$(sed -e ':a' -e '/\\$/{N; s/\\\n[[:space:]]*//; ta' -e '}' "$repo/README.md" \
  "$repo/config/README.md" "$repo/docs/workflow.md" "$repo/docs/cluster.md")

tmp=$(mktemp -d "${TMPDIR:-/tmp}/sabp-readme.XXXXXX")
if [[ ${SABP_README_KEEP:-0} == 1 ]]; then
  trap 'echo "readme: kept $tmp" >&2' EXIT
else
  trap 'rm -rf "$tmp"' EXIT
fi
work=$tmp/sabp  # the "fresh clone": the repository's files, nothing that git ignores
logs=$tmp/logs
mkdir -p "$work" "$logs"

started=$SECONDS
n_steps=0

fail() {
  echo "readme: FAILED: $*" >&2
  exit 1
}

# in_readme TEXT: fail unless README.md or config/README.md has TEXT word for word
in_readme() {
  grep -qF -- "$1" <<<"$readme" ||
    fail "not in README.md, config/README.md, docs/workflow.md or docs/cluster.md (update it and this script together): $1"
}

# step TEXT [ARG...]: TEXT, a command of the README (checked), run with ARGs appended
step() {
  local text=$1
  shift
  in_readme "$text"
  run "$text${*:+ $*}"
}

# run CODE: evaluate CODE (shell code, quotes and all) in this shell, so that `.
# .venv/bin/activate` lasts; its output goes to a log, printed when it fails
run() {
  n_steps=$((n_steps + 1))
  local log t0=$SECONDS
  log=$logs/$(printf '%02d' "$n_steps").log
  echo "readme: \$ $1"
  if ! { eval "$1"; } >"$log" 2>&1; then
    tail -n 60 "$log" >&2
    fail "$1 (its log's last lines above; SABP_README_KEEP=1 keeps the whole log)"
  fi
  echo "readme:   ok ($((SECONDS - t0)) s)"
}

# expect WHAT CMD...: fail with WHAT unless CMD succeeds
expect() {
  local what=$1
  shift
  "$@" || fail "$what"
}

last_log() { cat "$logs/$(printf '%02d' "$n_steps").log"; }

# ----------------------------------------------------------------------------- the clone
# Tracked files and new ones that git does not ignore: what a clone of this commit holds
# (plus the work in progress, when run by hand before committing).
(cd "$repo" && git ls-files -z --cached --others --exclude-standard |
  tar --null -T - --ignore-failed-read -cf - 2>/dev/null) | tar -xf - -C "$work"
cd "$work"

# Out of the caller's environment (.ci/run's venv, or a developer's), whose snakemake would
# otherwise answer for one missing in the README venv; the checks after activation and install
# catch a fallback to a Python further down PATH.
if [[ -n ${VIRTUAL_ENV:-} ]]; then
  PATH=$(tr ':' '\n' <<<"$PATH" | grep -vxF "$VIRTUAL_ENV/bin" | paste -sd: -)
  unset VIRTUAL_ENV
fi
unset PYTHONPATH PYTHONHOME

# ----------------------------------------------------------------------------- install
venv='python3 -m venv .venv && . .venv/bin/activate'
in_readme "$venv"
run "$venv"
expect "python is not the README venv's: $(command -v python)" \
  test "$(command -v python)" = "$work/.venv/bin/python"

in_readme "snakemake --cores 2"
step "pip install -e '.[workflow]'"
expect "snakemake is not the README venv's: $(command -v snakemake)" \
  test "$(command -v snakemake)" = "$work/.venv/bin/snakemake"

# ----------------------------------------------------------------------------- dry runs
step "snakemake -n" "${tiny[@]}"
expect "snakemake -n planned no job" grep -q "This was a dry-run" <(last_log)
# ----------------------------------------------------------------------------- SLURM
# The README's `export SABP_SLURM_PARTITION=<partition> SABP_SLURM_ACCOUNT=<account>`, with
# the names of the local test cluster (tests/slurm/start-local-slurm.sh); a dry run submits
# nothing and needs no SLURM. Before the tiny run, so that it has jobs to plan.
in_readme "export SABP_SLURM_PARTITION=<partition> SABP_SLURM_ACCOUNT=<account>"
export SABP_SLURM_PARTITION=debug SABP_SLURM_ACCOUNT=sabp
step "snakemake --profile profiles/slurm -n" "${tiny[@]}"
expect "the SLURM dry run planned no job" grep -q "This was a dry-run" <(last_log)

# ----------------------------------------------------------------------------- the tiny run
step "snakemake --cores 2 --configfile config/tiny.yaml"
n_figures=$(find results/figures -name '*.png' | wc -l)
expect "the tiny run drew $n_figures figures" test "$n_figures" -ge 8
step "snakemake --report report.html" "${tiny[@]}"
expect "report.html is missing or small" test "$(stat -c %s report.html)" -gt 10000
# After a crash: the same command again has nothing left to do
step "snakemake --unlock && snakemake --cores 2" "${tiny[@]}"
expect "rerun after --unlock was not a no-op" grep -q "Nothing to be done" <(last_log)

# ----------------------------------------------------------------------------- the command line
step "python -m sabp train --omega 1 --pe-train inf --seed 0 --outdir results/train/demo"
expect "train wrote no policy.npz" test -s results/train/demo/policy.npz
# the README's /tmp/rollout.parquet, here in the temporary folder (nothing left behind)
rollout="python -m sabp rollout --policy results/train/demo/policy.npz --a-p 0.6 --pe-sim 100 --n 10000 --out /tmp/rollout.parquet"
in_readme "$rollout"
run "${rollout//\/tmp\//$tmp/}"
expect "rollout.parquet has not 10000 rows" \
  python -c "import sys, pandas; sys.exit(len(pandas.read_parquet('$tmp/rollout.parquet')) != 10000)"
step "python -m sabp --help"
expect "--help printed no usage" grep -q "^usage: python -m sabp" <(last_log)

# ----------------------------------------------------------------------------- other configs
# The longer runs of README.md and config/README.md (20 minutes to hours each), as dry
# runs: their configs load, validate and plan in this environment.
for cmd in "snakemake --cores 2" \
  "snakemake --cores 2 --configfile config/learner.yaml" \
  "snakemake --cores 2 --configfile config/learner.yaml config/paper-a2c.yaml" \
  "snakemake --cores 2 --configfile config/quick.yaml" \
  "snakemake --cores 2 --config 'seeds=[0,1,2,3,4]'" \
  "snakemake --cores 2 --configfile config/phase-diagram.yaml" \
  "snakemake --cores 2 --configfile config/readings.yaml" \
  "snakemake --cores 2 --configfile config/learners.yaml" \
  "snakemake --cores 2 --configfile config/noise-optimum.yaml" \
  "snakemake --cores 2 --configfile config/paper-a2c.yaml" \
  "snakemake --cores 2 --configfile config/learner-budget.yaml" \
  "snakemake --cores 2 --configfile config/xy-phase-screen.yaml" \
  "snakemake --cores 2 --configfile config/studies.yaml"; do
  step "$cmd" -n
done
# docs/workflow.md's and docs/cluster.md's other commands (tests/test_docs_blocks.py checks
# that every command of their shell blocks is one of this script's)
step "snakemake -n --configfile config/quick.yaml"
step "snakemake --profile profiles/slurm --configfile config/quick.yaml" -n
step "snakemake --profile profiles/slurm" -n "${tiny[@]}"
# the plan of every study (a dry run read by sabp.plan)
step "python -m sabp plan --configfile config/studies.yaml --cores 2 64"
expect "the plan printed no wall time" grep -q "wall time on 64 cores" <(last_log)

echo "readme: all $n_steps README commands passed in $((SECONDS - started)) s"
