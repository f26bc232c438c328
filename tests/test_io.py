"""sabp.io: stale temporaries of killed writes are removed; corrupt Parquet is named."""

import os
import signal
import subprocess
import sys
import textwrap

import pandas as pd
import pytest

from sabp.io import atomic_write_text, write_parquet


def test_a_killed_write_leaves_a_temporary_that_the_next_write_removes(tmp_path):
    target = tmp_path / "fig5_esm.png"
    # a writer killed (SIGKILL) inside its write: its temporary stays behind
    code = textwrap.dedent(f"""
        import os, signal
        from sabp.io import atomic_write
        def write(tmp):
            open(tmp, "wb").write(b"half")
            os.kill(os.getpid(), signal.SIGKILL)
        atomic_write({str(target)!r}, write)
    """)
    proc = subprocess.run([sys.executable, "-c", code])
    assert proc.returncode == -signal.SIGKILL
    stale = [p.name for p in tmp_path.iterdir()]
    assert len(stale) == 1 and stale[0].startswith(".fig5_esm.png.") and stale[0].endswith(
        ".tmp"), stale
    # temporaries of other targets (one whose name extends this one's) are not touched
    others = [tmp_path / ".fig5_esm.png.x.abcd1234.tmp", tmp_path / ".fig4.png.abcd1234.tmp"]
    for p in others:
        p.write_bytes(b"")
    atomic_write_text(target, "done")
    assert target.read_text() == "done"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["fig5_esm.png", *(p.name for p in others)])


@pytest.mark.parametrize("damage", ["truncated", "empty", "text"])
def test_corrupt_parquet_is_named_with_the_fix(tmp_path, damage):
    from sabp.workflow_grid import read_with_keys

    path = tmp_path / "results" / "rollouts" / "omega=1" / "a_p=2" / "rollout.parquet"
    write_parquet(pd.DataFrame({"T_w": [1.0, 2.0]}), path)
    data = path.read_bytes()
    path.write_bytes({"truncated": data[: len(data) // 2], "empty": b"",
                      "text": b"not parquet\n"}[damage])
    with pytest.raises(ValueError) as err:
        read_with_keys([str(path)])
    message = str(err.value)
    assert str(path) in message and "delete it and rerun" in message
    assert "\n" not in message


def test_workflow_script_reports_a_corrupt_input_in_one_line(tmp_path):
    """A workflow script meeting a corrupt rollout: one line in its log, no traceback."""
    bad = tmp_path / "rollout.parquet"
    bad.write_bytes(b"PAR1 garbage")
    log = tmp_path / "job.log"
    code = textwrap.dedent(f"""
        from sabp.io import script_log
        from sabp.workflow_grid import read_with_keys
        script_log({str(log)!r})
        read_with_keys([{str(bad)!r}])
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": os.getcwd()})
    assert proc.returncode == 1
    lines = log.read_text().splitlines()
    assert len(lines) == 1, lines
    assert str(bad) in lines[0] and "delete it and rerun" in lines[0]
    assert "Traceback" not in log.read_text()


def test_is_current_compares_provenance_and_input_times(tmp_path):
    import os

    import pandas as pd

    from sabp.io import is_current, write_parquet

    src = tmp_path / "input.txt"
    src.write_text("x")
    out = tmp_path / "out.parquet"
    meta = {"stage": "test", "settings": {"b": 2, "a": 1}}
    assert not is_current(out, meta)  # missing
    write_parquet(pd.DataFrame({"v": [1.0]}), out, meta)
    assert is_current(out, meta, [src])
    assert is_current(out, {"settings": {"a": 1, "b": 2}, "stage": "test"}, [src])
    assert not is_current(out, {**meta, "stage": "other"}, [src])
    # another package version alone does not make a file stale (the code versions do)
    import sabp.io

    version = sabp.io.__version__
    try:
        sabp.io.__version__ = "9.9.9"
        assert is_current(out, meta, [src])
        assert not is_current(out, {**meta, "code_version": 2}, [src])
    finally:
        sabp.io.__version__ = version
    later = out.stat().st_mtime_ns + 10**9
    os.utime(src, ns=(later, later))
    assert not is_current(out, meta, [src])  # an input newer than the result
    out.write_bytes(b"not parquet")
    assert not is_current(out, meta)
