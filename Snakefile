# piezofgm: reproduction of Xu, Li & Guo (2018) as a Snakemake workflow.
# `snakemake --cores 2` builds every table and figure under results/.
import os
import sys

from snakemake.utils import min_version

from piezofgm.config import ConfigError
from piezofgm.config_file import read_config_files
from piezofgm.studies.checks import check_pipeline_config

min_version("9.0")

# Figure jobs draw off-screen; the library leaves the backend to its user.
os.environ.setdefault("MPLBACKEND", "Agg")
# Every job is one process on one core (--cores counts jobs): BLAS threads
# would only compete for the cores on the small matrices of the stages.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


CONFIG_FILE = "config/config.yaml"


# The config files are read by piezofgm.config_file.read_config_files before
# Snakemake's values are used: config/config.yaml before the `configfile:`
# directive loads it, every --configfile overlay (Snakemake has parsed them
# already, silently keeping the last of two equal keys) again here, so that a
# duplicate key or a YAML error gives one line naming the file and the line.
# (A missing or unparsable --configfile is reported by Snakemake itself,
# before this file runs: see docs/extending.md, "Config files".)
try:
    read_config_files([CONFIG_FILE, *workflow.overwrite_configfiles])
except ConfigError as err:
    sys.exit(f"Invalid configuration: {err}")


configfile: CONFIG_FILE


# The configuration is checked once, before any job runs: the schema
# (workflow/schemas/config.schema.yaml, with finite numbers) and the pipeline's
# cross-key rules (piezofgm.studies.checks), one message naming the key path.
try:
    config.update(check_pipeline_config(config))
except ConfigError as err:
    sys.exit(f"Invalid configuration: {err}")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/captions.smk"
include: "workflow/rules/materials.smk"
include: "workflow/rules/modal.smk"
include: "workflow/rules/table1.smk"
include: "workflow/rules/figures_modal.smk"
include: "workflow/rules/reduction.smk"
include: "workflow/rules/synthesis.smk"
include: "workflow/rules/closedloop.smk"
include: "workflow/rules/figures_control.smk"
include: "workflow/rules/montecarlo.smk"
include: "workflow/rules/lqr.smk"
include: "workflow/rules/figures_robustness.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/assumptions.smk"
include: "workflow/rules/findings.smk"


rule all:
    default_target: True
    input:
        FINAL_TARGETS + STUDY_TARGETS,


# The paper case alone: its tables, figures and report items, no scenario and
# no assumption map (`snakemake --cores 2 paper`).
rule paper:
    input:
        FINAL_TARGETS,


# The ending of a successful run: the verdicts, the worst Table 1 deviation,
# the verified controllers and where to look (piezofgm.studies.summary; the
# same text as `piezofgm summary`).
onsuccess:
    from piezofgm.studies.summary import results_summary

    text = results_summary(RESULTS)
    if text:
        print(f"\npiezofgm run summary\n{text}")
