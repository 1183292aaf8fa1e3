"""Stage `margins_check` (one n): the Monte Carlo samples checked against the guaranteed margins
(piezofgm.studies.margins_check.check_samples)."""

import xarray as xr

import pipeline_io
from piezofgm.io import artifacts
from piezofgm.studies.margins_check import check_samples


def main(snakemake):
    pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    ds = check_samples(xr.load_dataset(snakemake.input.margins), xr.load_dataset(snakemake.input.montecarlo))
    artifacts.write_netcdf(ds, snakemake.output[0], config=params,
                           title=f"Monte Carlo samples against the guaranteed margins, n = {float(ds['n']):g}",
                           source="margins_check")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
