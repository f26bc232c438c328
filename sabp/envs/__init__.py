"""Gymnasium environments of the training MDP (docs/envs.md).

``sabp/RotatingBarrier-v0`` is registered when gymnasium is importable (the ``workflow``
extra); the rest of sabp never imports gymnasium. ``ParticleBatch`` (``sabp.envs.core``), the
state and kernel behind both environments, needs only numpy and numba.
"""

from __future__ import annotations

from typing import Any

ENV_ID = "sabp/RotatingBarrier-v0"
_CLASSES = ("RotatingBarrierEnv", "RotatingBarrierVectorEnv")


def _register() -> None:
    try:
        import gymnasium
    except ImportError:  # sabp without the workflow extra: nothing to register
        return
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(ENV_ID, entry_point="sabp.envs.rotating_barrier:RotatingBarrierEnv",
                           vector_entry_point="sabp.envs.rotating_barrier:"
                                              "RotatingBarrierVectorEnv")


_register()


def __getattr__(name: str) -> Any:
    # the gymnasium classes on first use, so that `import sabp.envs` works without gymnasium
    if name in _CLASSES:
        from sabp.envs import rotating_barrier

        return getattr(rotating_barrier, name)
    raise AttributeError(f"module 'sabp.envs' has no attribute {name!r}")


__all__ = ["ENV_ID", *_CLASSES]
