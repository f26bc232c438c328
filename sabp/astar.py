"""Shortest-time paths of the noise-free particle: A* on a time-expanded graph.

Nodes are (grid cell, time layer) pairs; layer k is the time t_k = k * m * Delta t (m =
``steps_per_edge``, 1 by default: one node per decision). An edge is one of the headings
held for m decision steps, integrated with ``sabp.physics.Integrator`` (the training
integrator, substeps included). Every edge costs the same time, so the search runs as a
breadth-first sweep over layers (all nodes of a layer share t0, so the whole layer times all
headings is one vectorised ``advance`` call); the admissible heuristic
h = (distance to the goal) / v_max, v_max = v0 + largest barrier drift, prunes every node
with f = t + h above a bound B. A sweep that reaches the goal with a time <= B has found
the optimum of the graph; otherwise B is raised and the sweep repeated (breadth-first
heuristic search, Zhou & Hansen 2006). Each node keeps the exact continuous state of its
representative (no snapping of the state), so every path returned is a feasible trajectory
of the simulator. Design, guarantees and the convergence study: docs/astar.md.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time as _time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numba as nb
import numpy as np
import pandas as pd

from sabp.checks import check_choice
from sabp.params import PhysicsParams, omega_key
from sabp.physics import RUNNING, TARGET, WALL, Integrator

GOALS = ("target", "wall")


@dataclass(frozen=True)
class AStarResolution:
    """Resolution of the time-expanded graph.

    spacing: grid cell side (length units); one representative per (cell, layer).
    n_headings: headings on the action set (None: the policy's ``physics.n_actions``).
    steps_per_edge: decision steps an edge holds its heading (layer spacing m * Delta t).
    """

    spacing: float = 0.25
    n_headings: int | None = None
    steps_per_edge: int = 1

    def __post_init__(self) -> None:
        if not self.spacing > 0:
            raise ValueError(f"spacing must be > 0, got {self.spacing!r}")
        if self.n_headings is not None:
            if int(self.n_headings) != self.n_headings or self.n_headings < 2:
                raise ValueError(f"n_headings must be an integer >= 2, got {self.n_headings!r}")
            object.__setattr__(self, "n_headings", int(self.n_headings))
        if int(self.steps_per_edge) != self.steps_per_edge or self.steps_per_edge < 1:
            raise ValueError(
                f"steps_per_edge must be a positive integer, got {self.steps_per_edge!r}"
            )
        object.__setattr__(self, "spacing", float(self.spacing))
        object.__setattr__(self, "steps_per_edge", int(self.steps_per_edge))

    def headings(self, physics: PhysicsParams) -> np.ndarray:
        """Steering angles of the graph's edges (the physics action set at n_headings)."""
        if self.n_headings is None:
            return physics.action_angles()
        return dataclasses.replace(physics, n_actions=self.n_headings).action_angles()

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any] | None) -> AStarResolution:
        return cls(**dict(d or {}))


@dataclass
class AStarResult:
    """Outcome of a search. ``time`` is inf (and ``path`` empty) when the goal is unreachable
    before physics.t_max."""

    time: float
    path: pd.DataFrame  # t, x, y, heading (heading taken from that row on; NaN at the end)
    omega: float
    a_p: float
    goal: str
    resolution: AStarResolution
    bound: float  # the bound B of the sweep that certified the result
    sweeps: int  # sweeps run (bound raised sweeps - 1 times)
    expanded: int  # nodes expanded over all sweeps
    expanded_last: int  # nodes expanded by the certifying sweep
    max_layer_nodes: int
    wall_seconds: float
    v_max: float
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def headings(self) -> np.ndarray:
        """The heading sequence (radians), one per edge."""
        return self.path["heading"].to_numpy()[:-1]

    def metadata(self) -> dict[str, Any]:
        return {
            "T_astar": self.time,
            "omega": self.omega,
            "omega_over_pi": omega_key(self.omega),
            "a_p": self.a_p,
            "goal": self.goal,
            "resolution": self.resolution.to_dict(),
            "bound": self.bound,
            "sweeps": self.sweeps,
            "expanded": self.expanded,
            "expanded_last": self.expanded_last,
            "max_layer_nodes": self.max_layer_nodes,
            "wall_seconds": self.wall_seconds,
            "v_max": self.v_max,
            **self.info,
        }


