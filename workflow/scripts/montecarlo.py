"""Stage `montecarlo` (one n): modal- and material-level Monte Carlo of the closed loops
(piezofgm.studies.montecarlo)."""

import xarray as xr

import pipeline_io
from piezofgm.beam.modal import ModalResult
from piezofgm.io import artifacts
from piezofgm.io.names import CONTROLLER_KINDS, Synthesis
from piezofgm.models.statespace import matrices_from_dataset
from piezofgm.studies.montecarlo import monte_carlo
from piezofgm.synthesis.lqr import controller_matrices_from_dataset


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    modal = ModalResult.from_dataset(xr.load_dataset(snakemake.input.modal))
    controllers = {"open_loop": None}
    for kind in CONTROLLER_KINDS:
        controllers[kind] = matrices_from_dataset(xr.load_dataset(snakemake.input[kind]), Synthesis.CONTROLLER)
    controllers.update(controller_matrices_from_dataset(xr.load_dataset(snakemake.input.lqr)))
    ds = monte_carlo(modal, controllers, {**params, "impulse": pipeline_io.stage_impulse(snakemake, params)}, log=log)
    artifacts.write_netcdf(ds, snakemake.output[0], config=params,
                           title=f"Monte Carlo robustness of the closed loops, n = {modal.n:g}", source="montecarlo")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
