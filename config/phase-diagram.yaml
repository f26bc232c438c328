# The phase diagram (docs/results.md, "Phase diagram"): the barrier strength lambda against
# omega, three seeds, noise-free rollouts over the radii. A whole config (it defines its
# studies): 144 trainings and 48 A* searches, so two hours or more on 2 cores, beside
# the default reproduction rather than inside its 20 minutes:
#   snakemake --cores 2 --configfile config/phase-diagram.yaml
# results/figures/phase_diagram.png, results/tables/phase_diagram.csv.
physics: {}     # sabp.params.PhysicsParams defaults: lambda = 0.607 at friction_ratio 0.1
training:       # the default learner (config/config.yaml's): three pilots of 5,000 episodes
  restarts: 3
  pilot_episodes: 5000
rollout: {trajectories: 2000, n_paths: 5, root_seed: 0}
metrics: {bins: 201, t_min: auto, t_max: 20.0}
astar:
  resolution: {spacing: 0.25, steps_per_edge: 1}
  goal: target
plots:
  settings: {dpi: 150, hist_radii: [1.0]}
studies:
  phase_diagram:
    omega: [0, 0.5, 1, 2]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0]
    seeds: [0, 1, 2]
    physics:
      # 0.006: a corner of the paper's parameter ranges (lambda 7e-4 to 670); 0.06: its literal 6 pi eta d^2 v0 / U0 = 1
      barrier_strength: [0.006, 0.03, 0.06, 0.1, 0.2, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