def max_drift(physics: PhysicsParams, a_p: float = 1.0) -> float:
    """Largest barrier drift speed on a particle of radius a_p (inside the cutoff): the
    barrier's own bound (``sabp.barrier.Barrier.max_drift``, lambda v0 at a_p = 1)."""
    return physics.barrier.max_drift(physics.drift_coefficient, a_p)


def max_speed(physics: PhysicsParams, a_p: float = 1.0) -> float:
    """v_max = v0 + largest drift: no substep moves a particle faster (|v0 e + drift|)."""
    return physics.v0 + max_drift(physics, a_p)


def goal_distance(physics: PhysicsParams, a_p: float, goal: str, x, y) -> np.ndarray:
    """Distance from (x, y) to the goal set (target disc or the half plane x >= wall_x)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if goal == "wall":
        return np.maximum(physics.wall_x - x, 0.0)
    gx, gy = physics.goal
    return np.maximum(np.hypot(x - gx, y - gy) - physics.target_radius(a_p), 0.0)


# --------------------------------------------------------------------------------------
# numba kernels: representative per cell
@nb.njit(cache=True, nogil=True)
def _select_representatives(cell, dist, x, y, keep, best):
    """Indices i (ascending) that are the representative of their cell.

    The representative of a cell is the kept candidate with the smallest (dist, x, y)
    (lexicographic; equal triples: the lowest index). ``best`` is a scratch array over all
    cells filled with -1; it is left filled with -1.
    """
    n = cell.shape[0]
    for i in range(n):
        if not keep[i]:
            continue
        c = cell[i]
        j = best[c]
        if j < 0:
            best[c] = i
            continue
        if dist[i] < dist[j] or (
            dist[i] == dist[j] and (x[i] < x[j] or (x[i] == x[j] and y[i] < y[j]))
        ):
            best[c] = i
    count = 0
    for i in range(n):
        if keep[i] and best[cell[i]] == i:
            count += 1
    out = np.empty(count, np.int64)
    count = 0
    for i in range(n):
        if keep[i] and best[cell[i]] == i:
            out[count] = i
            count += 1
    for k in range(count):
        best[cell[out[k]]] = -1
    return out


class _Graph:
    """The time-expanded graph: integrator, grid, headings, heuristic."""

    def __init__(
        self,
        physics: PhysicsParams,
        omega: float,
        a_p: float,
        resolution: AStarResolution,
        goal: str,
        stop_at_wall: bool | None,
        n_threads: int | None,
    ):
        check_choice("goal", goal, GOALS)
        if goal == "wall":
            stop_at_wall, stop_at_target = True, False
        else:
            stop_at_wall, stop_at_target = bool(stop_at_wall), True
        self.physics = physics
        self.omega = float(omega)
        self.a_p = float(a_p)
        self.goal = goal
        self.goal_event = WALL if goal == "wall" else TARGET
        self.resolution = resolution
        self.integrator = Integrator(
            physics, omega, a_p, math.inf, stop_at_wall=stop_at_wall, stop_at_target=stop_at_target
        )
        self.stop_at_wall = stop_at_wall
        self.angles = np.asarray(resolution.headings(physics), dtype=float)
        self.n_act = self.angles.shape[0]
        self.m = resolution.steps_per_edge
        self.edge_dt = self.m * physics.decision_dt
        self.n_layers = int(math.ceil(physics.t_max / self.edge_dt - 1e-9))
        self.v_max = max_speed(physics, a_p)
        # 1 - 1e-9: keeps the bound a bound under floating-point rounding of the dynamics.
        self.inv_v = (1.0 - 1e-9) / self.v_max
        L = physics.box_half_width
        h = resolution.spacing
        self.origin = -L
        self.nx = int(math.floor(2.0 * L / h)) + 1
        self.n_cells = self.nx * self.nx
        self._best = np.full(self.n_cells, -1, dtype=np.int64)
        if n_threads == 0:
            n_threads = os.cpu_count() or 1
        self.n_threads = max(1, int(n_threads or 1))
        self._pool = ThreadPoolExecutor(self.n_threads) if self.n_threads > 1 else None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def layer_time(self, k: int) -> float:
        return k * self.edge_dt

    def heuristic(self, x, y) -> np.ndarray:
        return goal_distance(self.physics, self.a_p, self.goal, x, y) * self.inv_v

    def cells(self, x, y) -> np.ndarray:
        h = self.resolution.spacing
        ix = np.clip(np.floor((x - self.origin) / h).astype(np.int64), 0, self.nx - 1)
        iy = np.clip(np.floor((y - self.origin) / h).astype(np.int64), 0, self.nx - 1)
        return ix * self.nx + iy

    def expand(self, x, y, k: int):
        """All headings from nodes (x, y) of layer k: (x, y, event, event_time) per child,
        child i = node i // n_act, heading i % n_act."""
        n = x.shape[0] * self.n_act
        px = np.repeat(x, self.n_act)
        py = np.repeat(y, self.n_act)
        th = np.tile(self.angles, x.shape[0])
        psi = np.zeros(n)
        event = np.zeros(n, dtype=np.int8)
        event_time = np.full(n, np.nan)
        event_y = np.full(n, np.nan)
        touched = np.zeros(n, dtype=bool)
        dt = self.physics.decision_dt
        for s in range(self.m):
            active = event == RUNNING
            t0 = (k * self.m + s) * dt
            self._advance(px, py, psi, th, active, t0, event, event_time, event_y, touched)
        return px, py, event, event_time

    def _advance(self, px, py, psi, th, active, t0, event, event_time, event_y, touched):
        integ = self.integrator
        normals = integ.draw_normals(None, 0)
        n = px.shape[0]
        if self._pool is None or n < 4096:
            integ.advance(px, py, psi, th, active, t0, normals, event, event_time, event_y, touched)
            return
        bounds = np.linspace(0, n, self.n_threads + 1).astype(np.int64)
        futures = []
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            sl = slice(int(a), int(b))
            futures.append(
                self._pool.submit(
                    integ.advance,
                    px[sl],
                    py[sl],
                    psi[sl],
                    th[sl],
                    active[sl],
                    t0,
                    normals,
                    event[sl],
                    event_time[sl],
                    event_y[sl],
                    touched[sl],
                )
            )
        for fut in futures:
            fut.result()


