# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm). docs/cluster.md.
#
#   snakemake --profile profiles/slurm                  # the paper grid (config/config.yaml)
#   snakemake --profile profiles/slurm -n               # dry run: prints the job count
#
# Run it from a login node inside a terminal multiplexer (tmux/screen): this Snakemake process
# submits the jobs and watches them. The workflow profile profiles/default is read as well
# (rerun triggers); per-rule threads, mem_mb and runtime come from workflow/rules/*.smk.
executor: slurm

# At most this many SLURM jobs queued or running at once.
jobs: 100

# Partition and account: from the environment (empty = the cluster's default partition; for
# the account, empty = the plugin guesses it from your recent jobs with sacct):
#   export SABP_SLURM_PARTITION=compute SABP_SLURM_ACCOUNT=mygroup
# Per-rule overrides: --set-resources train:slurm_partition=long
default-resources:
  slurm_partition: "__import__('os').environ.get('SABP_SLURM_PARTITION', '')"
  slurm_account: "__import__('os').environ.get('SABP_SLURM_ACCOUNT', '')"
  mem_mb: 2000
  runtime: 60

# Size of one submitted job. The plugin runs the jobs of a group one after another inside
# the allocation, so a group asks for 1 CPU and the sum of its jobs' runtimes. `cores` also
# caps every rule's threads (all rules use 1 now); raise it if a rule ever asks for more.
cores: 1

# Bundling: the rollout job of each (training run, pe_sim), all its radii, is one piece of
# the DAG; group-components packs several such pieces into one SLURM job. The noise-free paths of all runs go into one job,
# and the aggregation tables, the optimality table and the figures into another.
groups:
  rollout: rollouts
  paths: paths
  noise_optimum: noise_optimum
  noise_optimum_rollouts: noise_optimum
  noise_optimum_table: finish
  noise_optimum_claim6_table: finish
  aggregate: finish
  optimality: finish
  claims: finish
  plot_fig3: finish
  plot_fig4: finish
  plot_fig5: finish
  plot_fig6: finish
  plot_training_curves: finish
  plot_optimality: finish
  plot_esm_vs_omega: finish
  plot_noise_scaling: finish
  plot_learners: finish
  plot_phase_diagram: finish
  plot_noise_optimum: finish
  plot_claim6_dp: finish
  plot_readings: finish
  metric_sensitivity: finish
  results_document: finish
group-components:
  rollouts: 4
  paths: 1000
  noise_optimum: 1
  finish: 1000

# A job killed by the scheduler (preemption, node failure) is requeued by SLURM; a failed job
# is resubmitted once by Snakemake (attempt 2: train's runtime grows with `attempt`). Training
# resumes from results/train/.../checkpoints/, which Snakemake never deletes (not an output).
slurm-requeue: true
retries: 1
# After an interrupted run (killed Snakemake, cancelled jobs), the next invocation reruns the
# incomplete jobs instead of stopping with "IncompleteFilesException".
rerun-incomplete: true
# Let independent jobs finish when one fails.
keep-going: true

# Shared file systems can lag: wait this long for a finished job's outputs to appear.
latency-wait: 60
# Job status from squeue, not sacct: plugin 2.8.0 reads sacct's state of a cancelled job
# ("CANCELLED by <uid>") as still running, so after an scancel Snakemake would wait forever.
# squeue sees finished jobs for the cluster's MinJobAge (300 s by default); the plugin itself
# falls back to sacct when MinJobAge is shorter than 3x the first status-check delay.
slurm-status-command: squeue
# The first status query waits this long after submission (the plugin's default is 40 s);
# afterwards queries back off between the plugin's bounds.
slurm-init-seconds-before-status-checks: 40
# Job logs under .snakemake/slurm_logs/ (kept for failed jobs; successful ones are removed).
slurm-logdir: .snakemake/slurm_logs
printshellcmds: true
