"""Stage `synthesis` (one n, one kind): verified H-infinity controller (piezofgm.studies.synthesis)."""

import xarray as xr

import pipeline_io
from piezofgm.beam.modal import ModalResult
from piezofgm.io import artifacts
from piezofgm.studies.synthesis import infeasible_record, synthesize
from piezofgm.synthesis import SynthesisError


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    kind = snakemake.wildcards.kind
    modal = ModalResult.from_dataset(xr.load_dataset(snakemake.input.modal))
    uncertain = None
    if kind == "robust":  # the reduction artifact is an input of the robust designs only
        red = snakemake.input.reduction
        red = red if isinstance(red, str) else red[0]
        uncertain = xr.load_dataset(red)
    try:
        ds = synthesize(kind, modal, uncertain, params, log=log)
    except SynthesisError as exc:
        if params["on_infeasible"] != "record":
            raise
        log.warning("%s (control.on_infeasible: record; scope %s): no controller (outcome %s), the record "
                    "says why", exc, snakemake.wildcards.scope, exc.outcome)
        ds = infeasible_record(kind, modal.n, str(exc), outcome=exc.outcome, certificate=exc.certificate,
                               solve_counts=exc.solve_counts)
    artifacts.write_netcdf(ds, snakemake.output[0], config=params,
                           title=f"{kind} H-infinity controller, n = {modal.n:g}", source="synthesis")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
