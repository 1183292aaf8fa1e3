# piezofgm: reproduction of Xu, Li & Guo (2018) as a Snakemake workflow.
# `snakemake --cores 2` builds every table and figure under results/.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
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


rule all:
    default_target: True
    input:
        FINAL_TARGETS,
