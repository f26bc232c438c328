# The learner's acceptance run (docs/physics.md, "The learner"): every training the paper's
# claims rest on, five seeds, without the size sweeps (one radius, a_p = 1):
#   snakemake --cores 2 --configfile config/learner.yaml
# results/tables/optimality.csv (T_DRL / T_A*, `converged`) covers the noise-free runs, the
# training logs the noisy ones (success rate), results/figures/training_curves.png all.
# The paper's learner instead: --configfile config/learner.yaml config/paper-a2c.yaml (one
# --configfile with both files: a second --configfile flag would replace the first).
physics: {}
training:      # the default learner: TrainingParams' defaults with config/config.yaml's restarts
  restarts: 3
  pilot_episodes: 5000
rollout: {trajectories: 1000, n_paths: 5, root_seed: 0}
metrics: {bins: 201, t_min: auto, t_max: 20.0}
astar:
  resolution: {spacing: 0.25, steps_per_edge: 1}
  goal: target
plots:
  settings: {dpi: 120, hist_radii: [1.0]}
studies:
  trajectories: {omega: [0.5, 1, 2, 4], pe_train: [inf], pe_sim: [inf], a_p: [1.0],
                 seeds: [0, 1, 2, 3, 4]}
  static: {omega: [0], pe_train: [inf], pe_sim: [inf], a_p: [1.0], seeds: [0, 1, 2, 3, 4]}
  noisy_training: {omega: [1], pe_train: [1.0e+4, 1.0e+3, 100], pe_sim: [100], a_p: [1.0],
                   seeds: [0, 1, 2, 3, 4]}
