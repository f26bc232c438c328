"""Seeds for every job, derived from the job's keys through numpy's SeedSequence.

The entropy of a job is ``(root_seed, *words)`` where ``words`` are the eight 32-bit words
of sha256 over the canonical key text, e.g. ``"rollout|a_p=0.6|omega=1|pe_sim=100|..."``
(keys sorted, values through ``sabp.params.format_key``). The same keys always give the same
stream; any change of a key gives an independent one. Documented in docs/physics.md.
"""

from __future__ import annotations

import hashlib

import numpy as np

from sabp.params import format_key


def key_text(stage: str, **keys: object) -> str:
    parts = [stage]
    for name in sorted(keys):
        value = keys[name]
        text = format_key(value) if isinstance(value, (int, float)) else str(value)
        parts.append(f"{name}={text}")
    return "|".join(parts)


def seed_sequence(stage: str, root_seed: int = 0, **keys: object) -> np.random.SeedSequence:
    """SeedSequence for one job of ``stage`` identified by ``keys``."""
    digest = hashlib.sha256(key_text(stage, **keys).encode()).digest()
    words = np.frombuffer(digest, dtype="<u4").tolist()
    return np.random.SeedSequence([int(root_seed), *words])


def rng_for(stage: str, root_seed: int = 0, **keys: object) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(seed_sequence(stage, root_seed, **keys)))
