"""Is a success rate of 0.95 reachable under the training noise? (noisy training)

A controller that knows nothing of the barrier, steered in the training MDP itself: at every
decision it takes the one of the 64 headings closest to the direction of the goal G
(closed loop, so heading noise is corrected at each decision). Its success rate under the
Pe_train noise is a lower bound for what a learner can reach; beside it, the greedy policy
of a noise-free training (--policy) under the same noise.

    python benchmarks/noisy_reachability.py \
        [--policy results/train/omega=1/pe_train=inf/seed=0/policy.npz]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from sabp.mdp import training_integrator
from sabp.params import PhysicsParams
from sabp.physics import TARGET
from sabp.policy import NumpyPolicy, state_features
from sabp.swarm import Swarm


def pursuit_headings(swarm: Swarm, physics: PhysicsParams, angles: np.ndarray) -> np.ndarray:
    """The action angle closest to the direction from each running particle to G."""
    to_goal = np.arctan2(physics.goal[1] - swarm.y, physics.goal[0] - swarm.x)
    gap = np.angle(np.exp(1j * (to_goal[:, None] - angles[None, :])))
    return angles[np.argmin(np.abs(gap), axis=1)]


def success(
    physics: PhysicsParams, omega: float, pe: float, n: int, seed: int, policy: NumpyPolicy | None
) -> tuple[float, float]:
    swarm = Swarm(training_integrator(physics, omega, pe, 1.0), n)
    rng = np.random.default_rng(seed)
    angles = physics.action_angles()
    while not swarm.done:
        if policy is None:
            headings = pursuit_headings(swarm, physics, angles)
        else:
            feats = state_features(
                swarm.x, swarm.y, swarm.t, physics, policy.state_input, omega, policy.w[0].dtype
            )
            headings = policy.angles[policy.act(feats, None)]
        swarm.step(headings, rng)
    hit = swarm.outcome == TARGET
    return float(hit.mean()), float(swarm.end_time[hit].mean()) if hit.any() else math.nan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--omega", type=float, default=1.0, help="in units of pi")
    ap.add_argument("--pe", type=float, nargs="+", default=[1e4, 1e3, 1e2])
    ap.add_argument("--trajectories", type=int, default=2000)
    ap.add_argument("--policy", help="policy.npz of a noise-free training (greedy under noise)")
    args = ap.parse_args()
    physics = PhysicsParams()
    omega = args.omega * math.pi
    policy = NumpyPolicy.load(args.policy) if args.policy else None
    print(f"omega = {args.omega} pi, {args.trajectories} trajectories per Pe_train")
    print("Pe_train  pursuit: success  mean T   " + ("| policy: success  mean T" if policy else ""))
    for pe in args.pe:
        s, t = success(physics, omega, pe, args.trajectories, 0, None)
        line = f"{pe:8g}  {s:16.3f}  {t:7.3f}  "
        if policy is not None:
            ps, pt = success(physics, omega, pe, args.trajectories, 0, policy)
            line += f"| {ps:15.3f}  {pt:7.3f}"
        print(line, flush=True)


if __name__ == "__main__":
    main()
