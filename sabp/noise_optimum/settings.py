"""The settings of a noise-optimum solve (``NoiseOptimumSettings``), its controllers, and the
constants the DP shares with the training MDP."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from sabp.checks import check_field_types, check_settings, setting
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
    """Resolution of the DP: the settings of the config's ``noise_optimum`` section (its other
    keys, ``pe``, ``trajectories`` and ``claim6``, are the workflow's; docs/noise_optimum.md)."""

    spacing: float = setting(
        0.5, "(x, y) node spacing (may exceed the target radius with segment_hit_test)", gt=0)
    psi_nodes: int = setting(11, "nodes of psi's Rouwenhorst chain (odd)", ge=1)
    phase_nodes: int | None = setting(
        None, "barrier-phase nodes; null: one per decision over a period when a period is a "
              "whole number of decisions (40 at w = pi, exact), else 40", ge=1)
    harmonics: int = setting(3, "Fourier harmonics of a step's end point in the heading", ge=1)
    fit_headings: int = setting(
        16, "headings integrated per (node, phase) for the Fourier fit", ge=4)
    segment_hit_test: bool = setting(
        True, "exact segment-disc test for the target (else the end point in the disc)")
    stored_decisions: int | None = setting(
        200, "decisions whose value function the policy file keeps (null - all)", ge=1)
    # docs/noise_optimum.md, "psi within a decision"; the files written before this key
    # existed are read back as False (``NoiseOptimum.load``)
    within_step: bool = setting(
        True, "model psi's fluctuation within a decision (the end point's lateral scatter, its "
              "correlation with the next psi, the forward shortening); false - the heading held "
              "at psi's conditional mean over the step (code version 1)")
    lateral_points: int = setting(3, "Gauss-Hermite points of the lateral scatter (odd)", ge=1)

    def __post_init__(self) -> None:
        check_field_types(self, "noise_optimum")
        check_settings(self, "noise_optimum")
        if self.psi_nodes % 2 == 0:
            raise ValueError(f"noise_optimum.psi_nodes must be odd (psi = 0, where every "
                             f"trajectory starts, is then a node), got {self.psi_nodes}")
        if self.lateral_points % 2 == 0:
            raise ValueError(f"noise_optimum.lateral_points must be odd (the mean end point, "
                             f"its centre, is then one), got {self.lateral_points}")
        if self.fit_headings < 2 * self.harmonics + 2:
            raise ValueError(f"noise_optimum.fit_headings ({self.fit_headings}) must be at "
                             f"least 2 harmonics + 2 = {2 * self.harmonics + 2}")
        # a float, whatever the config wrote: the solution files record the settings
        # (``NoiseOptimum.metadata``), and they have always recorded 1 as 1.0
        object.__setattr__(self, "spacing", float(self.spacing))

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
