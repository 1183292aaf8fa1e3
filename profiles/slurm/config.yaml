# SLURM profile (snakemake-executor-plugin-slurm):
#   pip install -e '.[slurm]'
#   snakemake --profile profiles/slurm
# Set the account and partition of your site below (or with
# --default-resources slurm_account=... slurm_partition=...).
executor: slurm
jobs: 50
latency-wait: 60
retries: 1
rerun-incomplete: true
show-failed-logs: true
max-checksum-file-size: 200000000

default-resources:
  slurm_account: "your_account"
  slurm_partition: "your_partition"
  runtime: 10          # minutes
  mem_mb: 2000
  cpus_per_task: 1

# Per-rule resources (rules not listed take the defaults above).
set-resources:
  modal:
    runtime: 5
    mem_mb: 1000
  sweep:
    runtime: 10
    mem_mb: 1000
  synthesis:
    runtime: 60        # LMI solves (robust: beta search)
    mem_mb: 4000
  montecarlo:
    runtime: 60        # includes the material-level FE re-runs
    mem_mb: 8000
  lqr:
    runtime: 10
    mem_mb: 2000
  closedloop:
    runtime: 20
    mem_mb: 4000

# No rule of a scope (a {scope} wildcard: the paper case's results/ or a
# scenario's results/scenarios/<name>/) is in a job group: every scenario's
# jobs are their own SLURM submissions, so that a scenario's failure or rerun
# touches its own submissions only. Only the paper case's Figs. 1-4 (one job
# each, seconds) are submitted together.
groups:
  figure_fig01: figures
  figure_fig02: figures
  figure_fig03: figures
  figure_fig04: figures
group-components:
  figures: 12
