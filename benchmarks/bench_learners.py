"""Environment (decision) steps per CPU second: our A2C's training loop against
stable-baselines3's A2C on the vector env (10 sub-environments), measured alternately in one
process, and their ratio (the goal: ours at least 30x).

Both learn from scratch with the same network (2 x 64 tanh, shared trunk, the same initial
weights), the same hyperparameters (the defaults of TrainingParams: learning rate, gamma,
entropy and value weights, reward scale; SB3 with Adam as ours) and the same physics
(w = pi, noise-free), one thread each (numba; torch.set_num_threads(1)). Ours: ``train`` for
``--episodes`` episodes of 10 trajectories, steps counted from its log; SB3: ``learn`` for
``--sb3-steps`` steps (its default n_steps = 5 per sub-environment and update). The first
round of each is a warm-up (numba compilation, torch's first calls) and is not counted; the
ratio is that of the median rates over ``--rounds``. Rates are per CPU second of this process;
compare ratios, not absolutes (a shared machine). Not measured: the wall time to reach
T_DRL / T_A* <= 1.02 (that is the learners study, config/learners.yaml).

    python benchmarks/bench_learners.py [--rounds 3] [--episodes 60] [--sb3-steps 30000]
"""

from __future__ import annotations

import argparse
import math
import statistics
import tempfile
import time

from sabp.io import read_parquet
from sabp.params import PhysicsParams, SB3Params, TrainingParams
from sabp.sb3 import build_model
from sabp.training import train

PHYSICS = PhysicsParams()


def ours(episodes: int) -> float:
    training = TrainingParams(episodes=episodes, checkpoint_every=10**9)
    with tempfile.TemporaryDirectory() as out:
        start = time.process_time()
        result = train(PHYSICS, training, math.pi, math.inf, 0, out)
        cpu = time.process_time() - start
        steps = int(read_parquet(result.train_log)["decision_steps"].sum())
    return steps / cpu


def sb3_a2c(steps: int) -> float:
    model = build_model("sb3_a2c", PHYSICS, TrainingParams(), SB3Params(n_envs=10), math.pi,
                        math.inf, 0)
    start = time.process_time()
    model.learn(steps)
    cpu = time.process_time() - start
    return model.num_timesteps / cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--episodes", type=int, default=60)
    parser.add_argument("--sb3-steps", type=int, default=30000)
    args = parser.parse_args()
    ours(2), sb3_a2c(500)  # warm-up
    rates: dict[str, list[float]] = {"ours": [], "sb3_a2c": []}
    for i in range(args.rounds):
        rates["ours"].append(ours(args.episodes))
        rates["sb3_a2c"].append(sb3_a2c(args.sb3_steps))
        print(f"round {i + 1}: ours {rates['ours'][-1]:.3g}, SB3 A2C {rates['sb3_a2c'][-1]:.3g} "
              "decision steps per CPU s", flush=True)
    med = {k: statistics.median(v) for k, v in rates.items()}
    print(f"median: ours {med['ours']:.3g}, SB3 A2C (10 envs) {med['sb3_a2c']:.3g} decision "
          f"steps per CPU s; ratio {med['ours'] / med['sb3_a2c']:.1f}x (goal >= 30x)")


if __name__ == "__main__":
    main()
