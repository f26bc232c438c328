# For the tests: every rule and every figure in seconds (meaningless numbers).
physics: {substeps: 2, decision_dt: 0.1, t_max: 4.0}
training: {episodes: 20, trajectories_per_episode: 4, checkpoint_every: 10}
rollout: {trajectories: 20, n_paths: 2, root_seed: 0}
metrics: {bins: 21, t_min: auto, t_max: 4.0}
astar:
  resolution: {spacing: 2.0, n_headings: 8, steps_per_edge: 10}
  goal: target
plots:
  settings: {dpi: 40, hist_radii: [1.0, 2.0]}
studies:
  trajectories: {omega: [1], pe_train: [inf], pe_sim: [inf], a_p: [1.0], seeds: [0]}
  sorting: {omega: [1], pe_train: [inf], pe_sim: [inf, 100], a_p: [1.0, 2.0], seeds: [0]}
  noisy_training:
    omega: [1]
    pe_train: [inf, 100]
    pe_sim: [100]
    a_p: [1.0, 2.0]
    seeds: [0]
    dense: {pe_train: [inf, 1e3, 100], a_p: [1.0]}
  static: {omega: [0, 1], pe_train: [inf], pe_sim: [inf], a_p: [1.0, 2.0], seeds: [0]}
  omega_scan: {omega: [0, 1], pe_train: [inf], pe_sim: [inf], a_p: [1.0, 2.0], seeds: [0]}
  stokes_sorting:
    omega: [1]
    pe_train: [inf]
    pe_sim: [100]
    a_p: [1.0, 2.0]
    seeds: [0]
    noise_scaling: stokes
