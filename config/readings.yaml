# The readings study (docs/results.md, "Readings"): every claim of claims.csv decided under
# each reading of the paper that can change it. A reading is a cell of parameter axes
# (`cells`, {} = the default config's settings), chosen rather than the full product:
#   noise_reading (docs/physics.md, decision 9): rescaled (the default), paper, paper_rates.
#     It acts only through the noise, so it is varied where there is noise: the sorting
#     study's Pe_sim = 100 and 10 (claims 5a-b) and the noisy trainings (claims 6-7).
#   state_input (decision 6): the default xy_phase_goal, and xy_phase (no direction to G,
#     the paper's MDP) with the entropy weight 1e-2 -> 0 over the first 20,000 of 60,000
#     episodes, the setting that reached A*'s time in 8 of 8 screen seeds at w = pi
#     (docs/physics.md, "Without the goal direction at w = pi"; at 40,000 episodes one of the
#     study's 10 noise-free runs missed the bar, still improving at its end). It is the hypothesis of
#     claims 6-7 (a policy without feedback correction), so it is varied under the rescaled
#     and the paper noise readings.
#   barrier_strength (lambda, decision 2): 0.607 (the default), 0.0607 (the paper's literal
#     6 pi eta d^2 v0 / U0 = 1) and 0.006 (the paper's own example in real units). It
#     changes every claim; the noise-free claims 1-4 and 8 and the simulation-noise claims
#     5a-b are decided at each lambda (sorting and static), under the default noise reading
#     and learner.
#   The paper noise reading at lambda = 0.0607 and 0.006 (cells LP, LP2): the readings that
#     reproduce claims 5a-b, 7b-c (paper) and 8b-c (weak lambda) together, for claims 5-7.
#   The other two noise readings at lambda = 0.0607 (cells L1 and LQ in noisy_training, LQ in
#     sorting): whether claim 7 at the weak barrier (which LP reproduces) needs the paper's
#     noise or comes from the weak barrier alone.
# Claims 1-4 and 8 do not depend on the noise reading (no noise), and claims 2 and 8 depend
# on the learner only through whether it reaches A*'s path (optimality.csv says so).
# 5 seeds (verdicts of 1 or 2 of 3 in session 9's 3 seeds sat within the seeds' spread).
# 2,000 trajectories per radius (the default has 10,000; the baseline cell {} measures what
# that changes). Run: snakemake --cores 2 --configfile config/readings.yaml
physics: {}
training: {}      # the default learner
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
      - {noise_reading: paper_rates}
      - {state_input: xy_phase, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000}
      - {state_input: xy_phase, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, noise_reading: paper}
      - {barrier_strength: 0.0607}
      - {barrier_strength: 0.006}
      - {barrier_strength: 0.0607, noise_reading: paper}
      - {barrier_strength: 0.006, noise_reading: paper}
      - {barrier_strength: 0.0607, noise_reading: paper_rates}
  noisy_training:         # claims 6-7 (Fig. 5b-d)
    omega: [1]
    pe_train: [inf, 1.0e+4, 1.0e+3, 100]
    pe_sim: [100]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    dense:                # Fig. 5d at a_p = 1: 500 beside the ladder (below and above 500)
      pe_train: [500]
      a_p: [1.0]
    cells:
      - {}
      - {noise_reading: paper}
      - {noise_reading: paper_rates}
      - {state_input: xy_phase, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000}
      - {state_input: xy_phase, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, noise_reading: paper}
      - {barrier_strength: 0.0607, noise_reading: paper}
      - {barrier_strength: 0.006, noise_reading: paper}
      - {barrier_strength: 0.0607}
      - {barrier_strength: 0.0607, noise_reading: paper_rates}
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
