"""Figure stability_boundary: the critical damping ratio of the higher modes against the effort weight, per
controller and scenario group (piezofgm.studies.stability.stability_figure). Scenarios without a certified
controller have no stability artifact: they are marked in the figure."""

from pathlib import Path

import xarray as xr

import pipeline_io
from captions import write_caption
from piezofgm.io import artifacts
from piezofgm.studies.captions import caption_values
from piezofgm.studies.stability import stability_figure


def main(snakemake):
    pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    by_scope = {str(Path(f).parent.parent): f for f in snakemake.input.stability}
    boundaries = {s: xr.load_dataset(by_scope[scope]) for s, scope in params["scopes"].items() if scope in by_scope}
    missing = {s: w for s, w in params["effort_weights"].items() if s not in boundaries}
    fig = stability_figure(boundaries, params["overrides"], style=params["style"], no_controller=missing)
    artifacts.save_figure(fig, snakemake.output.figures, dpi=int(params["dpi"]))
    inputs = {"stability": list(boundaries.values()), "scenarios": list(boundaries), "overrides": [params["overrides"]],
              "no_controller": [missing]}
    write_caption(snakemake.output.caption, params, caption_values("stability_boundary", inputs))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
