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

# Bundling (docs/cluster.md, "Bundling"): `run` is not a rule's name; workflow/rules/common.smk
# reads it and puts each training run's jobs (its training, its noise-free paths, its rollouts)
# into one group job, `run-<its keys>`: one submission per run, which a failure elsewhere does
# not hold up. A run whose jobs ask for more than the config's cluster.group_limit_minutes
# (120 min by default) goes out job by job. Each DP solve goes with the simulation of its
# controllers. The tables, the figures and the A* searches go out one by one (a few dozen
# jobs, however large the grid).
groups:
  run: run
  noise_optimum: noise_optimum
  noise_optimum_rollouts: noise_optimum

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
