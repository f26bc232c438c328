# The paper's full reproduction (the default config). omega in units of pi (1 = pi);
# Pe values are numbers or "inf". Jobs shared by studies run once. See docs/workflow.md.
physics: {}            # sabp.params.PhysicsParams defaults (docs/physics.md)

training:                 # the default learner (docs/physics.md, "The learner");
  episodes: 20000         # the paper's own setting: --configfile config/paper-a2c.yaml
  trajectories_per_episode: 10
  gamma: 0.99
  learning_rate: 3.0e-3   # linearly to learning_rate_final at the last episode
  grad_clip: 1.0          # the gradient's global norm is clipped to this (0: no clipping)
  learning_rate_final: 0.0
  entropy_weight: 1.0e-3  # linearly to entropy_weight_final
  entropy_weight_final: 0.0
  value_loss_weight: 0.5
  state_input: xy_phase_goal  # (x, y, cos wt, sin wt, direction to G): decision 6
  policy_head: von_mises  # logits kappa cos(theta - mu) over the 64 headings
  concentration_gain_final: 30.0  # the logits' gain, geometric from 1 over the episodes
  restarts: 3             # three pilots of 5,000 episodes, the one with the best greedy
  pilot_episodes: 5000    # return continued to 20,000 (docs/physics.md, "Restarts")
  a_p: 1.0

rollout:
  trajectories: 10000     # per radius
  n_paths: 20             # sampled noise-free paths per trained run, beside the greedy one
  root_seed: 0

metrics:
  bins: 201
  t_min: auto             # the smallest mean wall-arrival time over the radii (1.98 in the paper)
  t_max: 20.0

astar:
  resolution: {spacing: 0.25, steps_per_edge: 1}
  goal: target

plots:
  settings: {dpi: 150, context: paper, style: ticks, palette: colorblind, font_scale: 1.0,
             hist_radii: [2.0, 3.0]}

studies:
  trajectories:           # Fig. 3
    omega: [0.5, 1, 2, 4]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: [1.0]
    seeds: [0, 1, 2]
  sorting:                # Fig. 4, Fig. 5a
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf, 100, 10]
    a_p: &radii [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3, 2.4, 2.5, 2.6, 2.7, 2.8, 2.9, 3.0, 3.1, 3.2, 3.3, 3.4, 3.5, 3.6, 3.7, 3.8, 3.9, 4.0, 4.1, 4.2, 4.3, 4.4, 4.5, 4.6, 4.7, 4.8, 4.9, 5.0]
    seeds: [0, 1, 2]
  noisy_training:         # Fig. 5b-d
    omega: [1]
    pe_train: [inf, 1.0e+4, 1.0e+3, 100]
    pe_sim: [100]
    a_p: *radii
    seeds: [0, 1, 2]
    dense:                # Fig. 5d: sigma_Y and <T_w> at a_p = 1 against 1/Pe_train
      pe_train: [inf, 1.0e+4, 5000, 2000, 1000, 500, 200, 100]
      a_p: [1.0]
  static:                 # Fig. 6, Appendix B
    omega: [0, 1]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: *radii
    seeds: [0, 1, 2]
  omega_scan:             # beyond the paper: mean ESM against omega
    omega: [0, 0.25, 0.5, 1, 2, 4]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: *radii
    seeds: [0, 1, 2]
  stokes_sorting:         # beyond the paper: D_R ~ 1/a_p^3 in the rollouts only
    omega: [1]
    pe_train: [inf]
    pe_sim: [100, 10]
    a_p: *radii
    seeds: [0, 1, 2]
    noise_scaling: stokes
