# Cluster-generic executor with a local submit command: every job runs as its
# own process in a sandbox holding only its declared inputs (see submit.py).
# Used by the tests; also a template for a site without a Snakemake plugin.
#   snakemake --profile profiles/local-cluster
executor: cluster-generic
cluster-generic-submit-cmd: profiles/local-cluster/submit.py
jobs: 2
seconds-between-status-checks: 1
latency-wait: 5
rerun-incomplete: true
show-failed-logs: true
