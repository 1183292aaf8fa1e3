"""Stage `margins` (one n): structured-singular-value robust stability margins
(piezofgm.studies.margins)."""

import xarray as xr

import pipeline_io
from piezofgm.beam.modal import ModalResult
from piezofgm.io import artifacts
from piezofgm.io.names import CONTROLLER_KINDS, Synthesis
from piezofgm.models.statespace import matrices_from_dataset
from piezofgm.studies.margins import stability_margins
from piezofgm.synthesis.lqr import controller_matrices_from_dataset


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    modal = ModalResult.from_dataset(xr.load_dataset(snakemake.input.modal))
    controllers = {kind: matrices_from_dataset(xr.load_dataset(snakemake.input[kind]), Synthesis.CONTROLLER)
                   for kind in CONTROLLER_KINDS}
    controllers.update(controller_matrices_from_dataset(xr.load_dataset(snakemake.input.lqr)))
    ds = stability_margins(modal, xr.load_dataset(snakemake.input.reduction), controllers, params, log=log)
    artifacts.write_netcdf(ds, snakemake.output[0], config=params,
                           title=f"Robust stability margins (structured singular value), n = {modal.n:g}",
                           source="margins")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
