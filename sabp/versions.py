"""The code versions of the workflow's stages: one home for them (the rules pass them as a
``code_version`` param, so that a bump reruns that stage and everything downstream; the
workflow does not rerun on code edits) and the versions the results document checks its
tables against (``TABLE_VERSIONS``: a table made under other versions is stale).

Bump a version after a change that changes that stage's results:
- TRAIN: sabp/training.py or workflow/scripts/train.py (retrains everything; a learner other
  than ours has its own ``code_version`` in sabp/learners.py).
  3: the float32 forward pass and the counter-based noise of the episodes.
- ROLLOUT: sabp/rollout.py, sabp/swarm.py or sabp/physics.py (reruns rollouts, paths and
  everything downstream, never training).
  3: actions from the factored von Mises layer (sabp.policy.low_rank_head), draw vectorised.
  4: the float32 forward pass (transposed layers, float32 tanh and exp) and counter-based
  float32 normals with a float32 heading sin/cos in the integrator.
- PATHS: workflow/scripts/paths.py (reruns paths onward).
- ASTAR: sabp/astar.py.
- NOISE_OPTIMUM: sabp/noise_optimum/. 2: psi's fluctuation within a decision
  (NoiseOptimumSettings.within_step, default true).
- METRICS: sabp/metrics.py or the aggregate script. 2: common bins per comparison; T_w
  quantiles in the summary; no per-group metric files.
- CLAIMS: sabp/claims.py (reruns the claims and readings tables only). 3: columns
  seeds_holding and per_seed. 4: effects with intervals and interval verdicts.
- PLOTS: sabp/plots/, sabp/figures.py or workflow/scripts/plot.py (redraws every figure).
- RESULTS_DOC: sabp/results_doc.py or its template (re-renders the results document).
"""

from __future__ import annotations

TRAIN = 3
ROLLOUT = 4
PATHS = 2
ASTAR = 1
NOISE_OPTIMUM = 2
METRICS = 2
CLAIMS = 4
PLOTS = 2
RESULTS_DOC = 1

# the stages each table of results/tables/ is made by (sabp.results_doc checks them)
TABLE_VERSIONS: dict[str, tuple[str, ...]] = {
    "claims.csv": ("TRAIN", "ROLLOUT", "METRICS", "CLAIMS"),
    "readings.csv": ("TRAIN", "ROLLOUT", "METRICS", "CLAIMS"),
    "readings_training.csv": ("TRAIN", "PLOTS"),
    "optimality.csv": ("TRAIN", "ROLLOUT", "PATHS", "ASTAR", "METRICS"),
    "noise_optimum.csv": ("TRAIN", "ROLLOUT", "NOISE_OPTIMUM"),
    "claim6_dp.csv": ("TRAIN", "ROLLOUT", "NOISE_OPTIMUM", "METRICS"),
    "learners.csv": ("TRAIN", "ROLLOUT", "PATHS", "ASTAR", "PLOTS"),
    "phase_diagram.csv": ("TRAIN", "ROLLOUT", "ASTAR", "METRICS", "PLOTS"),
    "esm.csv": ("TRAIN", "ROLLOUT", "METRICS"),
    "metric_sensitivity.csv": ("TRAIN", "ROLLOUT", "PATHS", "ASTAR", "METRICS", "CLAIMS"),
}


def current() -> dict[str, int]:
    """Every stage's version, by name."""
    return {name: globals()[name] for name in ("TRAIN", "ROLLOUT", "PATHS", "ASTAR",
                                               "NOISE_OPTIMUM", "METRICS", "CLAIMS", "PLOTS",
                                               "RESULTS_DOC")}


def table_versions(table: str) -> dict[str, int]:
    """The current versions of the stages that make ``table`` (a file name of
    results/tables/)."""
    names = TABLE_VERSIONS.get(table, ())
    return {name: current()[name] for name in names}
