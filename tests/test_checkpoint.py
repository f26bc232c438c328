"""sabp.checkpoint: pruning keeps other configurations' checkpoints; old names still read."""

import hashlib
import io

import pytest

from sabp.checkpoint import (
    MAGIC,
    list_checkpoints,
    load_checkpoint,
    load_newest_valid,
    save_checkpoint,
)

OWN, OTHER = "a" * 64, "b" * 64


def _state(fingerprint, episode):
    return {"fingerprint": fingerprint, "episode": episode}


def _inventory(directory):
    """(fingerprint, episode) of every checkpoint file, from the payloads."""
    out = set()
    for path in list_checkpoints(directory):
        state = load_checkpoint(path)
        out.add((state["fingerprint"][0], state["episode"]))
    return out


def test_prune_deletes_only_the_runs_own_checkpoints(tmp_path, capfd):
    for ep in (30, 40, 50):  # another configuration, further along, in the same folder
        save_checkpoint(tmp_path, ep, _state(OTHER, ep), keep=3)
    for ep in (10, 20, 30):
        save_checkpoint(tmp_path, ep, _state(OWN, ep), keep=2)
    # the own newest two survive; the other run's three are untouched (30 not overwritten)
    assert _inventory(tmp_path) == {("a", 20), ("a", 30), ("b", 30), ("b", 40), ("b", 50)}
    capfd.readouterr()
    assert load_newest_valid(tmp_path, OWN)["episode"] == 30
    err = capfd.readouterr().err
    assert err.count("made with another configuration (kept") == 3, err
    assert load_newest_valid(tmp_path, OTHER)["episode"] == 50


def _write_untagged(directory, state):
    """A checkpoint as written before the fingerprint was in the file name."""
    import torch

    buf = io.BytesIO()
    torch.save(state, buf)
    payload = buf.getvalue()
    path = directory / f"ckpt-{state['episode']:09d}.pt"
    path.write_bytes(MAGIC + hashlib.sha256(payload).digest() + payload)
    return path


def test_untagged_checkpoints_are_resumed_and_pruned_only_when_own(tmp_path):
    _write_untagged(tmp_path, _state(OWN, 10))
    _write_untagged(tmp_path, _state(OTHER, 20))
    assert load_newest_valid(tmp_path, OWN)["episode"] == 10
    for ep in (30, 40):
        save_checkpoint(tmp_path, ep, _state(OWN, ep), keep=2)
    assert _inventory(tmp_path) == {("a", 30), ("a", 40), ("b", 20)}


def test_truncated_checkpoint_is_skipped(tmp_path, capfd):
    save_checkpoint(tmp_path, 10, _state(OWN, 10), keep=3)
    newest = save_checkpoint(tmp_path, 20, _state(OWN, 20), keep=3)
    newest.write_bytes(newest.read_bytes()[:50])
    assert load_newest_valid(tmp_path, OWN)["episode"] == 10
    assert "checksum mismatch" in capfd.readouterr().err


@pytest.mark.parametrize("name", ["ckpt-10.pt", "ckpt-000000010-xyz.pt", "ckpt-000000010.pt.tmp"])
def test_other_names_are_not_checkpoints(tmp_path, name):
    (tmp_path / name).write_bytes(b"x")
    assert list_checkpoints(tmp_path) == []
