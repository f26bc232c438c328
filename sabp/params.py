"""Parameters of the environment (physics) and of the learner.

Everything is dimensionless; the conventions (units, the paper's inconsistencies and our
choices) are written once in ``docs/physics.md``. ``omega`` is always in rad per time unit
inside the package; the workflow config writes it in units of pi.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sabp.barrier import BARRIER_SHAPES, DEFAULT_BARRIER_SHAPE, Barrier
from sabp.checks import check_choice

HEADING_NOISE_MODES = ("persistent", "reset")
NOISE_SCALINGS = ("fixed", "stokes")
# How a Pe and alpha of the paper become rates in our time unit (docs/physics.md, decision 9):
# "paper_rates" reads both in the paper's unit d / v0 (D_R = v0 / (Pe d), alpha v0 in ours);
# "paper" converts Pe only; "rescaled" reads both in our unit (D_R = 1 / Pe)
NOISE_READINGS = ("rescaled", "paper", "paper_rates")
# the paper's definitions read literally: Pe = v0 / (D_R d) and alpha = 1 per d / v0
DEFAULT_NOISE_READING = "paper_rates"
ACTION_SETS = ("full_circle", "half_circle")
# network inputs (physics.md, decision 6); xy_phase_goal adds the direction to G
STATE_INPUTS = ("xyt", "xy", "xyt_phase", "xy_phase", "xy_phase_goal")
POLICY_HEADS = ("softmax", "von_mises")  # our A2C's policy head (physics.md, "The learner")
# PhysicsParams fields that to_dict() leaves out at these values: added after results were
# written, they must not change those results' provenance or checkpoint fingerprints
SILENT_DEFAULTS = {"barrier_shape": DEFAULT_BARRIER_SHAPE}
# the same for TrainingParams and SB3Params (the learners' fingerprints)
TRAINING_SILENT_DEFAULTS = {"eval_every_steps": None, "wall_budget_s": None, "restarts": 1,
                            "pilot_episodes": None, "pilot_evaluations": 100}
SB3_SILENT_DEFAULTS = {"defaults": "ours"}
SB3_DEFAULTS_MODES = ("ours", "sb3")  # SB3Params.defaults



@dataclass(frozen=True)
class PhysicsParams:
    """The environment: barrier, particle, domain, decision clock and action set."""

    v0: float = 25.0  # self-propulsion speed (docs/physics.md, decision 1)
    U0: float = 1.0  # barrier height, the energy unit (U0 = 0 switches the barrier off)
    friction_ratio: float = 0.1  # 6 pi eta d^2 v0 / U0: gamma_T = friction_ratio * a_p
    r_orbit: float = 10.0  # |x_c|
    cutoff_radius: float = 20.0  # R_c
    sigma: float = 10.0  # R_c / 2 in the paper
    # the barrier's profile (sabp.barrier; docs/physics.md, "Barrier shapes"): the paper's
    # Gaussian or our Lorentzian. Left out of to_dict() at its default (see there).
    barrier_shape: str = DEFAULT_BARRIER_SHAPE
    alpha: float = 1.0  # realignment rate of psi
    start: tuple[float, float] = (-25.0, 0.0)
    goal: tuple[float, float] = (25.0, 0.0)
    wall_x: float = 25.0
    box_half_width: float = 26.0  # decision 3: |x|, |y| <= L
    t_max: float = 20.0
    decision_dt: float = 0.05  # Delta t
    substeps: int = 50  # delta t = Delta t / substeps
    target_radius_factor: float = 0.5  # target disc radius = factor * a_p
    heading_noise: str = "persistent"  # decision 8
    noise_scaling: str = "fixed"
    noise_reading: str = DEFAULT_NOISE_READING  # decision 9: the unit of Pe and alpha
    n_actions: int = 64  # l
    action_set: str = "full_circle"  # decision 4

    def __post_init__(self) -> None:
        check_field_types(self, "physics")
        for name in ("v0", "friction_ratio", "sigma", "cutoff_radius", "t_max", "decision_dt",
                     "box_half_width", "target_radius_factor"):
            if not getattr(self, name) > 0:
                raise ValueError(f"physics.{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("U0", "r_orbit"):
            if getattr(self, name) < 0:
                raise ValueError(f"physics.{name} must be >= 0, got {getattr(self, name)!r}")
        if self.alpha <= 0:
            raise ValueError(f"physics.alpha must be > 0, got {self.alpha!r}")
        if self.substeps < 1:
            raise ValueError(f"physics.substeps must be a positive integer, got {self.substeps!r}")
        if self.n_actions < 2:
            raise ValueError(f"physics.n_actions must be an integer >= 2, got {self.n_actions!r}")
        check_choice("physics.heading_noise", self.heading_noise, HEADING_NOISE_MODES)
        check_choice("physics.noise_scaling", self.noise_scaling, NOISE_SCALINGS)
        check_choice("physics.noise_reading", self.noise_reading, NOISE_READINGS)
        check_choice("physics.barrier_shape", self.barrier_shape, BARRIER_SHAPES)
        check_choice("physics.action_set", self.action_set, ACTION_SETS)
        object.__setattr__(self, "start", tuple(float(v) for v in self.start))
        object.__setattr__(self, "goal", tuple(float(v) for v in self.goal))
        object.__setattr__(self, "substeps", int(self.substeps))
        object.__setattr__(self, "n_actions", int(self.n_actions))

    # --- derived quantities -------------------------------------------------------------
    @property
    def substep_dt(self) -> float:
        return self.decision_dt / self.substeps

    @property
    def max_decisions(self) -> int:
        return int(math.ceil(self.t_max / self.decision_dt - 1e-9))

    @property
    def drift_coefficient(self) -> float:
        """kappa in  drift = (kappa / a_p) (x - x_c) / sigma^2 h(|x - x_c|^2 / 2 sigma^2), h the
        barrier's shape (exp(-z) for the Gaussian; ``sabp.barrier``).

        From dx/dt = v0 [e - grad(U/U0) / (friction_ratio a_p)] (the paper's Eq. with our v0).
        """
        return self.v0 * self.U0 / self.friction_ratio

    @property
    def barrier(self) -> Barrier:
        """The barrier of these physics (shape, U0, sigma, R_c): ``sabp.barrier.Barrier``."""
        return Barrier(self.barrier_shape, self.U0, self.sigma, self.cutoff_radius)

    @property
    def barrier_strength(self) -> float:
        """lambda: the largest barrier drift on a unit particle (within the cutoff disc), as a
        fraction of v0 (``Barrier.max_drift``, the bound of A*'s heuristic too)."""
        return self.barrier.max_drift(self.drift_coefficient, 1.0) / self.v0

    def target_radius(self, a_p: float) -> float:
        return self.target_radius_factor * a_p

    def action_angles(self) -> np.ndarray:
        """Steering angles theta_pref of the discrete action set (radians)."""
        l_res = self.n_actions
        if self.action_set == "full_circle":
            return 2.0 * np.pi * np.arange(l_res) / l_res
        # The paper's literal set {m pi / l | m = 0..l}: l + 1 angles in [0, pi].
        return np.pi * np.arange(l_res + 1) / l_res

    def effective_pe(self, pe: float, a_p: float) -> float:
        """Peclet number felt by a particle of radius a_p (noise_scaling)."""
        if self.noise_scaling == "stokes":
            # D_R = kT / (8 pi eta a_p^3): Pe = v0 / (D_R d) grows as a_p^3 (referenced to a_p = 1)
            return pe * a_p**3
        return pe

    def heading_noise_rates(self, pe: float, a_p: float) -> tuple[float, float]:
        """(alpha, Pe) of the heading noise in our time unit, D_R = 1 / Pe, for the Pe label
        ``pe`` (the paper's numbers: configs, paths and tables keep them) and a particle of
        radius a_p, under ``noise_reading`` (decision 9). inf stays inf (no noise)."""
        pe = self.effective_pe(pe, a_p)
        if self.noise_reading == "rescaled":
            return self.alpha, pe
        # the paper's time unit is d / v0 = 1 / v0 of ours (d = 1): a rate per its unit is
        # v0 times that rate per ours
        alpha = self.alpha * self.v0 if self.noise_reading == "paper_rates" else self.alpha
        return alpha, pe / self.v0

    @classmethod
    def from_dict(cls, d: dict[str, Any] | None) -> PhysicsParams:
        return _from_dict(cls, d, "physics")

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (the ``physics`` of provenance records and of the
        training checkpoints' fingerprint). Fields added after results existed are left out
        at their default (``SILENT_DEFAULTS``), so that those records, and the rollout files
        and checkpoints checked against them, stay as they were; ``from_dict`` restores
        them."""
        out = dataclasses.asdict(self)
        out["start"] = list(self.start)
        out["goal"] = list(self.goal)
        for name, default in SILENT_DEFAULTS.items():
            if out[name] == default:
                del out[name]
        return out


@dataclass(frozen=True)
class TrainingParams:
    """The A2C learner (docs/physics.md, decision 5 for the hyperparameter reading)."""

    episodes: int = 20000
    trajectories_per_episode: int = 10  # N
    gamma: float = 0.99
    # Defaults: the learner of docs/physics.md, "The learner" (the paper's own
    # setting is config/paper-a2c.yaml: learning rate 1e-3 and entropy weight 1e-3, both
    # constant, state input xyt).
    learning_rate: float = 3e-3  # at episode 0, linearly to learning_rate_final
    policy_loss_weight: float = 1.0
    value_loss_weight: float = 0.5
    entropy_weight: float = 1e-3  # at episode 0, linearly to entropy_weight_final
    reward_scale: float = 0.01  # rewards are multiplied by this before learning
    hidden: tuple[int, int] = (64, 64)
    a_p: float = 1.0  # radius of the training particle
    checkpoint_every: int = 500
    keep_checkpoints: int = 3
    grad_clip: float = 1.0  # global gradient norm (0 = no clipping)
    # decision 6: position, barrier phase (cos wt, sin wt) and the unit vector towards G
    state_input: str = "xy_phase_goal"
    # "softmax": one free logit per heading; "von_mises": two outputs (a, b) and logits
    # a cos theta_k + b sin theta_k, a discretised von Mises distribution over the headings
    policy_head: str = "von_mises"
    # von_mises only: the head's logits times a gain (inverse temperature) that goes
    # geometrically from 1 at episode 0 to this value at anneal_episodes (1: no schedule)
    concentration_gain_final: float = 30.0
    gae_lambda: float = 1.0  # 1 = Monte-Carlo advantage G_t - V (the paper); < 1: GAE
    normalize_advantage: bool = False  # policy advantage scaled to mean 0, std 1 per batch
    learning_rate_final: float | None = 0.0  # linear schedule to this value (None: constant)
    entropy_weight_final: float | None = 0.0  # linear schedule to this value (None: constant)
    anneal_episodes: int | None = None  # the learning rate is final here (None: the end)
    entropy_anneal_episodes: int | None = None  # the entropy weight's (None: anneal_episodes)
    # Target entropy (nats): when set, the entropy weight is not scheduled but adapted each
    # episode so that the batch's mean policy entropy follows a target that goes linearly
    # from entropy_target to entropy_target_final at entropy_anneal_episodes.
    entropy_target: float | None = None
    entropy_target_final: float = 0.0
    entropy_adapt_rate: float = 0.01  # d ln(weight) per episode and nat of entropy error
    # Progress (every learner; docs/workflow.md, "Learners at a wall-clock budget"): every
    # eval_every_steps decision steps the log's row records the greedy policy's time to the
    # target and the run's training wall time; a run stops at the first such row (every row
    # without eval_every_steps) at which its wall time (over resumes) reaches wall_budget_s.
    eval_every_steps: int | None = None
    wall_budget_s: float | None = None
    # Restarts (our A2C; docs/physics.md, "Restarts"): ``restarts`` pilots from seeds of the
    # run's own key train ``pilot_episodes`` episodes each (None: the whole run), the greedy
    # policy of each is scored by its mean return over ``pilot_evaluations`` trajectories of
    # the training MDP, and the best pilot (ties: the lowest index) continues to
    # ``episodes``. 1: no restarts, the plain run (pilot 0 is that run).
    restarts: int = 1
    pilot_episodes: int | None = None
    pilot_evaluations: int = 100

    def __post_init__(self) -> None:
        check_field_types(self, "training")
        for name in ("episodes", "trajectories_per_episode", "checkpoint_every",
                     "keep_checkpoints", "restarts", "pilot_evaluations"):
            v = getattr(self, name)
            if v < 1:
                raise ValueError(f"training.{name} must be a positive integer, got {v!r}")
            object.__setattr__(self, name, int(v))
        if not 0 < self.gamma <= 1:
            raise ValueError(f"training.gamma must be in (0, 1], got {self.gamma!r}")
        if not self.learning_rate > 0:
            raise ValueError(f"training.learning_rate must be > 0, got {self.learning_rate!r}")
        if self.a_p <= 0:
            raise ValueError(f"training.a_p must be > 0, got {self.a_p!r}")
        check_choice("training.state_input", self.state_input, STATE_INPUTS)
        check_choice("training.policy_head", self.policy_head, POLICY_HEADS)
        if not self.concentration_gain_final > 0:
            raise ValueError(f"training.concentration_gain_final must be > 0, got "
                             f"{self.concentration_gain_final!r}")
        if self.concentration_gain_final != 1.0 and self.policy_head != "von_mises":
            raise ValueError("training.concentration_gain_final applies to policy_head: "
                             f"von_mises only; with policy_head {self.policy_head!r} set "
                             f"it to 1 (got {self.concentration_gain_final!r})")
        for name in ("entropy_weight", "value_loss_weight", "grad_clip"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"training.{name} must be >= 0, got {getattr(self, name)!r}")
        if not self.policy_loss_weight > 0:
            raise ValueError(f"training.policy_loss_weight must be > 0, got "
                             f"{self.policy_loss_weight!r}")
        if not self.reward_scale > 0:
            raise ValueError(f"training.reward_scale must be > 0, got {self.reward_scale!r}")
        if not 0 <= self.gae_lambda <= 1:
            raise ValueError(f"training.gae_lambda must be in [0, 1], got {self.gae_lambda!r}")
        if self.learning_rate_final is not None and not self.learning_rate_final >= 0:
            raise ValueError(f"training.learning_rate_final must be >= 0, got "
                             f"{self.learning_rate_final!r}")
        if self.entropy_weight_final is not None and not self.entropy_weight_final >= 0:
            raise ValueError(f"training.entropy_weight_final must be >= 0, got "
                             f"{self.entropy_weight_final!r}")
        if self.entropy_target is not None and not self.entropy_target > 0:
            raise ValueError(f"training.entropy_target must be > 0 (nats) or null, got "
                             f"{self.entropy_target!r}")
        if not self.entropy_target_final >= 0:
            raise ValueError(f"training.entropy_target_final must be >= 0, got "
                             f"{self.entropy_target_final!r}")
        if not self.entropy_adapt_rate > 0:
            raise ValueError(f"training.entropy_adapt_rate must be > 0, got "
                             f"{self.entropy_adapt_rate!r}")
        for name in ("anneal_episodes", "entropy_anneal_episodes", "pilot_episodes"):
            v = getattr(self, name)
            if v is None:
                continue
            if not 1 <= v <= self.episodes:
                raise ValueError(f"training.{name} must be an integer in [1, "
                                 f"training.episodes = {self.episodes}], got {v!r}")
            object.__setattr__(self, name, int(v))
        if self.eval_every_steps is not None:
            if self.eval_every_steps < 1:
                raise ValueError(f"training.eval_every_steps must be a positive integer or "
                                 f"null, got {self.eval_every_steps!r}")
            object.__setattr__(self, "eval_every_steps", int(self.eval_every_steps))
        if self.wall_budget_s is not None:
            if not self.wall_budget_s > 0:
                raise ValueError(f"training.wall_budget_s must be > 0 (seconds) or null, got "
                                 f"{self.wall_budget_s!r}")
            if self.restarts > 1:  # whose wall time: a pilot's, the continuation's, all?
                raise ValueError("training.wall_budget_s is one run's wall time: it does not "
                                 f"combine with training.restarts > 1 (got {self.restarts})")
        if int(self.hidden[0]) < 1 or len(self.hidden) != 2 or int(self.hidden[1]) < 1:
            raise ValueError(f"training.hidden must be two positive layer sizes, got "
                             f"{list(self.hidden)!r}")
        object.__setattr__(self, "normalize_advantage", bool(self.normalize_advantage))
        object.__setattr__(self, "hidden", tuple(int(h) for h in self.hidden))

    @property
    def anneal_until(self) -> int:
        """Episode at which the learning-rate schedule reaches its final value."""
        return self.anneal_episodes or self.episodes

    @property
    def entropy_anneal_until(self) -> int:
        """Episode at which the entropy-weight schedule reaches its final value."""
        return self.entropy_anneal_episodes or self.anneal_until

    @property
    def pilot_until(self) -> int:
        """Episode at which the pilots of ``restarts`` are scored and one is chosen."""
        return self.pilot_episodes or self.episodes

    @classmethod
    def from_dict(cls, d: dict[str, Any] | None) -> TrainingParams:
        return _from_dict(cls, d, "training")

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        out["hidden"] = list(self.hidden)
        for name, default in TRAINING_SILENT_DEFAULTS.items():
            if out[name] == default:
                del out[name]
        return out


# The learner of training.algorithm by default: ours, whose runs' paths carry no learner key.
# The learners are those of sabp.learners.LEARNERS (docs/workflow.md, "Learners").
DEFAULT_ALGORITHM = "a2c"


@dataclass(frozen=True)
class SB3Params:
    """stable-baselines3 learners (training.sb3); None: the value of ours (TrainingParams) or,
    where ours has none, SB3's default for the algorithm (sabp.sb3, docs/workflow.md). A
    setting that the algorithm's constructor does not take is not passed (PPO's batch_size
    to A2C)."""

    total_timesteps: int | None = None  # decision steps; None: those of our A2C's run
    n_envs: int = 10
    n_steps: int | None = None  # per env and update; None: SB3's (A2C 5, PPO 2048)
    learning_rate: float | None = None  # None: training.learning_rate
    ent_coef: float | None = None  # None: training.entropy_weight (constant)
    vf_coef: float | None = None  # None: training.value_loss_weight
    max_grad_norm: float | None = None  # None: training.grad_clip (0: no clipping)
    gae_lambda: float | None = None  # None: training.gae_lambda
    normalize_advantage: bool | None = None  # None: SB3's (A2C False, PPO True)
    use_rms_prop: bool = False  # A2C: False = Adam, as ours (SB3's own default is RMSprop)
    batch_size: int = 64  # PPO
    n_epochs: int = 10  # PPO
    clip_range: float = 0.2  # PPO
    # "ours": unset values are ours (above); "sb3": SB3's documented defaults for the
    # algorithm, i.e. only the values set here (not None) are passed, with our network
    defaults: str = "ours"

    def __post_init__(self) -> None:
        check_field_types(self, "training.sb3")
        check_choice("training.sb3.defaults", self.defaults, SB3_DEFAULTS_MODES)
        for name in ("total_timesteps", "n_envs", "n_steps", "batch_size", "n_epochs"):
            v = getattr(self, name)
            if v is None:
                continue
            if v < 1:
                raise ValueError(f"training.sb3.{name} must be a positive integer, got {v!r}")
            object.__setattr__(self, name, int(v))
        for name in ("learning_rate", "clip_range"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise ValueError(f"training.sb3.{name} must be > 0, got {v!r}")
        for name in ("ent_coef", "vf_coef", "max_grad_norm"):
            v = getattr(self, name)
            if v is not None and not v >= 0:
                raise ValueError(f"training.sb3.{name} must be >= 0, got {v!r}")
        if self.gae_lambda is not None and not 0 <= self.gae_lambda <= 1:
            raise ValueError(f"training.sb3.gae_lambda must be in [0, 1], got "
                             f"{self.gae_lambda!r}")

    @classmethod
    def from_dict(cls, d: dict[str, Any] | None) -> SB3Params:
        return _from_dict(cls, d, "training.sb3")

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        for name, default in SB3_SILENT_DEFAULTS.items():
            if out[name] == default:
                del out[name]
        return out


def check_field_types(params: Any, section: str) -> None:
    """The type of every field of a params dataclass, from its annotation, checked once for
    all of them (bounds and choices are each ``__post_init__``'s): a number (``float``,
    ``int``) is a finite int or float and not a bool (NaN passes every ``<= 0`` test, so it
    is stopped here; no field gives infinity a meaning, Pe is not one of them), an ``int``
    is whole, a pair (``tuple[float, float]``) has two such numbers, a ``bool`` is true or
    false, a ``str`` a string; ``X | None`` also takes None (a setting that is off)."""
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        kind = str(f.type)
        optional = kind.endswith(" | None")
        kind = kind.removesuffix(" | None")
        if value is None and optional:
            continue
        name = f"{section}.{f.name}"
        if kind.startswith("tuple["):
            items = kind[len("tuple["):-1].split(", ")
            if (not isinstance(value, (tuple, list)) or len(value) != len(items)
                    or not all(_is_number(v, item) for v, item in zip(value, items, strict=True))):
                raise ValueError(f"{name} must be {len(items)} finite "
                                 f"{'integers' if items[0] == 'int' else 'numbers'}, "
                                 f"got {value!r}")
        elif kind in ("float", "int"):
            if not _is_number(value, "float"):
                raise ValueError(f"{name} must be a finite number, got {value!r}")
            if not _is_number(value, kind):
                raise ValueError(f"{name} must be a whole number, got {value!r}")
        elif kind == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{name} must be true or false, got {value!r}")
        elif kind == "str" and not isinstance(value, str):
            raise ValueError(f"{name} must be a string, got {value!r}")


def _is_number(value: Any, kind: str) -> bool:
    """``value`` is a finite number (not a bool), and whole when ``kind`` is "int"."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (int, float, np.integer, np.floating)):
        return False
    return math.isfinite(value) and (kind != "int" or int(value) == value)


def _from_dict(cls, d: dict[str, Any] | None, section: str):
    d = dict(d or {})
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(d) - names)
    if unknown:
        raise ValueError(f"unknown key(s) in {section}: {unknown}; known: {sorted(names)}")
    for k in ("start", "goal", "hidden"):
        if k in d:
            d[k] = tuple(d[k])
    return cls(**d)


def parse_pe(value: Any, name: str = "Peclet number") -> float:
    """Peclet number from config or the command line: a positive number or 'inf' (no noise).

    NaN and anything that is not a number are rejected; ``name`` (the key or option) is named
    in the message.
    """
    if isinstance(value, str) and value.strip().lower() in ("inf", "infinity", "none"):
        return math.inf
    try:
        pe = float(value)
    except (TypeError, ValueError):
        pe = math.nan
    if not pe > 0:  # NaN too
        raise ValueError(f"{name} must be a number > 0 or 'inf', got {value!r}")
    return pe


def omega_rad(omega_key: float) -> float:
    """omega in rad per time unit from its key (units of pi: configs, paths, seeds, tables)."""
    return float(omega_key) * math.pi


def omega_key(omega_in_rad: float) -> float:
    """omega's key (units of pi) from rad per time unit, at the key's precision (format_key),
    so that the key of omega_rad(1) is 1, not 0.9999999999999999."""
    return float(format_key(float(omega_in_rad) / math.pi))


def format_key(value: float) -> str:
    """Canonical text of a grid value for paths and seeds: 1 -> '1', 0.5 -> '0.5', inf -> 'inf'."""
    value = float(value)
    if math.isinf(value):
        return "inf"
    text = repr(round(value, 10))
    if text.endswith(".0"):
        text = text[:-2]
    return text
