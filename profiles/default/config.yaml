# Workflow profile, picked up automatically by Snakemake (give --workflow-profile none to skip).
# Code edits never rerun jobs by themselves: the `code` trigger (script mtimes) is off, and the
# sabp package is not tracked anyway. Each stage has an explicit CODE_VERSION param instead
# (workflow/rules/*.smk); bump it to rerun that stage and what follows. docs/workflow.md.
rerun-triggers: [mtime, params, input, software-env]
printshellcmds: true
# After an interrupted run, rerun the jobs that were running instead of stopping with
# "IncompleteFilesException" (README, "After a crash").
rerun-incomplete: true
# A failed job's log (e.g. the one line naming a corrupt input file) is printed, not only
# its path.
show-failed-logs: true
# The greedy scheduler: Snakemake's own CPU measured 38.7 s against 67.3 s for the default ILP
# scheduler on the scaled benchmark grid with per-radius jobs (216 jobs), 13-21 s against
# 17-30 s with grouped rollouts (99 jobs), wall times equal within the noise of the shared
# machine (docs/workflow.md, "Job sizes"). The ILP's aims (temp files, resource trade-offs)
# do not apply: every job has one thread and no temp files.
scheduler: greedy
