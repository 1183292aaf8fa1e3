"""Figure stability_boundary: the critical damping ratio of the higher modes against the effort weight, per
controller and scenario group (piezofgm.studies.stability.stability_figure)."""

import xarray as xr

import pipeline_io
from captions import write_caption
from piezofgm.io import artifacts
from piezofgm.studies.captions import caption_values
from piezofgm.studies.stability import stability_figure


def main(snakemake):
    pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    boundaries = {s: xr.load_dataset(f) for s, f in zip(params["scenarios"], snakemake.input.stability, strict=True)}
    fig = stability_figure(boundaries, params["overrides"], style=params["style"])
    artifacts.save_figure(fig, snakemake.output.figures, dpi=int(params["dpi"]))
    inputs = {"stability": list(boundaries.values()), "scenarios": list(boundaries), "overrides": [params["overrides"]]}
    write_caption(snakemake.output.caption, params, caption_values("stability_boundary", inputs))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