def _sweep(graph: _Graph, bound: float):
    """One breadth-first sweep keeping the nodes with f = t + h <= bound.

    Returns (arrival or None, layers, expanded, max_layer_nodes); arrival is
    (time, layer k of the parent, child index, x, y); layers[k] = (x, y, parent, heading).
    """
    x0, y0 = graph.physics.start
    xs = np.array([x0], dtype=float)
    ys = np.array([y0], dtype=float)
    layers = [(xs, ys, np.array([-1], np.int64), np.array([-1], np.int64))]
    expanded = 0
    max_nodes = 1
    if graph.layer_time(0) + graph.heuristic(xs, ys)[0] > bound:
        return None, layers, expanded, max_nodes
    for k in range(graph.n_layers):
        xs, ys = layers[k][0], layers[k][1]
        if xs.shape[0] == 0:
            break
        expanded += xs.shape[0]
        px, py, event, event_time = graph.expand(xs, ys, k)
        hit = np.flatnonzero(event == graph.goal_event)
        if hit.size:
            i = int(hit[np.argmin(event_time[hit])])  # first minimum: lowest index on ties
            return (
                (float(event_time[i]), k, i, float(px[i]), float(py[i])),
                layers,
                expanded,
                max_nodes,
            )
        if k + 1 >= graph.n_layers:
            break
        t1 = graph.layer_time(k + 1)
        dist = goal_distance(graph.physics, graph.a_p, graph.goal, px, py)
        keep = (event == RUNNING) & (t1 + dist * graph.inv_v <= bound)
        reps = _select_representatives(graph.cells(px, py), dist, px, py, keep, graph._best)
        layers.append((px[reps], py[reps], reps // graph.n_act, reps % graph.n_act))
        max_nodes = max(max_nodes, reps.shape[0])
    return None, layers, expanded, max_nodes


def _path_frame(graph: _Graph, arrival, layers) -> pd.DataFrame:
    t_arr, k_last, i_child, xe, ye = arrival
    node = i_child // graph.n_act
    heads = [i_child % graph.n_act]
    rows = []
    for k in range(k_last, -1, -1):
        lx, ly, parent, head = layers[k]
        rows.append((graph.layer_time(k), lx[node], ly[node]))
        if k > 0:
            heads.append(int(head[node]))
            node = int(parent[node])
    rows.reverse()
    heads.reverse()
    t = [r[0] for r in rows] + [t_arr]
    x = [r[1] for r in rows] + [xe]
    y = [r[2] for r in rows] + [ye]
    heading = list(graph.angles[np.asarray(heads, dtype=np.int64)]) + [np.nan]
    return pd.DataFrame(
        {
            "t": np.asarray(t, float),
            "x": np.asarray(x, float),
            "y": np.asarray(y, float),
            "heading": np.asarray(heading, float),
        }
    )


def greedy_time(
    physics: PhysicsParams,
    omega: float,
    a_p: float = 1.0,
    resolution: AStarResolution | None = None,
    goal: str = "target",
    stop_at_wall: bool = False,
) -> float:
    """Arrival time of the go-straight-for-the-goal strategy (heading nearest the direction to
    G at every edge); inf if it never arrives. A cheap first guess of the bound."""
    resolution = resolution or AStarResolution()
    graph = _Graph(physics, omega, a_p, resolution, goal, stop_at_wall, n_threads=1)
    x = np.array([physics.start[0]])
    y = np.array([physics.start[1]])
    gx, gy = physics.goal
    angles = graph.angles
    for k in range(graph.n_layers):
        want = math.atan2(gy - y[0], (gx if goal == "target" else physics.wall_x + 1.0) - x[0])
        diff = np.angle(np.exp(1j * (angles - want)))
        a = int(np.argmin(np.abs(diff)))
        th = np.array([angles[a]])
        psi = np.zeros(1)
        event = np.zeros(1, np.int8)
        et = np.full(1, np.nan)
        ey = np.full(1, np.nan)
        touched = np.zeros(1, bool)
        for s in range(graph.m):
            if event[0] != RUNNING:
                break
            graph.integrator.advance(
                x,
                y,
                psi,
                th,
                event == RUNNING,
                (k * graph.m + s) * physics.decision_dt,
                graph.integrator.draw_normals(None, 1),
                event,
                et,
                ey,
                touched,
            )
        if event[0] == graph.goal_event:
            return float(et[0])
        if event[0] != RUNNING:
            return math.inf
    return math.inf


def _initial_bound(graph: _Graph, growth: float, n_threads: int | None) -> float:
    """First bound: the greedy strategy's time; if it never arrives, the optimum of a coarse
    graph (4 x spacing, <= 16 headings) found with the growing-bound schedule alone."""
    p, res = graph.physics, graph.resolution
    bound = greedy_time(p, graph.omega, graph.a_p, res, graph.goal, graph.stop_at_wall)
    if math.isfinite(bound):
        return bound
    first = float(graph.heuristic(*p.start)) * growth
    coarse = AStarResolution(
        spacing=4.0 * res.spacing,
        n_headings=min(16, graph.n_act),
        steps_per_edge=res.steps_per_edge,
    )
    if p.action_set != "full_circle":
        coarse = dataclasses.replace(coarse, n_headings=res.n_headings)
    found = astar_search(
        p,
        graph.omega,
        graph.a_p,
        coarse,
        graph.goal,
        graph.stop_at_wall,
        bound=first,
        growth=1.25,
        n_threads=n_threads,
    )
    return found.time if math.isfinite(found.time) else first


def astar_search(
    physics: PhysicsParams,
    omega: float,
    a_p: float = 1.0,
    resolution: AStarResolution | None = None,
    goal: str = "target",
    stop_at_wall: bool = False,
    bound: float | None = None,
    use_heuristic: bool = True,
    growth: float = 1.1,
    n_threads: int = 1,
) -> AStarResult:
    """Shortest time from S to the goal on the time-expanded graph (noise-free particle).

    goal: "target" (the disc of radius a_p/2 at G; the training MDP) or "wall" (x = wall_x;
    the simulation stage). stop_at_wall (target goal only): the wall ends a trajectory
    without success, as in a simulation-stage run; default False (training: only the box).
    bound: first bound B on f = t + h (default: the greedy strategy's time; if that never
    arrives, the optimum of a coarser graph). Any value gives the graph's optimum: a sweep
    that fails is repeated with a larger B (found arrival time, or B * growth).
    use_heuristic=False gives plain breadth-first search (Dijkstra with unit edge costs).
    n_threads: threads integrating a layer (numba releases the GIL); 1 by default, as every
    workflow job is single-threaded; 0 = all cores.
    """
    t_start = _time.perf_counter()
    resolution = resolution or AStarResolution()
    graph = _Graph(physics, omega, a_p, resolution, goal, stop_at_wall, n_threads)
    try:
        if not use_heuristic:
            bound = math.inf
        elif bound is None:
            bound = _initial_bound(graph, growth, n_threads)
        bound = min(float(bound), physics.t_max) if use_heuristic else math.inf
        sweeps = 0
        expanded_total = 0
        while True:
            sweeps += 1
            arrival, layers, expanded, max_nodes = _sweep(graph, bound)
            expanded_total += expanded
            if arrival is not None and arrival[0] <= bound:
                break  # certified: every path arriving by `bound` was in the sweep
            if arrival is not None:
                bound = arrival[0]  # a real path of the graph: the next sweep certifies it
            elif bound >= physics.t_max:
                break  # nothing reaches the goal before t_max
            else:
                bound = min(bound * growth, physics.t_max)
        if arrival is None:
            t_opt = math.inf
            path = pd.DataFrame({c: np.zeros(0) for c in ("t", "x", "y", "heading")})
        else:
            t_opt = arrival[0]
            path = _path_frame(graph, arrival, layers)
    finally:
        graph.close()
    return AStarResult(
        time=t_opt,
        path=path,
        omega=float(omega),
        a_p=float(a_p),
        goal=goal,
        resolution=resolution,
        bound=float(bound),
        sweeps=sweeps,
        expanded=expanded_total,
        expanded_last=expanded,
        max_layer_nodes=max_nodes,
        wall_seconds=_time.perf_counter() - t_start,
        v_max=graph.v_max,
        info={"stop_at_wall": graph.stop_at_wall, "use_heuristic": bool(use_heuristic)},
    )


def run_astar(
    physics: PhysicsParams,
    omega: float,
    resolution: AStarResolution,
    out_path,
    a_p: float = 1.0,
    goal: str = "target",
    stop_at_wall: bool = False,
    provenance: dict[str, Any] | None = None,
    n_threads: int = 1,
) -> AStarResult:
    """Search and write ``out_path`` (path.parquet: t, x, y, heading) with T_astar, omega and
    the resolution in its metadata."""
    from sabp.io import write_parquet

    result = astar_search(
        physics,
        omega,
        a_p=a_p,
        resolution=resolution,
        goal=goal,
        stop_at_wall=stop_at_wall,
        n_threads=n_threads,
    )
    meta = {**result.metadata(), "physics": physics.to_dict(), **(provenance or {})}
    write_parquet(result.path, out_path, meta)
    return result
