"""The training MDP, defined once (docs/physics.md, decisions 6-7).

An episode starts at S = (-25, 0) at t = 0 with psi = 0 and ends in the target disc (radius
a_p / 2 about G), on leaving the box, or after ``max_decisions`` decisions (T_max); the wall
does not end it. Each decision holds one of the 64 headings for Delta t; its reward is
-Delta t, plus REWARD_TARGET in the target disc, minus PENALTY_PER_DISTANCE times the distance
R_g to G on leaving the box or at T_max.

Its clients: the A2C's compiled episode (``sabp.training``), the Gymnasium environments
(``sabp.envs``, and the stable-baselines3 learners through them) and the stochastic DP that
solves it (``sabp.noise_optimum``).
"""

from __future__ import annotations

import math

import numba as nb

from sabp.params import PhysicsParams
from sabp.physics import OUTSIDE_BOX, RUNNING, TARGET, TIME_LIMIT, Integrator

REWARD_TARGET = 100.0  # +100 for reaching the target domain
PENALTY_PER_DISTANCE = 100.0  # -100 R_g for leaving the box or running out of time


def training_integrator(physics: PhysicsParams, omega: float, pe: float,
                        a_p: float) -> Integrator:
    """The environment of training: episodes end in the target disc, not at the wall."""
    return Integrator(physics, omega, a_p, pe, stop_at_wall=False, stop_at_target=True)


@nb.njit(inline="always")
def step_outcome(event, event_time, steps_done, x, y, decision_dt, max_decisions, goal_x, goal_y,
                 reward_target, penalty):
    """(event, end time, reward) of one particle's decision step, (x, y) its position after it.

    The clock turns a running particle into TIME_LIMIT after ``max_decisions`` steps; the
    reward is -Delta t, plus ``reward_target`` in the target disc, minus ``penalty`` R_g on
    leaving the box or at the time limit (docs/physics.md, decision 7). Inlined into the training
    episode (``sabp.training``) and the Gymnasium environment (``sabp.envs.core``), which
    compile it with the same fastmath flags (``NETWORK_FLAGS``) and so give the same bits.
    """
    ev = event
    t_end = event_time
    if ev == RUNNING and steps_done >= max_decisions:
        ev = TIME_LIMIT
        t_end = steps_done * decision_dt
    r = -decision_dt
    if ev == TARGET:
        r += reward_target
    elif ev == OUTSIDE_BOX or ev == TIME_LIMIT:
        r -= penalty * math.hypot(x - goal_x, y - goal_y)
    return ev, t_end, r
