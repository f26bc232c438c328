import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from sabp.params import PhysicsParams
from sabp.rollout import ROLLOUT_COLUMNS, simulate
from tests.conftest import constant_policy


def test_rollout_is_deterministic_and_has_the_documented_columns(physics):
    policy = constant_policy(physics, action=0)
    policy.w[5][:] = 0.0  # uniform policy: sampled actions, a real use of the generator
    a, pa = simulate(policy, physics, math.pi, 0.6, 100.0, 200, np.random.default_rng(7),
                     n_paths=3)
    b, pb = simulate(policy, physics, math.pi, 0.6, 100.0, 200, np.random.default_rng(7),
                     n_paths=3)
    pd.testing.assert_frame_equal(a, b)
    pd.testing.assert_frame_equal(pa, pb)
    assert tuple(a.columns) == ROLLOUT_COLUMNS
    assert set(a["outcome"]) <= {"wall", "time_limit", "outside_box"}
    wall = a["reached_wall"]
    assert a.loc[wall, "T_w"].notna().all() and a.loc[~wall, "T_w"].isna().all()
    assert a.loc[~wall, "Y_w"].isna().all()
    np.testing.assert_array_equal(a.loc[wall, "T_w"], a.loc[wall, "T_end"])
    c, _ = simulate(policy, physics, math.pi, 0.6, 100.0, 200, np.random.default_rng(8))
    assert not c["T_end"].equals(a["T_end"])


def test_paths_start_at_S_and_end_at_the_event(physics):
    p = PhysicsParams(U0=0.0)
    policy = constant_policy(p, action=0)
    table, paths = simulate(policy, p, math.pi, 1.0, math.inf, 4, None, greedy=True,
                            n_paths=2)
    assert sorted(paths["traj"].unique()) == [0, 1]
    for _, path in paths.groupby("traj"):
        assert (path["x"].iloc[0], path["y"].iloc[0]) == p.start
        assert path["t"].is_monotonic_increasing
        assert path["x"].iloc[-1] == p.wall_x and np.isnan(path["theta"].iloc[-1])
        assert path["t"].iloc[-1] == table["T_w"].iloc[0]


def test_a_strong_barrier_throws_small_particles_out_noise_free(physics):
    # the drift grows as 1/a_p: tiny particles cannot cross a barrier the policy ignores
    policy = constant_policy(physics, action=0)
    table, _ = simulate(policy, physics, 0.0, 0.1, math.inf, 5, None, greedy=True)
    assert not table["reached_wall"].any()


def test_rollout_never_imports_torch(tmp_path):
    code = (
        "import sys, math, numpy as np\n"
        "from tests.conftest import constant_policy\n"
        "from sabp.params import PhysicsParams\n"
        "from sabp.rollout import simulate\n"
        "from sabp.io import write_parquet\n"
        "p = PhysicsParams()\n"
        "df, _ = simulate(constant_policy(p), p, math.pi, 1.0, 100.0, 10,"
        " np.random.default_rng(0))\n"
        f"write_parquet(df, {str(tmp_path / 'r.parquet')!r}, {{}})\n"
        "assert 'torch' not in sys.modules, 'torch was imported'\n"
    )
    repo = Path(__file__).resolve().parents[1]
    subprocess.run([sys.executable, "-c", code], check=True, cwd=repo)


def _group_targets(root: Path, radii, pe_sim=100.0):
    keys = {"noise_scaling": "fixed", "omega": 1.0, "pe_train": math.inf, "seed": 0,
            "pe_sim": pe_sim}
    return [(str(root / f"a_p={a}" / "rollout.parquet"), {**keys, "a_p": float(a)})
            for a in radii]


def test_a_group_writes_each_radius_as_alone_and_keeps_current_files(tmp_path, physics):
    import hashlib
    import os

    from sabp.rollout import write_rollouts

    policy = constant_policy(physics, action=0)
    policy.w[5][:] = 0.0  # uniform: sampled actions use the generator
    npz = str(tmp_path / "policy.npz")
    policy.save(npz)
    settings = {"trajectories": 30, "root_seed": 0}

    def digest(path):
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()

    group = _group_targets(tmp_path / "group", [0.5, 1.0])
    assert write_rollouts(npz, group, physics, settings, 2) == {p: "simulated" for p, _ in group}
    alone = _group_targets(tmp_path / "alone", [1.0])
    write_rollouts(npz, alone, physics, settings, 2)
    assert digest(group[1][0]) == digest(alone[0][0])  # seeded from its own keys only
    assert digest(group[0][0]) != digest(group[1][0])

    mtimes = {p: os.stat(p).st_mtime_ns for p, _ in group}
    bigger = _group_targets(tmp_path / "group", [0.5, 1.0, 2.0])
    status = write_rollouts(npz, bigger, physics, settings, 2)
    assert status == {bigger[0][0]: "kept", bigger[1][0]: "kept", bigger[2][0]: "simulated"}
    assert {p: os.stat(p).st_mtime_ns for p, _ in group} == mtimes  # not rewritten

    # without reuse: rewritten, byte-identical
    old = {p: digest(p) for p, _ in bigger}
    assert set(write_rollouts(npz, bigger, physics, settings, 2, reuse=False).values()) == {
        "simulated"}
    assert {p: digest(p) for p, _ in bigger} == old
    # another setting, another code version, or a newer policy: simulated again
    other = {"trajectories": 31, "root_seed": 0}
    assert set(write_rollouts(npz, bigger[:1], physics, other, 2).values()) == {"simulated"}
    assert set(write_rollouts(npz, bigger[1:2], physics, settings, 3).values()) == {
        "simulated"}
    newer = os.stat(bigger[2][0]).st_mtime_ns + 10**9
    os.utime(npz, ns=(newer, newer))
    assert set(write_rollouts(npz, bigger[2:], physics, settings, 2).values()) == {
        "simulated"}
    # a damaged file is not current: simulated again
    Path(bigger[2][0]).write_bytes(b"PAR1 truncated")
    assert write_rollouts(npz, bigger[2:], physics, settings, 2) == {bigger[2][0]: "simulated"}
    pd.read_parquet(bigger[2][0])
