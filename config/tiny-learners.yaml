# For the tests: the learners study with every learner in seconds (meaningless numbers).
physics: {substeps: 2, decision_dt: 0.1, t_max: 4.0}
training:
  episodes: 20
  trajectories_per_episode: 4
  checkpoint_every: 10
  hidden: [16, 16]
  eval_every_steps: 200  # progress rows for the learners figure
  # SB3's budget: our A2C's decision steps (total_timesteps null); short rollouts, so that
  # both update several times in it
  sb3: {n_envs: 4, n_steps: 16, batch_size: 32, n_epochs: 2}
rollout: {trajectories: 20, n_paths: 2, root_seed: 0}
metrics: {bins: 21, t_min: auto, t_max: 4.0}
astar:
  resolution: {spacing: 2.0, n_headings: 8, steps_per_edge: 10}
  goal: target
plots:
  settings: {dpi: 40}
studies:
  learners:
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: [1.0]
    seeds: [0]
    algorithm: [a2c, sb3_a2c, sb3_ppo]
