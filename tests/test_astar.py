"""A* on the time-expanded graph (sabp/astar.py, docs/astar.md)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from sabp.astar import AStarResolution, astar_search, max_speed, run_astar
from sabp.io import read_provenance
from sabp.params import PhysicsParams
from sabp.physics import TARGET, WALL
from tests.astar_reference import dijkstra_search, replay_headings

COARSE = AStarResolution(spacing=1.0, n_headings=16)


def small_static(U0: float) -> PhysicsParams:
    """A 12 x 12 box, barrier fixed at the origin (r_orbit = 0) between S and G; S is off
    the axis so that no mirror-image tie between paths exists."""
    return PhysicsParams(
        start=(-5.0, 0.2),
        goal=(5.0, 0.0),
        wall_x=5.0,
        box_half_width=6.0,
        r_orbit=0.0,
        sigma=2.0,
        cutoff_radius=4.0,
        t_max=2.0,
        U0=U0,
    )


@pytest.mark.parametrize("omega", [0.0, math.pi])
def test_free_flight_is_the_straight_line(omega):
    p = PhysicsParams(U0=0.0)
    r = astar_search(p, omega, resolution=COARSE)
    t_free = (50.0 - 0.5) / p.v0  # 1.98
    assert abs(r.time - t_free) <= p.substep_dt + 1e-9
    assert np.abs(r.path["y"].to_numpy()).max() <= COARSE.spacing
    np.testing.assert_array_equal(r.headings, 0.0)
    assert r.path["t"].iloc[-1] == r.time
    assert max_speed(p) == p.v0  # no barrier: the heuristic is exact


# lambda = 0.61 (the greedy bound certifies at once) and 1.52 (greedy is blocked; there
# v_max = 2.5 v0 makes the heuristic too weak to prune anything in this small box).
@pytest.mark.parametrize(("U0", "prunes"), [(0.2, True), (0.5, False)])
def test_astar_equals_dijkstra_on_small_static_case(U0, prunes):
    p = small_static(U0)
    res = AStarResolution(spacing=0.5, n_headings=16)
    a = astar_search(p, 0.0, resolution=res)
    bfs = astar_search(p, 0.0, resolution=res, use_heuristic=False)
    t_d, path_d, expanded_d = dijkstra_search(p, 0.0, resolution=res)
    assert math.isfinite(a.time)
    assert a.time == t_d == bfs.time
    pd.testing.assert_frame_equal(a.path, path_d)
    pd.testing.assert_frame_equal(a.path, bfs.path)
    assert a.expanded_last <= bfs.expanded
    if prunes:
        assert a.expanded_last < bfs.expanded


def test_astar_equals_dijkstra_with_the_lorentzian_barrier():
    """The second barrier shape: A* (its bound from sabp.barrier) finds Dijkstra's optimum,
    a feasible path of the integrator, slower than free flight and not the time of the
    Gaussian of the same height and width (0.504 against 0.521 at this resolution)."""
    p = dataclasses.replace(small_static(0.3), barrier_shape="lorentzian")
    res = AStarResolution(spacing=0.5, n_headings=16)
    a = astar_search(p, 0.0, resolution=res)
    t_d, path_d, _ = dijkstra_search(p, 0.0, resolution=res)
    assert math.isfinite(a.time) and a.time == t_d
    pd.testing.assert_frame_equal(a.path, path_d)
    replay = replay_headings(p, 0.0, a.headings)
    assert replay["event"].iloc[-1] == TARGET
    for col in ("t", "x", "y"):
        np.testing.assert_allclose(replay[col], a.path[col], rtol=0, atol=1e-9)
    gaussian = astar_search(dataclasses.replace(p, barrier_shape="gaussian"), 0.0,
                            resolution=res)
    assert a.v_max == max_speed(p) < gaussian.v_max  # a smaller peak force: 0.459 vs 0.607
    free = astar_search(dataclasses.replace(p, U0=0.0), 0.0, resolution=res)
    assert free.time < a.time < gaussian.time


@pytest.mark.parametrize("goal", ["target", "wall"])
def test_path_is_feasible(goal):
    p = PhysicsParams()
    res = AStarResolution(spacing=1.0, n_headings=32)
    r = astar_search(p, math.pi, resolution=res, goal=goal)
    replay = replay_headings(p, math.pi, r.headings, goal=goal)
    assert len(replay) == len(r.path)
    assert replay["event"].iloc[-1] == (TARGET if goal == "target" else WALL)
    assert (replay["event"].iloc[:-1] == 0).all()
    for col in ("t", "x", "y"):
        np.testing.assert_allclose(replay[col], r.path[col], rtol=0, atol=1e-9)


def test_strong_static_barrier_is_avoided():
    p = dataclasses.replace(PhysicsParams(), U0=2.0)
    assert p.barrier_strength > 1.0  # the largest drift exceeds v0: the peak is a wall
    r = astar_search(p, 0.0, resolution=COARSE)
    assert math.isfinite(r.time)
    cx, cy = p.r_orbit, 0.0  # static peak at t = 0
    dist = np.hypot(r.path["x"] - cx, r.path["y"] - cy)
    assert dist.min() > p.sigma  # never over the slope's steepest ring, let alone the peak
    near = (r.path["x"] - cx).abs() < 2.0
    assert (r.path["y"][near].abs() > p.sigma).all()  # goes round, not through
    assert r.time > (50.0 - 0.5) / p.v0


def test_run_astar_writes_path_and_metadata(tmp_path):
    p = PhysicsParams()
    out = tmp_path / "omega=1" / "path.parquet"
    r = run_astar(p, math.pi, COARSE, out)
    df = pd.read_parquet(out)
    assert list(df.columns) == ["t", "x", "y", "heading"]
    meta = read_provenance(out)
    assert meta["T_astar"] == r.time
    assert meta["omega"] == math.pi
    assert meta["resolution"] == COARSE.to_dict()
