# The learners at a wall-clock budget (docs/workflow.md, "Learners"; docs/results.md, "Beyond
# the paper"): which learner gets within the optimality bar soonest on this machine?
#   w = pi, Pe_train = inf, seeds 0-2; our A2C (the default learner), stable-baselines3's
#   A2C and PPO at their documented defaults (sb3_a2c_defaults, sb3_ppo_defaults: SB3 2.x
#   API docs, on our network) and at ours (sb3_a2c, sb3_ppo: our learning rate and its
#   schedule, entropy and value weights, clipping, Adam).
#   Budget: 5 min of training wall time per run (training.wall_budget_s, one core per run;
#   checkpoints keep it over a resume), or the run's own end: ours its 20,000 episodes, SB3
#   the decision steps of our run with the same keys (~7.2e6). Every 50,000 decision steps a
#   progress row logs the greedy T_DRL (T_A* from the astar rule) and the wall time.
#   15 runs: 32 min on the idle 2-core machine (80a1ce7; README).
# Run: snakemake --cores 2 --configfile config/learners.yaml
#   (results/figures/learners.png, results/tables/learners.csv)
physics: {}

training:
  eval_every_steps: 50000
  wall_budget_s: 300
  # SB3: total_timesteps null = the decision steps of our A2C's run of the same keys
  sb3: {n_envs: 10}

rollout:
  trajectories: 2000
  n_paths: 5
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
  learners:               # the learners figure and results/tables/learners.csv
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: [1.0]
    seeds: [0, 1, 2]
    algorithm: [a2c, sb3_a2c_defaults, sb3_ppo_defaults, sb3_a2c, sb3_ppo]
