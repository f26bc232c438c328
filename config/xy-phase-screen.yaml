# The learner without the goal direction (state_input: xy_phase, the paper's MDP) at w = pi:
# which settings reach A*'s time (docs/experiments/without-goal-direction.md).
# One change to the default learner per cell, 3 seeds (8 for the entropy schedules of the
# screen's later rounds), 62 trainings: about 75 min on the idle 2-core machine (the fourth
# round's 19 trainings took 65 min beside other work, as recorded at 4e27003).
# optimality.csv's extra_decisions tells the direct route (0) from the second one (1) at w = pi.
# Run: snakemake --cores 2 --configfile config/xy-phase-screen.yaml  (results/tables/optimality.csv)
physics: {}
training: {state_input: xy_phase}
rollout: {trajectories: 200, n_paths: 2, root_seed: 0}
metrics: {bins: 201, t_min: auto, t_max: 20.0}
astar:
  resolution: {spacing: 0.25, steps_per_edge: 1}
  goal: target
plots:
  settings: {dpi: 100, hist_radii: [1.0]}
studies:
  trajectories:
    omega: [1]
    pe_train: [inf]
    pe_sim: [inf]
    a_p: [1.0]
    seeds: [0, 1, 2]
    cells:
      - {entropy_weight: 1.0e-2, seeds: [0, 1, 2, 3, 4, 5, 6, 7]}
      - {policy_head: softmax, entropy_weight: 1.0e-2, concentration_gain_final: 1.0}
      - {learning_rate: 1.0e-3}
      - {trajectories_per_episode: 20}
      - {entropy_weight: 1.0e-2, concentration_gain_final: 100.0}
      - {gae_lambda: 0.95}
      # Second round (0efd1b9): the entropy bonus ends earlier, so that the policy sharpens
      # while the learning rate is still high (8 seeds: a screen needs more seeds than a verdict).
      - {entropy_weight: 1.0e-2, entropy_anneal_episodes: 10000, seeds: [0, 1, 2, 3, 4, 5, 6, 7]}
      - {entropy_weight: 1.0e-2, entropy_anneal_episodes: 5000, seeds: [0, 1, 2, 3, 4, 5, 6, 7]}
      - {entropy_weight: 1.0e-2, episodes: 40000, entropy_anneal_episodes: 20000, seeds: [0, 1, 2, 3, 4, 5, 6, 7]}
      # Third round (00fadb5): 60,000 episodes (the learning rate and the gain schedules span
      # them all), since the readings' one failed 40,000-episode run was still improving at its
      # end.
      - {entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, seeds: [0, 1, 2, 3, 4, 5, 6, 7]}
      # Fourth round (444256b): at 60,000 episodes 7 of 10 readings runs took a second route (a
      # deeper dip below the peak, 1.011-1.020), at the bar. Which change finds the direct one
      # every time?
      # (the softmax head stopped after 3 seeds: two of them missed, 1.049 and the target)
      - {policy_head: softmax, concentration_gain_final: 1.0, entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, seeds: [0, 1, 6]}
      - {entropy_weight: 1.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, trajectories_per_episode: 20, seeds: [0, 1, 2, 3, 4, 5, 6, 7]}
      - {entropy_weight: 3.0e-2, episodes: 60000, entropy_anneal_episodes: 20000, seeds: [0, 1, 2, 3, 4, 5, 6, 7]}
