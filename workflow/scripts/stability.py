"""Stage `stability` (one scope, n = control.n_reference): the damping ratio of the higher modes below which
each controller loses stability on the full model (piezofgm.studies.stability)."""

import xarray as xr

import pipeline_io
from piezofgm.io import artifacts
from piezofgm.studies.stability import stability_boundary


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    inputs = {k: xr.load_dataset(getattr(snakemake.input, k)) for k in ("modal", "nominal", "robust", "lqr")}
    ds = stability_boundary(**inputs, **pipeline_io.study_kwargs(params))
    for c in ds["controller"].values:
        log.info("%s: critical damping ratio %.4g (stable at 0+: %d, at the top: %d)", c,
                 float(ds["critical_damping_ratio"].sel(controller=c)), int(ds["stable_at_low"].sel(controller=c)),
                 int(ds["stable_at_high"].sel(controller=c)))
    artifacts.write_netcdf(ds, snakemake.output[0], config=params, source="stability",
                           title=f"Critical damping ratio of the higher modes, n = {float(ds['n']):g}")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
