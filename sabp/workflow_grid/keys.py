"""The keys of the grid's jobs (a run, an A* search, a noise optimum, a claim-6 rung, a
simulation group, a rollout) and the wildcard patterns their paths are built from."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from sabp.params import DEFAULT_ALGORITHM, format_key, omega_rad
from sabp.workflow_grid.axes import AXES, NOISE_AXES, apply_axes, axes_text, with_noise_reading
from sabp.workflow_grid.values import canonical

__all__ = [
    "AStarKey",
    "CLAIM6_CONTROLLERS",
    "CLAIM6_PATTERN",
    "Claim6Comparison",
    "Claim6Key",
    "FIXED",
    "GROUP_PATTERN",
    "GroupKey",
    "LEARNER_PATTERN",
    "NoiseOptimumKey",
    "PE_SIM_PATTERN",
    "RUN_PATTERN",
    "RolloutKey",
    "RunKey",
]

# The folders of a run, of its learner (not ours) and of a simulation group, as Snakemake
# wildcard patterns: the keys' paths below and the rules' outputs (workflow/rules) are both
# built from them. The seed wildcard carries the axes folders (``axes_text``).
FIXED = "fixed"  # the noise scaling of noise-free simulations (effective_noise_scaling)
RUN_PATTERN = "omega={omega}/pe_train={pe_train}/seed={seed}"
LEARNER_PATTERN = "algorithm={algorithm}"
PE_SIM_PATTERN = "pe_sim={pe_sim}"
GROUP_PATTERN = f"{RUN_PATTERN}/{PE_SIM_PATTERN}"

@dataclass(frozen=True, order=True)
class RunKey:
    """One training run: the job identity of training and of everything downstream.

    omega in units of pi (``omega_rad``: rad per time unit); ``algorithm``: the learner (a
    name of sabp.learners.LEARNERS), in the path only when it is not ours, so ours keep their
    paths and every learner's run has its own (docs/workflow.md, "Learners"); ``axes``: the values
    of the parameter axes its study varies, ((name, value), ...) sorted by name, in the path
    after the seed (none: today's paths).
    """

    omega: float
    pe_train: float
    seed: int
    algorithm: str = DEFAULT_ALGORITHM
    axes: tuple[tuple[str, Any], ...] = ()

    @property
    def path(self) -> str:
        path = RUN_PATTERN.format(omega=format_key(self.omega),
                                  pe_train=format_key(self.pe_train),
                                  seed=f"{int(self.seed)}{axes_text(self.axes)}")
        if self.algorithm == DEFAULT_ALGORITHM:
            return path
        return f"{path}/{LEARNER_PATTERN.format(algorithm=self.algorithm)}"

    @property
    def omega_rad(self) -> float:
        return omega_rad(self.omega)

    @property
    def keys(self) -> dict[str, Any]:
        """The run's keys for seeds, provenance and tables, without the learner (every
        learner's run sees the same random numbers): omega (units of pi), pe_train, seed
        and the axes."""
        return {"omega": self.omega, "pe_train": self.pe_train, "seed": int(self.seed),
                **dict(self.axes)}

    def physics(self, base: Mapping[str, Any]) -> dict[str, Any]:
        """The run's physics settings (``base``: the config's); a noisy training's with its
        noise reading resolved (``with_noise_reading``)."""
        return with_noise_reading(apply_axes(base, self.axes, "physics"),
                                  noisy=math.isfinite(self.pe_train))

    def training(self, base: Mapping[str, Any]) -> dict[str, Any]:
        """The run's training settings (``base``: the config's)."""
        return apply_axes(base, self.axes, "training")

    @property
    def astar(self) -> AStarKey:
        """The A* search this run is compared with: its omega and noise-free physics."""
        return AStarKey(self.omega, tuple((n, v) for n, v in self.axes
                                          if AXES[n].section == "physics"
                                          and n not in NOISE_AXES))


@dataclass(frozen=True, order=True)
class AStarKey:
    """One A* search: omega (units of pi) and the physics axes of the runs it serves."""

    omega: float
    axes: tuple[tuple[str, Any], ...] = ()

    @property
    def path(self) -> str:
        return f"omega={format_key(self.omega)}{axes_text(self.axes)}"

    @property
    def omega_rad(self) -> float:
        return omega_rad(self.omega)

    def physics(self, base: Mapping[str, Any]) -> dict[str, Any]:
        return apply_axes(base, self.axes, "physics")


@dataclass(frozen=True, order=True)
class NoiseOptimumKey:
    """One noise-aware optimum (sabp.noise_optimum): the A* search's omega and physics axes,
    the noise reading and the Pe label. The reading is always in the path (it sets what Pe
    means), even where the runs it serves take the config's."""

    astar: AStarKey
    noise_reading: str
    pe: float

    @property
    def path(self) -> str:
        return (f"{self.astar.path}/noise_reading={self.noise_reading}/"
                f"pe={format_key(self.pe)}")

    @property
    def keys(self) -> dict[str, Any]:
        """Keys of its random stream and table rows (omega in units of pi)."""
        return {"omega": self.astar.omega, **dict(self.astar.axes),
                "noise_reading": self.noise_reading, "pe": self.pe}

    def physics(self, base: Mapping[str, Any]) -> dict[str, Any]:
        return canonical({**self.astar.physics(base), "noise_reading": self.noise_reading})


