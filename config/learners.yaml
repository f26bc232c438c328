# Our A2C against stable-baselines3's A2C and PPO at equal environment steps (docs/workflow.md,
# "Learners"): snakemake --configfile config/learners.yaml. Not in config/config.yaml: at
# equal steps (~7.2e6) an SB3 run took 20 min (A2C) and 74 min (PPO) on the 2-core machine
# (docs/results.md, "Beyond the paper"), so the 20 SB3 runs are about 16 CPU hours. The
# settings are those of config/config.yaml (keep them equal: the a2c runs are then the
# default config's own).
physics: {}

training:
  episodes: 20000
  trajectories_per_episode: 10
  gamma: 0.99
  learning_rate: 3.0e-3
  grad_clip: 1.0
  learning_rate_final: 0.0
  entropy_weight: 1.0e-3  # linearly to entropy_weight_final
  entropy_weight_final: 0.0
  value_loss_weight: 0.5
  state_input: xy_phase_goal  # (x, y, cos wt, sin wt, direction to G): decision 6
  policy_head: von_mises  # logits kappa cos(theta - mu) over the 64 headings
  concentration_gain_final: 30.0  # the logits' gain, geometric from 1 over the episodes
  a_p: 1.0
  # SB3: ours' gamma, reward scale, network and initial weights, learning rate (and its
  # linear schedule over the budget), entropy weight (constant), value weight; its budget is
  # the decision steps of our run with the same keys. n_steps: SB3's defaults (A2C 5, PPO 2048).
  sb3: {n_envs: 10}

rollout:
  trajectories: 10000
  n_paths: 20
  root_seed: 0

metrics:
  bins: 201
  t_min: auto
  t_max: 20.0

astar:
  resolution: {spacing: 0.25, steps_per_edge: 1}
  goal: target

plots:
  settings: {dpi: 150, context: paper, style: ticks, palette: colorblind, font_scale: 1.0}

studies:
  learners:               # the learners figure; T_DRL / T_A* in results/tables/optimality.csv
    omega: [0, 1]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: [1.0]
    seeds: [0, 1, 2, 3, 4]
    algorithm: [a2c, sb3_a2c, sb3_ppo]
