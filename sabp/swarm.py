"""A batch of particles stepping through decisions: the simulation stage's (sabp.rollout) and
the noise optimum's controllers' (training steps its episodes in sabp.training; the Gymnasium
environments are sabp.envs).

``Swarm`` keeps only the particles still running in compact arrays, so that the cost of a
decision step is proportional to the particles left; finished particles are recorded once
(outcome, time, final position) in full-size result arrays indexed by trajectory.
"""

from __future__ import annotations

import numpy as np

from sabp.physics import RUNNING, TIME_LIMIT, Integrator


class Swarm:
    """n trajectories from S, advanced one decision step at a time."""

    def __init__(self, integrator: Integrator, n: int):
        physics = integrator.params
        self.physics = physics
        self.integrator = integrator
        self.n = n
        self.step_index = 0
        # running particles (compact)
        self.ids = np.arange(n)
        self.x = np.full(n, physics.start[0])
        self.y = np.full(n, physics.start[1])
        self.psi = np.zeros(n)
        # results per trajectory
        self.outcome = np.full(n, RUNNING, dtype=np.int8)
        self.end_time = np.full(n, np.nan)
        self.end_x = np.full(n, np.nan)
        self.end_y = np.full(n, np.nan)
        self.touched_target = np.zeros(n, dtype=bool)
        # per-step scratch (views of the first n_running entries are handed to the kernel)
        self._event = np.zeros(n, dtype=np.int8)
        self._event_time = np.zeros(n)
        self._event_y = np.zeros(n)
        self._touched = np.zeros(n, dtype=bool)
        self._active = np.ones(n, dtype=bool)

    @property
    def t(self) -> float:
        return self.step_index * self.physics.decision_dt

    @property
    def n_running(self) -> int:
        return self.ids.shape[0]

    @property
    def done(self) -> bool:
        return self.n_running == 0

    def step(self, theta_pref: np.ndarray, rng: np.random.Generator | None):
        """Advance the running particles with headings ``theta_pref`` (one per running one).

        Returns (ids, event, x, y) of the particles that were running at the start of the step:
        event is RUNNING, WALL, TARGET, OUTSIDE_BOX or TIME_LIMIT (the clock ran out at the end
        of this step); x, y are their positions after the step (the event point if any).
        """
        m = self.n_running
        integ = self.integrator
        normals = integ.draw_normals(rng, m)  # no draws at all when noise-free
        event = self._event[:m]
        event[:] = RUNNING
        event_time = self._event_time[:m]
        event_y = self._event_y[:m]
        touched = self._touched[:m]
        touched[:] = False
        integ.advance(self.x, self.y, self.psi, theta_pref, self._active[:m], self.t, normals,
                      event, event_time, event_y, touched)
        self.step_index += 1
        ids = self.ids
        x_after, y_after = self.x, self.y
        if touched.any():
            self.touched_target[ids[touched]] = True
        if self.step_index >= self.physics.max_decisions:
            running = event == RUNNING
            event[running] = TIME_LIMIT
            event_time[running] = self.t
        if event.any():
            stopped = event != RUNNING
            sid = ids[stopped]
            self.outcome[sid] = event[stopped]
            self.end_time[sid] = event_time[stopped]
            self.end_x[sid] = x_after[stopped]
            self.end_y[sid] = y_after[stopped]
            keep = ~stopped
            self.ids = ids[keep]
            self.x = x_after[keep]  # new arrays: the returned x_after, y_after stay intact
            self.y = y_after[keep]
            self.psi = self.psi[keep]
        return ids, event.copy(), x_after, y_after

