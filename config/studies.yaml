# Every study of the results document in one DAG (docs/results.md; docs/workflow.md, "All
# studies"): the paper grid at five seeds, the readings cells, the Stokes friction law, the
# learners' restarts on ten seeds, the w scan, the phase diagram, the noise optimum with the
# claim-6 ladder of the DP's controllers, and the learners at a wall-clock budget.
#   The default cell ({}) of each claim study is the paper grid (config/config.yaml's studies,
#   10,000 trajectories per radius); every other cell is a reading of the paper
#   (config/readings.yaml's comments say what each stands for), 2,000 trajectories per radius.
#   The noise-free runs of the learner without the goal direction (X, and PX under the paper
#   noise reading: the same settings, other random streams) on ten seeds in the sorting study:
#   docs/physics.md, "Restarts".
#   Jobs that two studies share run once; a rollout group that two list is simulated at the
#   larger count.
# Run: snakemake --cores 2 --configfile config/studies.yaml
# (a rerun resumes; the provenance section of the results document, docs/results.md, gives
# the jobs' time per study)
physics: {}

training:                 # the default learner (config/config.yaml's)
  episodes: 20000
  trajectories_per_episode: 10
  gamma: 0.99
  learning_rate: 3.0e-3
  grad_clip: 1.0
  learning_rate_final: 0.0
  entropy_weight: 1.0e-3
  entropy_weight_final: 0.0
  value_loss_weight: 0.5
  state_input: xy_phase_goal
  policy_head: von_mises
  concentration_gain_final: 30.0
  restarts: 3
  pilot_episodes: 5000
  a_p: 1.0
  sb3: {n_envs: 10}       # the learners study's SB3 runs (config/learners.yaml)

rollout:
  trajectories: 2000      # per radius, where a study or cell sets none
  n_paths: 20
  root_seed: 0

metrics:
  bins: 201
  t_min: auto
  t_max: 20.0
  sensitivity: true       # the claims under each T_min and early-arrivals variant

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
    seeds: [0, 1, 2, 3, 4]
    trajectories: 10000
  sorting:                # Fig. 4, Fig. 5a: claims 2-5
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf, 100, 10]
    a_p: &radii [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3, 2.4, 2.5, 2.6, 2.7, 2.8, 2.9, 3.0, 3.1, 3.2, 3.3, 3.4, 3.5, 3.6, 3.7, 3.8, 3.9, 4.0, 4.1, 4.2, 4.3, 4.4, 4.5, 4.6, 4.7, 4.8, 4.9, 5.0]
    seeds: [0, 1, 2, 3, 4]
    cells:
      - {trajectories: 10000}
      - {noise_reading: paper}
      - {noise_reading: rescaled}
      - {heading_noise: reset, noise_reading: paper}
      - {state_input: xy_phase, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, pilot_episodes: 60000, seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}
      - {state_input: xy_phase, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, pilot_episodes: 60000, noise_reading: paper, seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}
      - {barrier_strength: 0.0607}
      - {barrier_strength: 0.006}
      - {barrier_strength: 0.0607, noise_reading: paper}
      - {barrier_strength: 0.006, noise_reading: paper}
      - {barrier_strength: 0.0607, noise_reading: rescaled}
      - {barrier_strength: 0.2, noise_reading: paper}
      - {barrier_strength: 0.3, noise_reading: paper}
      - {barrier_strength: 0.4, noise_reading: paper}
  noisy_training:         # Fig. 5b-d: claims 6-7
    omega: [1]
    pe_train: [inf, 1.0e+4, 1.0e+3, 100]
    pe_sim: [100]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    dense:                # Fig. 5d at a_p = 1: 500 in every cell, the paper's ladder in the default
      - {pe_train: [500], a_p: [1.0]}
      - {pe_train: [5000, 2000, 200], a_p: [1.0], cells: [{trajectories: 10000}]}
    cells: &noise_cells
      - {trajectories: 10000}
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
  static:                 # Fig. 6, Appendix B: claim 8
    omega: [0, 1]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    cells:
      - {trajectories: 10000}
      - {barrier_strength: 0.0607}
      - {barrier_strength: 0.006}
      - {barrier_strength: 0.2}
      - {barrier_strength: 0.3}
      - {barrier_strength: 0.4}
  omega_scan:             # beyond the paper: mean ESM against omega
    omega: [0, 0.25, 0.5, 1, 2, 4]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    trajectories: 10000
  stokes_sorting:         # claims 5a-b with D_R ~ a_p^-3 in the rollouts (nothing trains)
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf, 100, 10]
    a_p: *radii
    seeds: [0, 1, 2, 3, 4]
    noise_scaling: stokes
    cells: &stokes_cells
      - {trajectories: 10000}
      - {noise_reading: paper}
  stokes_noisy_training:  # claims 6-7 with D_R ~ a_p^-3 in the rollouts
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
  phase_diagram:          # beyond the paper: where a*_p lies, against lambda and omega
    omega: [0, 0.5, 1, 2]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0]
    seeds: [0, 1, 2]
    physics:
      barrier_strength: [0.006, 0.03, 0.06, 0.1, 0.2, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
  learners:               # beyond the paper: the learners at 5 min of wall time per run
    omega: [1]            # (config/learners.yaml; one plain run each: no restarts)
    pe_train: [inf]
    pe_sim: [inf]
    a_p: [1.0]
    seeds: [0, 1, 2]
    algorithm: [a2c, sb3_a2c_defaults, sb3_ppo_defaults, sb3_a2c, sb3_ppo]
    cells:
      - {restarts: 1, eval_every_steps: 50000, wall_budget_s: 300}

noise_optimum:            # the noise-aware optimum (docs/noise_optimum.md)
  pe: [1.0e+4, 1.0e+3, 100]
  trajectories: 10000
  claim6:                 # claim 6 against the DP's controllers of (x, y, t)
    pe_design: [inf, 1.0e+4, 1.0e+3, 100]
    observe_psi: [100]
    pe_sim: 100
    trajectories: 1000
    noise_readings: [paper_rates, paper]
