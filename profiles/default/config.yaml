# Workflow profile, used automatically by every `snakemake` call in this
# directory (disable with --workflow-profile none).
#
# Content-based reruns: an input rebuilt with the same bytes (the artifacts
# carry no timestamps) does not rerun its consumers. Snakemake compares
# checksums only for files up to this size (default 1 MB), so raise it above
# the largest artifact.
max-checksum-file-size: 200000000
# After an interrupted run, redo the jobs that were running instead of
# stopping with an error (outputs are written atomically, so no half-written
# file can look complete).
rerun-incomplete: true
# A failing job prints its log.
show-failed-logs: true
