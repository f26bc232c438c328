# The readings study (docs/results.md, "Readings"): every claim of claims.csv decided under
# each reading of the paper that can change it. A reading is a cell of parameter axes
# (`cells`, {} = the default config's settings), chosen rather than the full product:
#   noise_reading (docs/physics.md, decision 9): paper_rates (the default: the paper's
#     Pe = v0 / (D_R d) and alpha = 1 per d / v0, both converted to our clock), paper (Pe
#     converted, alpha as given) and rescaled (both read in our unit). It acts only through
#     the noise, so it is varied where there is noise: the sorting study's Pe_sim = 100 and 10
#     (claims 5a-b) and the noisy trainings (claims 6-7).
#   heading_noise: reset (decision 8: the literal e(t) <- e_pref at every decision, l.163)
#     under the paper noise, beside the default persistent psi.
#   state_input (decision 6): the default xy_phase_goal, and xy_phase (no direction to G,
#     the paper's MDP) with the entropy weight 1e-2 -> 0 over the first 20,000 of 60,000
#     episodes (docs/physics.md, "Without the goal direction at w = pi"), the better of two
#     whole runs by their own greedy return (pilot_episodes = episodes: a pilot's return
#     early in the run does not predict this learner's route; docs/physics.md, "Restarts"),
#     under the default and the paper noise readings: the hypothesis of claims 6-7 (a policy
#     without feedback correction).
#   barrier_strength (lambda, decision 2): 0.607 (the default), 0.0607 (the paper's literal
#     6 pi eta d^2 v0 / U0 = 1) and 0.006 (one corner of the paper's parameter ranges, which
#     allow lambda from about 7e-4 to 670: d = 1 um, v0 = 200 um/s, U0 = 100 k_B T); the
#     noise-free claims 1-4 and 8 and the simulation-noise claims 5a-b are decided at each
#     lambda (sorting and static). Under the paper noise also lambda = 0.2, 0.3 and 0.4, the
#     one window where claims 2a (an interior minimum, lambda >= 0.5) and 7a (the lateral
#     spread falls with Pe_train, lambda <= 0.06) might hold together.
#   The Stokes friction law (noise_scaling: stokes, D_R ~ a_p^-3: the paper's own
#     gamma_R = 8 pi eta a_p^3, l.111) in the rollouts, under the default and the paper noise:
#     the studies stokes_sorting (claims 5a-b) and stokes_noisy_training (claims 6-7), read
#     as readings of the sorting and noisy-training claims.
# Claims 1-4 and 8 do not depend on the noise reading (no noise), and claims 2 and 8 depend
# on the learner only through whether it reaches A*'s path (optimality.csv says so).
# 5 seeds; 2,000 trajectories per radius (the default has 10,000).
# Run: snakemake --cores 2 --configfile config/readings.yaml
physics: {}
training:         # the default learner (config/config.yaml's): three pilots of 5,000 episodes
  restarts: 3
  pilot_episodes: 5000
rollout: {trajectories: 2000, n_paths: 5, root_seed: 0}
metrics: {bins: 201, t_min: auto, t_max: 20.0}
astar:
  resolution: {spacing: 0.25, steps_per_edge: 1}
  goal: target
plots:
  settings: {dpi: 150, hist_radii: [2.0, 3.0]}
studies:
  sorting:                # claims 2-5 (Fig. 4, Fig. 5a)
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf, 100, 10]
    a_p: &radii [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3, 2.4, 2.5, 2.6, 2.7, 2.8, 2.9, 3.0, 3.1, 3.2, 3.3, 3.4, 3.5, 3.6, 3.7, 3.8, 3.9, 4.0, 4.1, 4.2, 4.3, 4.4, 4.5, 4.6, 4.7, 4.8, 4.9, 5.0]
    seeds: [0, 1, 2, 3, 4]
    cells: &noise_cells
      - {}
      - {noise_reading: paper}
      - {noise_reading: rescaled}
      - {heading_noise: reset, noise_reading: paper}
      - {state_input: xy_phase, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, pilot_episodes: 60000}
      - {state_input: xy_phase, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, pilot_episodes: 60000, noise_reading: paper}
      - {barrier_strength: 0.0607}
      - {barrier_strength: 0.006}
      - {barrier_strength: 0.0607, noise_reading: paper}
      - {barrier_strength: 0.006, noise_reading: paper}
      - {barrier_strength: 0.0607, noise_reading: rescaled}
      - {barrier_strength: 0.2, noise_reading: paper}
      - {barrier_strength: 0.3, noise_reading: paper}
      - {barrier_strength: 0.4, noise_reading: paper}
  noisy_training:         # claims 6-7 (Fig. 5b-d)
    omega: [1]
    pe_train: [inf, 1.0e+4, 1.0e+3, 100]
    pe_sim: [100]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    dense:                # Fig. 5d at a_p = 1: 500 beside the ladder (below and above 500)
      pe_train: [500]
      a_p: [1.0]
    cells: *noise_cells
  static:                 # claim 8 (Fig. 6)
    omega: [0, 1]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    cells:
      - {}
      - {barrier_strength: 0.0607}
      - {barrier_strength: 0.006}
      - {barrier_strength: 0.2}
      - {barrier_strength: 0.3}
      - {barrier_strength: 0.4}
  stokes_sorting:         # claims 5a-b with D_R ~ a_p^-3 (the rollouts only; nothing trains)
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf, 100, 10]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    noise_scaling: stokes
    cells: &stokes_cells
      - {}
      - {noise_reading: paper}
  stokes_noisy_training:  # claims 6-7 with D_R ~ a_p^-3 in the rollouts (its trainings: a_p = 1)
    omega: [1]
    pe_train: [inf, 1.0e+4, 1.0e+3, 100]
    pe_sim: [100]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    noise_scaling: stokes
    dense:
      pe_train: [500]
      a_p: [1.0]
    cells: *stokes_cells
