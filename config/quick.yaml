# The whole pipeline and every figure in a few minutes on 2 cores: a short training budget,
# 8 radii, 500 trajectories per radius, one seed. Shapes of the curves, not the paper's numbers.
physics: {}
training: {episodes: 300, trajectories_per_episode: 10, checkpoint_every: 100}
rollout: {trajectories: 500, n_paths: 5, root_seed: 0}
metrics: {bins: 201, t_min: auto, t_max: 20.0}
astar:
  resolution: {spacing: 1.0, n_headings: 16, steps_per_edge: 4}
  goal: target
plots:
  settings: {dpi: 100, hist_radii: [2.0, 3.0]}
studies:
  trajectories: {omega: [0.5, 1, 2], pe_train: [inf], pe_sim: [inf], a_p: [1.0], seeds: [0]}
  sorting:
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf, 100, 10]
    a_p: &radii [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0]
    seeds: [0]
  noisy_training:
    omega: [1]
    pe_train: [inf, 1e3, 100]
    pe_sim: [100]
    a_p: *radii
    seeds: [0]
    dense: {pe_train: [inf, 1e3, 300, 100], a_p: [1.0]}
  static: {omega: [0, 1], pe_train: [inf], pe_sim: [inf], a_p: *radii, seeds: [0]}
  omega_scan: {omega: [0, 0.5, 1, 2], pe_train: [inf], pe_sim: [inf], a_p: *radii, seeds: [0]}
  stokes_sorting:
    omega: [1]
    pe_train: [inf]
    pe_sim: [100, 10]
    a_p: *radii
    seeds: [0]
    noise_scaling: stokes
