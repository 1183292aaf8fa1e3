"""Stage `lqr` (one n): LQR and LQG designs and their full-order responses (piezofgm.studies.lqr)."""

import xarray as xr

import pipeline_io
from piezofgm.beam.modal import ModalResult
from piezofgm.io import artifacts
from piezofgm.io.names import Synthesis
from piezofgm.models.statespace import matrices_from_dataset
from piezofgm.studies.lqr import compare_lqr


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    modal = ModalResult.from_dataset(xr.load_dataset(snakemake.input.modal))
    robust = matrices_from_dataset(xr.load_dataset(snakemake.input.robust), Synthesis.CONTROLLER)
    ds = compare_lqr(modal, robust, params, log=log)
    artifacts.write_netcdf(ds, snakemake.output[0], config=params,
                           title=f"LQR and LQG comparison, n = {modal.n:g}", source="lqr")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
