"""Restarts (``training.restarts``; docs/physics.md, "Restarts"): noise-free trainings per
learner setting and seed, with K pilots of ``--pilot-episodes`` episodes, against A*.

Settings (``--setting``, repeatable), each the default config's learner (config/config.yaml)
as the workflow would run it, its parameter axes keys of the seeds as in the workflow:

- ``default-w0``, ``default-wpi``: the default learner at w = 0 and w = pi;
  ``default-wpi-paper``, ``default-wpi-rescaled``: its runs in the readings study's cells
  {noise_reading: paper} and {noise_reading: rescaled} at w = pi;
- ``X-wpi``, ``PX-wpi``: the readings study's cells X and PX (config/readings.yaml: state_input
  xy_phase, entropy_weight 1e-2 over the first 20,000 of 60,000 episodes, pilots of the whole
  run; ``--pilot-episodes`` changes the training, not the seeds' keys; PX adds
  noise_reading paper, which noise-free training does not see, but which is an axis, hence a
  key of the seeds: PX's runs are ten more seeds of X's learner) at w = pi.

Per run: the greedy T_DRL (``greedy_target_time``, the workflow's ``T_target``) against A*'s
time on the workflow's graph (``astar_search``), the ratio, its bar and the decisions beyond
A*'s (``sabp.study_tables.optimality_table``), every pilot's greedy return, the chosen pilot, and
the training's CPU seconds (this process's, ``time.process_time``); ``--restarts 1`` is the
plain training. Pilot k of a run is the same at every K > k (``sabp.training.restart_seeds``)
and pilot 0 is the plain run. One training at a time, in this process; each run trains in
``--workdir`` (a rerun resumes it from its checkpoints) and its row is appended to ``--out``
(a rerun skips the rows there). The table printed at the end is that of ``--out``.

    python benchmarks/restarts.py --setting default-w0 --seeds 0-9 --restarts 3 \\
        --pilot-episodes 5000 --workdir /tmp/restarts --out restarts.csv
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from sabp.astar import AStarResolution, astar_search
from sabp.learners import split_training
from sabp.params import PhysicsParams, TrainingParams
from sabp.policy import NumpyPolicy
from sabp.study_tables import optimality_table
from sabp.training import greedy_target_time, train
from sabp.workflow_grid import RunKey, study_axes

ROOT = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
# the readings study's cell X (config/readings.yaml, config/studies.yaml), its pilots whole
# runs: the same keys, so the same seeds, and pilot k is the cell's run's pilot k
XY_PHASE = {"state_input": "xy_phase", "entropy_weight": 1.0e-2, "episodes": 60000,
            "entropy_anneal_episodes": 20000, "pilot_episodes": 60000}
SETTINGS = {  # name: (omega in units of pi, the cell's axes)
    "default-w0": (0.0, {}),
    "default-wpi": (1.0, {}),
    # the readings study's cells of the default learner: noise-free training does not see the
    # reading, but it is an axis, hence a key of the seeds (more seeds of the same learner)
    "default-wpi-paper": (1.0, {"noise_reading": "paper"}),
    "default-wpi-rescaled": (1.0, {"noise_reading": "rescaled"}),
    "X-wpi": (1.0, XY_PHASE),
    "PX-wpi": (1.0, {**XY_PHASE, "noise_reading": "paper"}),
}


def run_key(setting: str, seed: int) -> RunKey:
    omega, cell = SETTINGS[setting]
    spec = {"omega": [omega], "pe_train": ["inf"], "pe_sim": ["inf"], "a_p": [1.0],
            "seeds": [seed], **({"cells": [cell]} if cell else {})}
    return RunKey(omega, math.inf, seed, axes=study_axes("sorting", spec)[0])


def astar_time(physics: PhysicsParams, omega_rad: float, cache: Path) -> float:
    """A*'s time to the target disc (the workflow's astar settings), cached in ``cache``."""
    known = json.loads(cache.read_text()) if cache.exists() else {}
    key = json.dumps([physics.to_dict(), omega_rad], sort_keys=True)
    if key not in known:
        astar = CONFIG["astar"]
        known[key] = astar_search(physics, omega_rad, a_p=float(CONFIG["training"]["a_p"]),
                                  resolution=AStarResolution.from_dict(astar["resolution"]),
                                  goal=astar["goal"]).time
        cache.write_text(json.dumps(known))
    return float(known[key])


def measure(setting: str, seed: int, restarts: int, pilot_episodes: int | None,
            evaluations: int, workdir: Path) -> dict[str, Any]:
    """Train one run (or resume it) and its row of the table."""
    key = run_key(setting, seed)
    physics = PhysicsParams.from_dict(key.physics(CONFIG.get("physics") or {}))
    base = key.training(split_training(CONFIG.get("training"))[1])
    # restarts 1: the plain run's settings, its fingerprint and outputs (whatever the
    # config's restarts)
    restart = ({"restarts": restarts, "pilot_episodes": pilot_episodes,
                "pilot_evaluations": evaluations} if restarts > 1 else
               {"restarts": 1, "pilot_episodes": None,
                "pilot_evaluations": TrainingParams().pilot_evaluations})
    training = TrainingParams.from_dict({**base, **restart})
    outdir = workdir / setting / f"K{restarts}-P{pilot_episodes}" / key.path
    start = time.process_time()
    result = train(physics, training, key.omega_rad, key.pe_train, seed, outdir,
                   axes=dict(key.axes))
    cpu = time.process_time() - start
    policy = NumpyPolicy.load(result.policy_npz)
    t_drl = greedy_target_time(policy, physics, key.omega_rad, training.a_p)
    t_astar = astar_time(physics, key.omega_rad, workdir / "astar.json")
    opt = optimality_table([{"omega": key.omega, "pe_train": key.pe_train, "seed": seed,
                             "T_target": t_drl, "T_w": math.nan, "Y_w": math.nan,
                             "reached_wall": False, "reached_target": math.isfinite(t_drl),
                             "T_astar": t_astar, "Delta_t": physics.decision_dt}],
                           "target").iloc[0]
    pilots = result.pilots or []
    return {"setting": setting, "seed": seed, "restarts": restarts,
            "pilot_episodes": training.pilot_until if restarts > 1 else None,
            "T_DRL": t_drl, "T_astar": t_astar, "ratio": opt["ratio"], "bar": opt["bar"],
            "within_bar": bool(opt["converged"]), "extra_decisions": opt["extra_decisions"],
            "pilot_returns": " ".join(f"{p['return']:.2f}" for p in pilots),
            "chosen": next((p["pilot"] for p in pilots if p["chosen"]), 0),
            "episodes_trained": result.episodes_run, "cpu_s": round(cpu, 1)}


def seeds_arg(text: str) -> list[int]:
    """'0-9' or '0,3,4' -> seeds."""
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--setting", action="append", choices=sorted(SETTINGS), required=True)
    ap.add_argument("--seeds", type=seeds_arg, default=seeds_arg("0-9"))
    ap.add_argument("--restarts", type=int, default=2)
    ap.add_argument("--pilot-episodes", type=int, default=None)
    ap.add_argument("--evaluations", type=int, default=1,
                    help="pilot_evaluations (noise-free: 1 is enough)")
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/sabp-restarts"))
    ap.add_argument("--out", type=Path, default=Path("restarts.csv"))
    args = ap.parse_args()
    args.workdir.mkdir(parents=True, exist_ok=True)
    done = pd.read_csv(args.out) if args.out.exists() else pd.DataFrame()
    for setting in args.setting:
        for seed in args.seeds:
            p_key = args.pilot_episodes if args.restarts > 1 else None
            if len(done) and ((done["setting"] == setting) & (done["seed"] == seed)
                              & (done["restarts"] == args.restarts)
                              & (done["pilot_episodes"].fillna(-1)
                                 == (-1 if p_key is None else p_key))).any():
                continue
            row = measure(setting, seed, args.restarts, args.pilot_episodes,
                          args.evaluations, args.workdir)
            print(row, flush=True)
            done = pd.concat([done, pd.DataFrame([row])], ignore_index=True)
            done.to_csv(args.out, index=False)
    with pd.option_context("display.width", 220, "display.max_columns", 30):
        print(done.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
    # the CPU cost against one plain training of the same setting (restarts 1, where run)
    cost = done.groupby(["setting", "restarts", "pilot_episodes"], dropna=False).agg(
        runs=("seed", "size"), within_bar=("within_bar", "sum"),
        at_astar_decisions=("extra_decisions", lambda e: int((e == 0).sum())),
        cpu_s_mean=("cpu_s", "mean")).reset_index()
    plain = cost[cost["restarts"] == 1].set_index("setting")["cpu_s_mean"]
    cost["cpu_vs_plain"] = cost["cpu_s_mean"] / cost["setting"].map(plain)
    print(cost.to_string(index=False, float_format=lambda v: f"{v:.2f}"))


if __name__ == "__main__":
    main()
