# SLURM profile (snakemake-executor-plugin-slurm, installed by `pip install -e '.[cluster]'`):
#   snakemake --workflow-profile workflow/profiles/slurm [--configfile config/paper.yaml]
# Run it on the cluster's login node, in this folder (a shared file system is assumed). Each
# `simulate` job is one SLURM job; the light rules (case_file, aggregate, fit, report) declare
# `localrule: True` and run on the login node. Tested end to end against a one-node SLURM by
# tests/workflow/test_slurm.py (which changes only the two site lines and the status options).
executor: slurm
jobs: 100                  # SLURM jobs queued or running at once
local-cores: 1             # cores the local rules may use on the login node
keep-going: true           # a failed case never stops the others
rerun-incomplete: true     # a job killed by SLURM (time, memory) is rerun next time
retries: 3                 # a case killed at its time limit checkpoints at SIGTERM; the next
                           # attempt resumes it (a case longer than 4 limits: raise this or
                           # resources.simulate_runtime_min)
printshellcmds: true
show-failed-logs: true     # print the log of a failed job, with its path
latency-wait: 60           # seconds to wait for outputs to appear on the shared file system

default-resources:
  # EDIT these two lines for your site (`sacctmgr show assoc user=$USER format=account` lists
  # your accounts, `sinfo -s` the partitions). An unknown account is refused at the first
  # submission, with the list of valid ones.
  slurm_account: "YOUR_ACCOUNT"
  slurm_partition: "YOUR_PARTITION"
  # Any remote rule without its own values (only `simulate` is remote and it has its own).
  mem_mb: 1000
  runtime: 30              # minutes

set-resources:
  simulate:
    # runtime [min] and mem_mb come from the rule, i.e. from config `resources:`
    # (simulate_runtime_min, simulate_mem_mb): set them there, per campaign, not here.
    cpus_per_task: threads # from the rule's threads (config `threads:`): --cpus-per-task

# The plugin asks `sacct` for the job states (its default): that needs SLURM accounting
# (slurmdbd), which production clusters have. Without accounting (e.g. the one-node test
# cluster) `sacct` fails silently and the run hangs after its jobs end: then set
#   slurm-status-command: squeue
# (squeue forgets finished jobs after the cluster's MinJobAge, `scontrol show config`).
slurm-init-seconds-before-status-checks: 20   # first status check after 20 s (plugin: 40 s)
