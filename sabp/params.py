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
from sabp.checks import check_field_types, check_settings, setting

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
    """The environment: barrier, particle, domain, decision clock and action set. Each field's
    description, bounds and choices are its ``setting`` (sabp.checks), from which the config's
    schema section ``physics`` is generated (``python -m sabp schema`` prints it)."""

    v0: float = setting(25.0, "self-propulsion speed (decision 1: 25, so that S to G takes 2 "
                        "time units)", gt=0)
    U0: float = setting(1.0, "barrier height, the energy unit (0 switches the barrier off)",
                        ge=0)
    friction_ratio: float = setting(
        0.1, "6 pi eta d^2 v0 / U0; the translational friction is friction_ratio a_p; sets "
        "lambda with U0 (decision 2)", gt=0)
    r_orbit: float = setting(10.0, "distance of the barrier's peak from the origin, |x_c|",
                             ge=0)
    cutoff_radius: float = setting(
        20.0, "R_c: the barrier is zero beyond this distance from its peak", gt=0)
    sigma: float = setting(10.0, "width of the barrier (R_c / 2 in the paper)", gt=0)
    # left out of to_dict() at its default (SILENT_DEFAULTS)
    barrier_shape: str = setting(
        DEFAULT_BARRIER_SHAPE, "the barrier's profile U / U0 at z = r^2 / (2 sigma^2) "
        "(sabp.barrier; docs/physics.md, \"Barrier shapes\"): gaussian, exp(-z) (the paper's, "
        "the default) or lorentzian, 1 / (1 + z) (ours, not the paper's; the same curvature "
        "at the peak)", choices=BARRIER_SHAPES)
    alpha: float = setting(
        1.0, "realignment rate of the heading fluctuation psi (per the paper's unit d / v0 "
        "under noise_reading paper_rates, the default; per our time unit under rescaled and "
        "paper)", gt=0)
    start: tuple[float, float] = setting((-25.0, 0.0), "S, the start position (x, y)")
    goal: tuple[float, float] = setting((25.0, 0.0), "G, the centre of the target disc (x, y)")
    wall_x: float = setting(
        25.0, "x of the absorbing wall whose arrival time and height are T_w and Y_w")
    box_half_width: float = setting(
        26.0, "L: an episode ends when |x| or |y| exceeds it (decision 3)", gt=0)
    t_max: float = setting(20.0, "time limit of an episode and of a rollout", gt=0)
    decision_dt: float = setting(0.05, "Delta t, time between two decisions of the policy",
                                 gt=0)
    substeps: int = setting(50, "Euler substeps per decision (delta t = Delta t / substeps)",
                            ge=1)
    target_radius_factor: float = setting(0.5, "target disc radius as a fraction of a_p", gt=0)
    heading_noise: str = setting(
        "persistent", "persistent (psi carries over between decisions) or reset (psi = 0 at "
        "each decision, the paper's literal reading; decision 8)", choices=HEADING_NOISE_MODES)
    # not in the config's physics section: a study sets it (sabp.config.PER_STUDY_FIELDS)
    noise_scaling: str = setting(
        "fixed", "rotational-noise scaling of the rollouts (training is never affected): "
        "fixed or stokes (Pe grows as a_p^3); set per study (studies.<name>.noise_scaling)",
        choices=NOISE_SCALINGS)
    noise_reading: str = setting(
        DEFAULT_NOISE_READING, "the unit of Pe and alpha (docs/physics.md, decision 9): "
        "paper_rates (both per the paper's unit d / v0, as its definitions say: D_R = v0 / Pe "
        "and alpha v0 per our time unit; the default), paper (D_R = v0 / Pe, alpha as given) or "
        "rescaled (both per our time unit: D_R = 1 / Pe)", choices=NOISE_READINGS)
    n_actions: int = setting(64, "number of discrete headings l", ge=2)
    action_set: str = setting(
        "full_circle", "full_circle (l headings over 2 pi) or half_circle (the paper's literal "
        "m pi / l, m = 0..l; decision 4)", choices=ACTION_SETS)

    def __post_init__(self) -> None:
        check_field_types(self, "physics")
        check_settings(self, "physics")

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
    """The A2C learner (docs/physics.md, decision 5 for the hyperparameter reading). Each
    field's description, bounds and choices are its ``setting`` (sabp.checks), from which the
    config's schema section ``training`` is generated (``python -m sabp schema``)."""

    episodes: int = setting(20000, "training episodes (the paper: 20,000)", ge=1)
    trajectories_per_episode: int = setting(
        10, "trajectories N per episode, one update each episode", ge=1)
    gamma: float = setting(0.99, "discount factor, in (0, 1]", gt=0, le=1)
    # Defaults: the learner of docs/physics.md, "The learner" (the paper's own
    # setting is config/paper-a2c.yaml: learning rate 1e-3 and entropy weight 1e-3, both
    # constant, state input xyt).
    learning_rate: float = setting(
        3e-3, "Adam's learning rate at episode 0 (linearly to learning_rate_final)", gt=0)
    policy_loss_weight: float = setting(1.0, "weight of the policy loss", gt=0)
    value_loss_weight: float = setting(0.5, "weight of the critic's loss", ge=0)
    entropy_weight: float = setting(
        1e-3, "entropy weight at episode 0 (xi of Appendix A, decision 5), linearly to "
        "entropy_weight_final", ge=0)
    reward_scale: float = setting(0.01, "rewards are multiplied by this before learning", gt=0)
    hidden: tuple[int, int] = setting((64, 64), "sizes of the two hidden tanh layers", ge=1)
    a_p: float = setting(1.0, "radius of the training particle", gt=0)
    checkpoint_every: int = setting(
        500, "episodes between two checkpoints (a killed training resumes from the last)", ge=1)
    keep_checkpoints: int = setting(3, "checkpoints kept on disk", ge=1)
    grad_clip: float = setting(1.0, "global gradient norm clipped to this (0: no clipping)",
                               ge=0)
    state_input: str = setting(
        "xy_phase_goal", "network input (decision 6): xyt (Appendix A), xy (Sec. Methods), "
        "xyt_phase and xy_phase add the barrier's phase (cos wt, sin wt); xy_phase drops the "
        "clock; xy_phase_goal (the default) adds the unit vector towards G",
        choices=STATE_INPUTS)
    policy_head: str = setting(
        "von_mises", "our A2C's policy head: softmax (one free logit per heading) or von_mises "
        "(two outputs a, b; logit of heading theta_k = a cos theta_k + b sin theta_k, a "
        "discretised von Mises distribution over the headings); the stable-baselines3 learners "
        "keep their own head", choices=POLICY_HEADS)
    concentration_gain_final: float = setting(
        30.0, "von_mises only: the head's logits are multiplied by a gain (inverse "
        "temperature) that goes geometrically from 1 at episode 0 to this value at "
        "anneal_episodes; 1 = no schedule", gt=0)
    gae_lambda: float = setting(
        1.0, "GAE lambda of the advantage; 1 = the paper's Monte-Carlo G_t - V", ge=0, le=1)
    normalize_advantage: bool = setting(
        False, "scale the policy's advantages to mean 0, std 1 in each episode's batch")
    learning_rate_final: float | None = setting(
        0.0, "learning rate reached linearly at anneal_episodes (null = constant)", ge=0)
    entropy_weight_final: float | None = setting(
        0.0, "entropy weight reached linearly at entropy_anneal_episodes (null = constant)",
        ge=0)
    anneal_episodes: int | None = setting(
        None, "episode at which the learning rate reaches its final value (null = the last)",
        ge=1)
    entropy_anneal_episodes: int | None = setting(
        None, "episode at which the entropy weight reaches its final value (null = "
        "anneal_episodes)", ge=1)
    entropy_target: float | None = setting(
        None, "nats; when set, the entropy weight adapts each episode so that the batch's mean "
        "policy entropy follows a target, linear from this to entropy_target_final at "
        "entropy_anneal_episodes (null = the weight's linear schedule)", gt=0)
    entropy_target_final: float = setting(
        0.0, "target entropy (nats) at entropy_anneal_episodes", ge=0)
    entropy_adapt_rate: float = setting(
        0.01, "change of ln(entropy weight) per episode and nat of entropy error", gt=0)
    # Progress (every learner; docs/workflow.md, "Learners at a wall-clock budget")
    eval_every_steps: int | None = setting(
        None, "decision steps between progress rows of the log (the greedy policy's time to "
        "the target, the training wall time), every learner (null = none)", ge=1)
    wall_budget_s: float | None = setting(
        None, "training wall time (s, over resumes) at which a run stops, at its next "
        "progress row (every row without eval_every_steps; null = none)", gt=0)
    # Restarts (our A2C; docs/physics.md, "Restarts"): equal scores go to the lowest pilot
    # index; pilot 0 is the plain run
    restarts: int = setting(
        1, "our A2C: pilots K trained from seeds of the run's key, the best by its greedy "
        "policy's return in the training MDP continued to the run's episodes (1 = no "
        "restarts; docs/physics.md, \"Restarts\")", ge=1)
    pilot_episodes: int | None = setting(
        None, "episodes of each pilot before they are scored, at most episodes (null = "
        "episodes: the best of K whole runs)", ge=1)
    pilot_evaluations: int = setting(
        100, "trajectories of the training MDP (its noise) over which a pilot's greedy return "
        "is averaged (noise-free, every trajectory is the same: 1 is enough)", ge=1)

    def __post_init__(self) -> None:
        check_field_types(self, "training")
        # before the fields' own bounds, so that a value below 1 is named with its whole range
        for name in ("anneal_episodes", "entropy_anneal_episodes", "pilot_episodes"):
            v = getattr(self, name)
            if v is not None and not 1 <= v <= self.episodes:
                raise ValueError(f"training.{name} must be an integer in [1, "
                                 f"training.episodes = {self.episodes}], got {v!r}")
        check_settings(self, "training")
        if self.concentration_gain_final != 1.0 and self.policy_head != "von_mises":
            raise ValueError("training.concentration_gain_final applies to policy_head: "
                             f"von_mises only; with policy_head {self.policy_head!r} set "
                             f"it to 1 (got {self.concentration_gain_final!r})")
        if self.wall_budget_s is not None and self.restarts > 1:
            # whose wall time would it be: a pilot's, the continuation's, all?
            raise ValueError("training.wall_budget_s is one run's wall time: it does not "
                             f"combine with training.restarts > 1 (got {self.restarts})")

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
    to A2C). Each field's description and bounds are its ``setting`` (sabp.checks), from
    which the config's schema section ``training.sb3`` is generated."""

    total_timesteps: int | None = setting(
        None, "decision steps per run (null = those of our A2C's run, same keys)", ge=1)
    n_envs: int = setting(10, "parallel sub-environments", ge=1)
    n_steps: int | None = setting(
        None, "steps per sub-environment and update (null = SB3's, A2C 5, PPO 2048)", ge=1)
    learning_rate: float | None = setting(None, "learning rate; null: training.learning_rate",
                                         gt=0)
    ent_coef: float | None = setting(
        None, "entropy coefficient (null: training.entropy_weight, constant)", ge=0)
    vf_coef: float | None = setting(
        None, "value-loss coefficient (null: training.value_loss_weight)", ge=0)
    max_grad_norm: float | None = setting(
        None, "gradient clipping (null: training.grad_clip; 0: none)", ge=0)
    gae_lambda: float | None = setting(None, "GAE lambda (null = training.gae_lambda)", ge=0,
                                       le=1)
    normalize_advantage: bool | None = setting(
        None, "normalise the advantages; null: SB3's default (A2C false, PPO true)")
    use_rms_prop: bool = setting(
        False, "A2C: RMSprop (SB3's default) instead of Adam (false: Adam, as ours)")
    batch_size: int = setting(64, "PPO's minibatch", ge=1)
    n_epochs: int = setting(10, "PPO's epochs per update", ge=1)
    clip_range: float = setting(0.2, "PPO's clip range", gt=0)
    defaults: str = setting(
        "ours", "what an unset value is: ours (training.*) or sb3 (SB3's documented defaults "
        "for the algorithm; only the values set here are passed, with our network)",
        choices=SB3_DEFAULTS_MODES)

    def __post_init__(self) -> None:
        check_field_types(self, "training.sb3")
        check_settings(self, "training.sb3")

    @classmethod
    def from_dict(cls, d: dict[str, Any] | None) -> SB3Params:
        return _from_dict(cls, d, "training.sb3")

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        for name, default in SB3_SILENT_DEFAULTS.items():
            if out[name] == default:
                del out[name]
        return out


def _from_dict(cls, d: dict[str, Any] | None, section: str):
    d = dict(d or {})
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(d) - names)
    if unknown:
        raise ValueError(f"unknown key(s) in {section}: {unknown}; known: {sorted(names)}")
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
