# The figures, one entry each (docs/workflow.md, "Figures"). workflow/rules/plots.smk makes
# one rule per entry (named `rule`), drawn when the config has every study in `studies`;
# workflow/scripts/plot.py calls `draw` (module:function) with the rule's inputs. Adding a
# figure is a function and an entry here (checked by sabp.figures.load_registry).
#
# inputs: name -> [kind, args...]:
#   [paths, STUDY]              the greedy and sampled paths of the study's runs
#   [astar, STUDY]              the A* searches of the study's runs
#   [tables, KIND, STUDY...]    results/studies/<study>/<kind>.parquet of each study present
#   [rollouts, STUDY, hist_radii]  the study's rollout files at plots.settings.hist_radii
#   [train_logs]                every training's train_log.parquet
#   [study_train_logs, STUDY]   the train_log.parquet of the study's runs
#   [optimality]                results/tables/optimality.csv
#   [noise_optimum]             results/tables/noise_optimum.csv
#   [noise_optimum_paths]       the DP controllers' sampled paths of every noise optimum
#   [claim6_dp]                 results/tables/claim6_dp.csv
# params: physics, training (the config's), metrics (bins, t_min, t_max); every rule also
# gets plots.settings and PLOTS_CODE_VERSION.
# caption: a file under workflow/report/ (the report shows it with the figure); tables:
# extra outputs (name -> path under results/tables/) that the draw function writes.
fig3_trajectories:
  rule: plot_fig3
  title: "Fig. 3: shortest-time trajectories"
  caption: fig3_trajectories.rst
  studies: [trajectories]
  inputs: {paths: [paths, trajectories], astar: [astar, trajectories]}
  params: [physics]
  draw: sabp.plots.draw:fig3_trajectories
fig4_sorting:
  rule: plot_fig4
  title: "Fig. 4: wall-arrival times, histograms, RSM"
  caption: fig4_sorting.rst
  studies: [sorting]
  inputs:
    summary: [tables, summary, sorting]
    rsm: [tables, rsm, sorting]
    rollouts: [rollouts, sorting, hist_radii]
  params: [metrics]
  draw: sabp.plots.draw:fig4_sorting
  mem_mb: 4000
fig5_esm:
  rule: plot_fig5
  title: "Fig. 5: ESM, lateral spread, noisy training"
  caption: fig5_esm.rst
  studies: [sorting, noisy_training]
  inputs:
    esm: [tables, esm, sorting, noisy_training]
    summary: [tables, summary, sorting, noisy_training]
  draw: sabp.plots.draw:fig5_esm
fig6_static:
  rule: plot_fig6
  title: "Fig. 6: static barrier"
  caption: fig6_static.rst
  studies: [static]
  inputs:
    paths: [paths, static]
    summary: [tables, summary, static]
    esm: [tables, esm, static]
  params: [physics]
  draw: sabp.plots.draw:fig6_static
training_curves:
  rule: plot_training_curves
  title: "Training curves"
  caption: training_curves.rst
  studies: []
  inputs: {logs: [train_logs]}
  draw: sabp.plots.draw:training_curves
  mem_mb: 4000
optimality:
  rule: plot_optimality
  title: "Optimality of every training"
  caption: optimality_figure.rst
  studies: []
  needs_noise_free_runs: true
  inputs: {table: [optimality]}
  draw: sabp.plots.draw:optimality
esm_vs_omega:
  rule: plot_esm_vs_omega
  title: "Beyond the paper: mean ESM against omega"
  caption: esm_vs_omega.rst
  studies: [omega_scan]
  inputs: {esm: [tables, esm, omega_scan]}
  draw: sabp.plots.draw:esm_vs_omega
noise_scaling:
  rule: plot_noise_scaling
  title: "Beyond the paper: Stokes scaling of the rotational noise"
  caption: noise_scaling.rst
  studies: [sorting, stokes_sorting]
  inputs:
    esm: [tables, esm, sorting, stokes_sorting]
    summary: [tables, summary, sorting, stokes_sorting]
  draw: sabp.plots.draw:noise_scaling
learners:
  rule: plot_learners
  title: "Beyond the paper: our A2C against stable-baselines3 at a wall-clock budget"
  caption: learners.rst
  studies: [learners]
  inputs:
    table: [optimality]
    # the progress rows (training.eval_every_steps) of the study's runs
    logs: [study_train_logs, learners]
  tables: {table: learners.csv}
  draw: sabp.plots.draw:learners
phase_diagram:
  rule: plot_phase_diagram
  title: "Beyond the paper: A*, a*_p and ESM over a parameter axis"
  caption: phase_diagram_figure.rst
  studies: [phase_diagram]
  inputs:
    summary: [tables, summary, phase_diagram]
    esm: [tables, esm, phase_diagram]
    astar: [astar, phase_diagram]
  params: [physics]
  tables: {table: phase_diagram.csv}
  table_caption: phase_diagram.rst
  draw: sabp.plots.draw:phase_diagram
readings:
  rule: plot_readings
  title: "Beyond the paper: the claims under each reading"
  caption: readings_figure.rst
  studies: [sorting, noisy_training, static]
  needs_cells: true
  inputs:  # the claim studies, and those under the Stokes friction law where the config has them
    summary: [tables, summary, sorting, noisy_training, static, stokes_sorting,
              stokes_noisy_training]
    esm: [tables, esm, sorting, noisy_training, static, stokes_sorting, stokes_noisy_training]
    rsm: [tables, rsm, sorting, noisy_training, static, stokes_sorting, stokes_noisy_training]
    optimality: [optimality]
    paths: [paths, static]
    logs: [train_logs]
  params: [physics, training, claims]
  tables: {table: readings.csv, training: readings_training.csv}
  table_caption: readings.rst
  draw: sabp.plots.draw:readings
noise_optimum:
  rule: plot_noise_optimum
  title: "Beyond the paper: the noise-aware optimum beside the learners"
  caption: noise_optimum_figure.rst
  studies: [noisy_training]
  needs_noise_optimum: true
  inputs:
    table: [noise_optimum]
    paths: [noise_optimum_paths]
  params: [physics]
  draw: sabp.plots.draw:noise_optimum
claim6_dp:
  rule: plot_claim6_dp
  title: "Beyond the paper: claim 6 against the DP's controllers"
  caption: claim6_dp.rst
  studies: [noisy_training]
  needs_claim6: true
  inputs:
    table: [claim6_dp]
  draw: sabp.plots.draw:claim6_dp
