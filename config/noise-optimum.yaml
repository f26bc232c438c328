# The noise-aware optimum beside the learners (docs/noise_optimum.md; docs/results.md, "The
# noise-aware optimum"): the readings study's noisy trainings (config/readings.yaml, the same
# settings, so that its trainings and rollouts are up to date) restricted to the three noise
# readings of the default learner, and the stochastic DP of each reading at Pe 1e4, 1e3 and
# 100 (w = pi, a_p = 1, 10,000 trajectories per controller). The DP models psi's
# fluctuation within a decision (noise_optimum.within_step, the default since code version
# 2), which dominates under paper_rates (alpha Delta t = 1.25: psi decorrelates inside a
# decision; docs/noise_optimum.md), so the paper_rates cell is in (with it the rollouts of
# its learners at Pe 1e4 and 1e3, one radius each). A case (the DP and its rollouts) costs
# about 5.5 CPU minutes, the DP 2.2 of them (code version 1: about 4, the DP 0.9); the DP
# alone took 5-8 wall minutes on the shared machine at load 4-5 (docs/noise_optimum.md,
# "Cost of code version 2"); 9 cases. The learners' rows of
# results/tables/noise_optimum.csv are their rollouts at a_p = 1 at each of those Pe (at 100
# the study's own, at 1e4 and 1e3 one radius each: sabp.workflow_grid.noise_optimum_learners).
# Run in a copy of the readings study's results:
#   snakemake --cores 2 --configfile config/noise-optimum.yaml
physics: {}
training:         # the default learner (config/config.yaml's), as in config/readings.yaml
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
  noisy_training:         # claims 6-7 (Fig. 5b-d), as in config/readings.yaml
    omega: [1]
    pe_train: [inf, 1.0e+4, 1.0e+3, 100]
    pe_sim: [100]
    a_p: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3, 2.4, 2.5, 2.6, 2.7, 2.8, 2.9, 3.0, 3.1, 3.2, 3.3, 3.4, 3.5, 3.6, 3.7, 3.8, 3.9, 4.0, 4.1, 4.2, 4.3, 4.4, 4.5, 4.6, 4.7, 4.8, 4.9, 5.0]
    seeds: [0, 1, 2]
    dense:
      pe_train: [500]
      a_p: [1.0]
    cells:                # the default reading (paper_rates) and the two others
      - {}
      - {noise_reading: paper}
      - {noise_reading: rescaled}
noise_optimum:
  pe: [1.0e+4, 1.0e+3, 100]
  trajectories: 10000
  # Claim 6 (docs/noise_optimum.md, "Claim 6"): QMDP solved at a_p = 1 at each pe_design
  # (inf: the noise-free DP) and observe_psi at 100, simulated at Pe_sim = 100 over the
  # study's 50 radii (1,000 trajectories each), beside the learners of the same reading on
  # common bins; results/tables/claim6_dp.csv and the claim6_dp figure. Measured at 4906fcf
  # (the rollout script since) on the shared 2-core machine at load 4-6: a QMDP rung's
  # rollouts 1,314 CPU s (50 radii x 1,000 trajectories; 34 min wall), observe_psi's 127 CPU
  # s, the noise-free DP's 109 CPU s; a DP solution about 250 CPU s (9-10 min wall at that
  # load), the noise-free one 10 CPU s. The 10 rungs with their 8 solutions: about 2.8 CPU
  # hours (6 QMDP rungs at noise 2.2 h), the 24 learners' trainings and rollouts besides.
  claim6:
    pe_design: [inf, 1.0e+4, 1.0e+3, 100]
    observe_psi: [100]
    pe_sim: 100
    trajectories: 1000
    noise_readings: [paper_rates, paper]
