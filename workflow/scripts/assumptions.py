"""Stage `assumptions`: the paper's claims in every scenario (the assumption map), the ranking of the
scenarios by the paper findings that hold, and the map's figure (piezofgm.studies.assumptions)."""

import csv

import pipeline_io
from captions import write_caption
from piezofgm.io import artifacts
from piezofgm.studies.assumptions import assumption_figure, assumptions
from piezofgm.studies.captions import caption_values


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    templates = params.pop("caption_templates")
    claims = {}
    for scenario, path in zip(params["scenarios"], snakemake.input.claims, strict=True):
        with open(path, newline="") as fh:
            claims[scenario] = list(csv.DictReader(fh))
    table, ranking = assumptions(claims, params["overrides"])
    log.info("%s", ranking.title)
    out = snakemake.output
    for t, csv_path, md_path in ((table, out.csv, out.md), (ranking, out.ranking, out.ranking_md)):
        artifacts.write_table(t.rows, csv_path, md_path, config=params, title=t.title, source="assumptions",
                              columns=t.columns)
    fig = assumption_figure(table, ranking, style=params["style"])
    artifacts.save_figure(fig, out.figures, dpi=int(params["dpi"]))
    for item, path in (("assumptions", out.caption), ("assumptions_map", out.figure_caption)):
        values = caption_values(item, {"assumptions": [table], "ranking": [ranking]})
        write_caption(path, {**params, "caption_template": templates[item]}, values)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
