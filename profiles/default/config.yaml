# Workflow profile, picked up automatically by Snakemake (give --workflow-profile none to skip).
# Code edits never rerun jobs by themselves: the `code` trigger (script mtimes) is off, and the
# sabp package is not tracked anyway. Each stage has an explicit CODE_VERSION param instead
# (workflow/rules/*.smk); bump it to rerun that stage and what follows. docs/workflow.md.
rerun-triggers: [mtime, params, input, software-env]
printshellcmds: true
