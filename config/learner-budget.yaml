# The default learner's budget (docs/experiments/learner-budget.md): the
# learner's acceptance run (config/learner.yaml: every training the claims rest on, 5 seeds,
# a_p = 1) at fewer episodes, every schedule scaled to the run's length (the learning rate,
# the entropy weight and the gain reach their final values at the last episode). Run it under
# both roundings (the second with NUMBA_CPU_NAME=generic) and read optimality.csv (noise-free:
# ratio <= 1.02, w = 0 <= 1.05) and the training logs' success over the last 1,000 episodes
# (noisy training >= 0.95) per episodes value:
#   snakemake --cores 2 --configfile config/learner-budget.yaml   # 200 trainings, ~30 min
# (measured in two parts: 1,000-5,000 in 12 min on 2 cores, 7,500-10,000 in 26 min on 1)
#   python benchmarks/learner_budget.py default=. generic=<its workdir>  # the table per budget
physics: {}
training: {}   # the plain learner (TrainingParams' defaults: one run, no pilots) at each budget
rollout: {trajectories: 1000, n_paths: 5, root_seed: 0}
metrics: {bins: 201, t_min: auto, t_max: 20.0}
astar:
  resolution: {spacing: 0.25, steps_per_edge: 1}
  goal: target
plots:
  settings: {dpi: 120, hist_radii: [1.0]}
studies:
  trajectories: {omega: [0.5, 1, 2, 4], pe_train: [inf], pe_sim: [inf], a_p: [1.0],
                 seeds: [0, 1, 2, 3, 4],
                 training: {episodes: [1000, 2500, 5000, 7500, 10000]}}
  static: {omega: [0], pe_train: [inf], pe_sim: [inf], a_p: [1.0], seeds: [0, 1, 2, 3, 4],
                 training: {episodes: [1000, 2500, 5000, 7500, 10000]}}
  noisy_training: {omega: [1], pe_train: [1.0e+4, 1.0e+3, 100], pe_sim: [100], a_p: [1.0],
                   seeds: [0, 1, 2, 3, 4],
                 training: {episodes: [1000, 2500, 5000, 7500, 10000]}}
