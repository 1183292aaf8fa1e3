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

# Stages that take seconds per case are submitted together: one SLURM job
# for up to N independent jobs of a group instead of one per n (the modal
# database, the reductions) or per figure.
groups:
  modal: modal_per_n
  reduction: reduction_per_n
  figure_fig01: figures
  figure_fig02: figures
  figure_fig03: figures
  figure_fig04: figures
group-components:
  modal_per_n: 10
  reduction_per_n: 10
  figures: 12
