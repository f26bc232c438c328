"""The settings of a noise-optimum solve (``NoiseOptimumSettings``), its controllers, and the
constants the DP shares with the training MDP."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from sabp.params import TrainingParams

__all__ = [
    "CONTROLLERS",
    "EXIT_KIND",
    "HIT_TIE_BREAK",
    "NoiseOptimumSettings",
    "RUNNING_KIND",
    "TARGET_KIND",
    "TRAIN_GAMMA",
]

CONTROLLERS = ("observe_psi", "qmdp")
# Among the hitting actions of one decision the earliest hit wins: a preference of this much
# reward per decision step of arrival time (1e-3 times the fraction of the step), so that
# without noise the DP minimises the continuous arrival time (A*'s objective), not only the
# number of decisions. It is far below the value of one more decision (100 gamma^k (1 -
# gamma) >= 0.018 up to T_max) and above float32's resolution of the stored values near the
# target (8e-6 at 100), so it survives into the policy's lookahead.
HIT_TIE_BREAK = 1e-3
RUNNING_KIND, TARGET_KIND, EXIT_KIND = 0, 2, 3  # transition kinds (the integrator's event codes)
TRAIN_GAMMA = TrainingParams().gamma  # the training MDP's discount (0.99)


@dataclass(frozen=True)
class NoiseOptimumSettings:
    """Resolution of the DP (the config's ``noise_optimum`` section; docs/noise_optimum.md)."""

    spacing: float = 0.5  # (x, y) node spacing h
    psi_nodes: int = 11  # nodes of psi's chain (odd: psi = 0, the start, is one)
    phase_nodes: int | None = None  # None: one per decision over a period if whole, else 40
    harmonics: int = 3  # Fourier harmonics of the end point in the heading
    fit_headings: int = 16  # integrated headings per (node, phase) for the fit
    segment_hit_test: bool = True  # exact segment-disc test (else: the end point in the disc)
    stored_decisions: int | None = 200  # V kept for the policy (None: all max_decisions)
    # psi's fluctuation within a decision (docs/noise_optimum.md, "psi within a decision"): the
    # lateral scatter of the end point on ``lateral_points`` Gauss-Hermite points, its
    # correlation with the next psi, the forward shortening. False: the model of code version
    # 1 (the heading held at psi's conditional mean over the step, nothing else); the files
    # written before this key existed are read back as False (``NoiseOptimum.load``).
    within_step: bool = True
    lateral_points: int = 3  # Gauss-Hermite points of the lateral scatter (odd)

    def __post_init__(self) -> None:
        if not (isinstance(self.spacing, (int, float)) and self.spacing > 0
                and math.isfinite(self.spacing)):
            raise ValueError(f"noise_optimum.spacing must be a number > 0, got "
                             f"{self.spacing!r}")
        for name, low in (("psi_nodes", 1), ("harmonics", 1), ("fit_headings", 4),
                          ("lateral_points", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < low:
                raise ValueError(f"noise_optimum.{name} must be an integer >= {low}, got {v!r}")
            object.__setattr__(self, name, int(v))
        if self.psi_nodes % 2 == 0:
            raise ValueError(f"noise_optimum.psi_nodes must be odd (psi = 0, where every "
                             f"trajectory starts, is then a node), got {self.psi_nodes}")
        if self.lateral_points % 2 == 0:
            raise ValueError(f"noise_optimum.lateral_points must be odd (the mean end point, "
                             f"its centre, is then one), got {self.lateral_points}")
        if self.fit_headings < 2 * self.harmonics + 2:
            raise ValueError(f"noise_optimum.fit_headings ({self.fit_headings}) must be at "
                             f"least 2 harmonics + 2 = {2 * self.harmonics + 2}")
        for name in ("phase_nodes", "stored_decisions"):
            v = getattr(self, name)
            if v is not None:
                if isinstance(v, bool) or int(v) != v or v < 1:
                    raise ValueError(f"noise_optimum.{name} must be a positive integer or "
                                     f"null, got {v!r}")
                object.__setattr__(self, name, int(v))
        object.__setattr__(self, "spacing", float(self.spacing))
        object.__setattr__(self, "segment_hit_test", bool(self.segment_hit_test))
        object.__setattr__(self, "within_step", bool(self.within_step))

    @classmethod
    def from_dict(cls, d: dict[str, Any] | None) -> NoiseOptimumSettings:
        d = dict(d or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"unknown key(s) in noise_optimum: {unknown}; known: "
                             f"{sorted(names)}")
        return cls(**d)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)
