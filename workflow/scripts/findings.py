"""Stage `findings`: results/tables/findings.md, where each finding of the paper holds in the readings of the
study, rendered from the run's tables (piezofgm.studies.findings)."""

import pipeline_io
from piezofgm.io import artifacts
from piezofgm.studies.findings import findings_markdown


def main(snakemake):
    pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    tables = {key: pipeline_io.csv_rows([snakemake.input[key]]) for key in ("assumptions", "claims", "table1", "comparison")}
    text = findings_markdown(**tables, **pipeline_io.study_kwargs(params))
    artifacts.write_markdown(text, snakemake.output[0], config=params, title="Findings of this run",
                             source="findings")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
