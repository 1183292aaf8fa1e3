"""Figs. 5, 6, 9 of the best scenario of the assumption map (piezofgm.studies.figures_control.control_figure,
the scenario's name and the reason in the title and the caption)."""

import csv

import xarray as xr

import pipeline_io
from captions import TEMPLATE_PARAM, write_caption
from piezofgm.io import artifacts
from piezofgm.studies.assumptions import best_figure
from piezofgm.studies.captions import caption_values


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    with open(snakemake.input.ranking, newline="") as fh:
        ranking = list(csv.DictReader(fh))
    kind = "thickness" if params["figure"] == "fig05" else "closedloop"
    inputs = {kind: [xr.load_dataset(getattr(snakemake.input, kind))]}
    fig, best = best_figure(params["figure"], inputs[kind][0], ranking,
                            **pipeline_io.study_kwargs(params, "dpi", "figure", TEMPLATE_PARAM))
    artifacts.save_figure(fig, snakemake.output.figures, dpi=int(params["dpi"]))
    values = {**caption_values(params["figure"], inputs), **caption_values("figure_best", {"ranking": [ranking]})}
    write_caption(snakemake.output.caption, params, values)
    log.info("figure %s_best of scenario %s written", params["figure"], best["best_scenario"])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
