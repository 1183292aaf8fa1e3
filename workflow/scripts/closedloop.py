"""Stage `closedloop` (one n): impulse and frequency responses, open and closed loop."""

import xarray as xr

import pipeline_io
from piezofgm.io import artifacts
from piezofgm.studies.closedloop import closed_loop_responses


def main(snakemake):
    pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    n = float(snakemake.wildcards.n)
    controllers = {kind: xr.load_dataset(getattr(snakemake.input, kind)) for kind in ("nominal", "robust")}
    kwargs = {**pipeline_io.study_kwargs(params, "impulse_match"), "impulse": pipeline_io.stage_impulse(snakemake, params)}
    ds = closed_loop_responses(xr.load_dataset(snakemake.input.modal), controllers, **kwargs)
    artifacts.write_netcdf(ds, snakemake.output[0], config=params,
                           title=f"Open- and closed-loop responses, n = {n:g}", source="closedloop")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
