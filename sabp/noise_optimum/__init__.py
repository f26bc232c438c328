"""The optimum of the noisy training MDP: stochastic dynamic programming (docs/noise_optimum.md).

A* (``sabp.astar``) is the optimum of the noise-free problem. With heading noise the state of
the particle is (x, y, t, psi): psi, the Ornstein-Uhlenbeck fluctuation of the heading, is part
of the physics' state (``sabp.physics.advance_particles``) but not of the learner's input. This
module solves the training MDP (64 headings, Delta t, rewards -Delta t per decision, +100 in the
target disc, -100 R_g on leaving the box or at T_max, gamma) by backward induction over the
``max_decisions`` decisions of an episode (T_max is exact: a finite horizon) on a grid:

- (x, y): nodes of spacing h over the box, values interpolated bilinearly between them
  (semi-Lagrangian); the target is tested on the segment of each step, exactly, so h may
  exceed the target radius;
- the barrier's phase: one node per decision over a period when a period is a whole number
  of decisions (40 at w = pi: exact), else ``phase_nodes`` nodes (nearest);
- psi: ``psi_nodes`` nodes of a Rouwenhorst chain of its OU update over Delta t (the chain has
  the OU's conditional mean, stationary variance and autocorrelation at every lag exactly;
  a Gauss-Hermite grid with interpolated transitions does not: see the docs);
- transitions: the project's integrator (``Integrator``, its substeps and drift), run once
  per (node, phase) at ``fit_headings`` headings, its end point expanded in ``harmonics``
  Fourier harmonics of the heading (the end point is smooth in it); within a decision the
  heading is theta + c psi with c psi the conditional mean of psi over the step, and psi's
  fluctuation inside the step (``within_step``) scatters the end point laterally (on
  Gauss-Hermite points), correlated with the next psi (to first order, through fields of
  covariance-weighted values), and shortens the step.

Two controllers: ``observe_psi`` (the optimum when psi is seen: an upper bound on every
policy of (x, y, t)) and ``qmdp`` (psi not seen: the action that maximises the optimal Q
averaged over psi's unconditional law at that decision; an achievable policy of (x, y, t),
so its simulated performance is a lower bound on the best such policy). ``DPPolicy`` runs
either in the simulation stage (``sabp.rollout.simulate``) by one-step lookahead with the
real integrator from the particle's exact state; ``HeadingSequencePolicy`` replays A*'s
headings open loop.

The package's modules, from the bottom up: ``settings`` (NoiseOptimumSettings, the controllers,
the constants shared with the training MDP), ``psi`` (psi's Markov chain), ``transitions``
(the barrier's phase, the grid, the fitted transitions), ``dp`` (``solve``, ``NoiseOptimum``),
``controllers`` (``DPPolicy``, ``HeadingSequencePolicy``, ``simulate_training_mdp``) and
``tables`` (results/tables/noise_optimum.csv, claim6_dp.csv). This face hands their names on.
"""

from sabp.noise_optimum.controllers import *  # noqa: F403
from sabp.noise_optimum.dp import *  # noqa: F403
from sabp.noise_optimum.psi import *  # noqa: F403
from sabp.noise_optimum.settings import *  # noqa: F403
from sabp.noise_optimum.tables import *  # noqa: F403
from sabp.noise_optimum.transitions import *  # noqa: F403
