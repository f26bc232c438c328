"""Test oracles of sabp.astar (docs/astar.md): plain Dijkstra on A*'s graph, and a heading
sequence re-integrated by the simulator. Only tests call them, so they live here."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from sabp.astar import AStarResolution, _Graph, goal_distance
from sabp.params import PhysicsParams
from sabp.physics import OUTSIDE_BOX, RUNNING, Integrator


def dijkstra_search(
    physics: PhysicsParams,
    omega: float,
    a_p: float = 1.0,
    resolution: AStarResolution | None = None,
    goal: str = "target",
    stop_at_wall: bool = False,
) -> tuple[float, pd.DataFrame, int]:
    """Reference: plain Dijkstra (binary heap, one node at a time, no heuristic) on the same
    graph. Slow; for tests on small cases. Returns (time, path, nodes expanded)."""
    import heapq

    resolution = resolution or AStarResolution()
    graph = _Graph(physics, omega, a_p, resolution, goal, stop_at_wall, n_threads=1)
    # node id -> (layer, x, y, parent id, heading index); cand[(layer, cell)] = node id
    x0, y0 = physics.start
    nodes = [(0, x0, y0, -1, -1)]
    heap = [(0.0, 0, 0)]  # (time, kind 0 = node / 1 = arrival, id)
    arrivals = []
    cand: dict[tuple[int, int], int] = {}
    expanded = 0
    settled = set()
    try:
        while heap:
            t, kind, nid = heapq.heappop(heap)
            if kind == 1:
                t_arr, parent, head, xe, ye = arrivals[nid]
                break
            if nid in settled:
                continue
            settled.add(nid)
            k, x, y, _, _ = nodes[nid]
            if k >= graph.n_layers:
                continue
            expanded += 1
            px, py, event, event_time = graph.expand(np.array([x]), np.array([y]), k)
            for a in range(graph.n_act):
                if event[a] == graph.goal_event:
                    arrivals.append((float(event_time[a]), nid, a, float(px[a]), float(py[a])))
                    heapq.heappush(heap, (float(event_time[a]), 1, len(arrivals) - 1))
                elif event[a] == RUNNING and k + 1 < graph.n_layers:
                    c = int(graph.cells(px[a : a + 1], py[a : a + 1])[0])
                    d = float(goal_distance(physics, a_p, goal, px[a], py[a]))
                    key = (k + 1, c)
                    new = (k + 1, float(px[a]), float(py[a]), nid, a)
                    if key not in cand:
                        nodes.append(new)
                        cand[key] = len(nodes) - 1
                        heapq.heappush(heap, (graph.layer_time(k + 1), 0, len(nodes) - 1))
                    else:
                        old = nodes[cand[key]]
                        d_old = float(goal_distance(physics, a_p, goal, old[1], old[2]))
                        if (d, new[1], new[2]) < (d_old, old[1], old[2]):
                            nodes[cand[key]] = new  # same node (cell, layer), better state
                elif event[a] == OUTSIDE_BOX:
                    continue
        else:
            return math.inf, pd.DataFrame(columns=["t", "x", "y", "heading"]), expanded
    finally:
        graph.close()
    rows = [(t_arr, xe, ye, np.nan)]
    nid_walk, head_walk = parent, head
    while nid_walk >= 0:
        k, x, y, par, h_idx = nodes[nid_walk]
        rows.append((graph.layer_time(k), x, y, float(graph.angles[head_walk])))
        nid_walk, head_walk = par, h_idx
    rows.reverse()
    return t_arr, pd.DataFrame(rows, columns=["t", "x", "y", "heading"]), expanded


def replay_headings(
    physics: PhysicsParams,
    omega: float,
    headings,
    a_p: float = 1.0,
    goal: str = "target",
    stop_at_wall: bool = False,
    steps_per_edge: int = 1,
) -> pd.DataFrame:
    """Re-integrate a heading sequence from S with the simulator (one particle): the rows
    (t, x, y, event) at every edge boundary, the event point last."""
    if goal == "wall":
        stop_at_wall, stop_at_target = True, False
    else:
        stop_at_target = True
    integ = Integrator(
        physics, omega, a_p, math.inf, stop_at_wall=stop_at_wall, stop_at_target=stop_at_target
    )
    x = np.array([physics.start[0]], float)
    y = np.array([physics.start[1]], float)
    psi = np.zeros(1)
    event = np.zeros(1, np.int8)
    et = np.full(1, np.nan)
    ey = np.full(1, np.nan)
    touched = np.zeros(1, bool)
    rows = [(0.0, x[0], y[0], RUNNING)]
    dt = physics.decision_dt
    for k, th in enumerate(np.asarray(headings, float)):
        for s in range(steps_per_edge):
            if event[0] != RUNNING:
                break
            integ.advance(
                x,
                y,
                psi,
                np.array([th]),
                event == RUNNING,
                (k * steps_per_edge + s) * dt,
                integ.draw_normals(None, 1),
                event,
                et,
                ey,
                touched,
            )
        t_row = float(et[0]) if event[0] != RUNNING else (k + 1) * steps_per_edge * dt
        rows.append((t_row, x[0], y[0], int(event[0])))
        if event[0] != RUNNING:
            break
    return pd.DataFrame(rows, columns=["t", "x", "y", "event"])