# --- claim 6: the DP's controllers of (x, y, t) over the radii (docs/noise_optimum.md) -------
CLAIM6_CONTROLLERS = ("qmdp", "observe_psi")
CLAIM6_PATTERN = "claim6/pe_sim={pe_sim}/controller={controller}"


@dataclass(frozen=True, order=True)
class Claim6Key:
    """One DP rung of the claim-6 comparison: a noise optimum (A* search, noise reading and
    Pe_design, the Pe its DP was solved at) and one of its controllers, simulated at Pe_sim
    over the radii of the ``noisy_training`` study."""

    case: NoiseOptimumKey
    controller: str
    pe_sim: float

    @property
    def path(self) -> str:
        return f"{self.case.path}/" + CLAIM6_PATTERN.format(
            pe_sim=format_key(self.pe_sim), controller=self.controller)

    @property
    def keys(self) -> dict[str, Any]:
        """Keys of its random streams and provenance: the case's (``pe`` = Pe_design), the
        controller and Pe_sim."""
        return {**self.case.keys, "controller": self.controller, "pe_sim": self.pe_sim}


@dataclass(frozen=True)
class Claim6Comparison:
    """The rows of claim 6 on one set of bin edges: per (A* search, noise reading) the DP
    rungs and the learners' ladder, all simulated at ``pe_sim`` over ``radii``."""

    astar: AStarKey
    noise_reading: str
    pe_sim: float
    radii: tuple[float, ...]
    rungs: tuple[Claim6Key, ...]
    learners: tuple[RolloutKey, ...]  # the study's own rollouts, ``radii`` of every run

    @property
    def keys(self) -> dict[str, Any]:
        """The comparison's table keys: omega (units of pi), the A* search's axes, the
        reading, Pe_sim."""
        return {"omega": self.astar.omega, **dict(self.astar.axes),
                "noise_reading": self.noise_reading, "pe_sim": self.pe_sim}



@dataclass(frozen=True, order=True)
class GroupKey:
    """One set of trajectories whose radii are compared: (run, pe_sim, noise_scaling)."""

    run: RunKey
    pe_sim: float
    noise_scaling: str = FIXED

    def physics(self, base: Mapping[str, Any]) -> dict[str, Any]:
        """The simulation's physics (``base``: the config's): the run's, its noise scaling,
        and the noise reading resolved where the simulation is noisy."""
        return {**with_noise_reading(self.run.physics(base), math.isfinite(self.pe_sim)),
                "noise_scaling": self.noise_scaling}

    @property
    def path(self) -> str:
        # GROUP_PATTERN, after the run's folders (the learner's included)
        return f"{self.run.path}/{PE_SIM_PATTERN.format(pe_sim=format_key(self.pe_sim))}"


@dataclass(frozen=True, order=True)
class RolloutKey:
    group: GroupKey
    a_p: float

    @property
    def path(self) -> str:
        return f"{self.group.path}/a_p={format_key(self.a_p)}"

    @property
    def keys(self) -> dict[str, Any]:
        """The keys of the rollout's random stream and provenance (``rng_for("rollout",
        root_seed, **keys)``): the run's keys (not the learner), noise_scaling, pe_sim, a_p;
        the workflow's rollout jobs and ``python -m sabp rollout`` both use them."""
        return {"noise_scaling": self.group.noise_scaling, **self.group.run.keys,
                "pe_sim": self.group.pe_sim, "a_p": self.a_p}


