"""python -m sabp: a user's mistake is one line naming the option, exit status 2."""

import traceback

import pytest

from sabp.cli import main
from tests.conftest import constant_policy


@pytest.fixture
def policy(tmp_path, physics):
    return str(constant_policy(physics).save(tmp_path / "policy.npz"))


def _run(argv):
    """Exit status of the CLI, or the last line of the traceback a user would see."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code
    except Exception:  # noqa: BLE001
        return "traceback: " + traceback.format_exc().strip().splitlines()[-1]


def _rollout(policy, out, *extra):
    return ["rollout", "--policy", policy, "--a-p", "1", "--n", "3", "--out", out, *extra]


def _cases(d, policy):
    (d / "text.npz").write_text("hello\n")
    (d / "policy.pt").write_bytes(b"PK\x03\x04 not really a torch file")
    data = open(policy, "rb").read()
    (d / "truncated.npz").write_bytes(data[: len(data) // 2])
    (d / "plain").write_text("a regular file\n")
    out = str(d / "out.parquet")
    return {
        "missing policy": (_rollout(str(d / "none.npz"), out), "--policy", "no such file"),
        "truncated policy": (_rollout(str(d / "truncated.npz"), out), "--policy", "truncated"),
        "text file as policy": (_rollout(str(d / "text.npz"), out), "--policy", "not a"),
        "policy.pt as policy": (_rollout(str(d / "policy.pt"), out), "--policy", "not a"),
        "folder as policy": (_rollout(str(d), out), "--policy", "directory"),
        "output under a file": (_rollout(policy, str(d / "plain" / "o.parquet")), "--out",
                                "cannot create directory"),
        "unwritable output": (_rollout(policy, "/proc/o.parquet"), "--out", "cannot write"),
        "output is a folder": (_rollout(policy, str(d)), "--out", "is a directory"),
        "paths output under a file": (
            _rollout(policy, out, "--n-paths", "1", "--paths-out", str(d / "plain" / "p")),
            "--paths-out", "cannot create"),
        "missing config": (["train", "--omega", "1", "--config", str(d / "none.yaml"),
                            "--outdir", str(d / "run")], "--config", "No such file"),
        "outdir under a file": (["train", "--omega", "1", "--outdir", str(d / "plain" / "r")],
                                "--outdir", "cannot create"),
        "pe-sim abc": (_rollout(policy, out, "--pe-sim", "abc"), "--pe-sim", "'inf'"),
        "seed -1": (_rollout(policy, out, "--seed", "-1"), "--seed", ">= 0"),
        "n-paths -1": (_rollout(policy, out, "--n-paths", "-1"), "--n-paths", ">= 0"),
        "a-p nan": (_rollout(policy, out)[:4] + ["nan"] + _rollout(policy, out)[5:], "--a-p",
                    "finite"),
        "a-p inf": (_rollout(policy, out)[:4] + ["inf"] + _rollout(policy, out)[5:], "--a-p",
                    "finite"),
        "omega nan": (_rollout(policy, out, "--omega", "nan"), "--omega", "finite"),
        "omega inf": (_rollout(policy, out, "--omega", "inf"), "--omega", "finite"),
        "train omega nan": (["train", "--omega", "nan", "--outdir", str(d / "run")], "--omega",
                            "finite"),
        "train pe-train abc": (["train", "--omega", "1", "--pe-train", "abc", "--outdir",
                                str(d / "run")], "--pe-train", "'inf'"),
        "physics override nan": (_rollout(policy, out, "--set", "v0=.nan"), "physics.v0",
                                 "finite"),
    }




def test_every_user_mistake_is_one_line_with_exit_status_2(tmp_path, policy, capsys):
    cases = _cases(tmp_path, policy)
    (tmp_path / "out.parquet").write_text("an older result\n")
    failures = []
    for name, (argv, option, what) in cases.items():
        capsys.readouterr()
        code = _run(argv)
        err = capsys.readouterr().err.strip()
        if code != 2 or len(err.splitlines()) != 1 or option not in err or what not in err:
            failures.append(f"{name}: exit {code}: {err!r}")
    assert not failures, "\n".join(failures)
    # nothing was written over the existing output
    assert (tmp_path / "out.parquet").read_text() == "an older result\n"


def test_good_rollout_still_runs(tmp_path, policy, capsys):
    assert _run(_rollout(policy, str(tmp_path / "out.parquet"))) == 0
    assert "3 trajectories" in capsys.readouterr().out
