"""The Snakemake side of a stage script: its params as plain data, its CSV inputs, and its log.

Everything else a script needs is in the library: artifact writing and
provenance in :mod:`piezofgm.io.artifacts`, the job's log in :mod:`piezofgm.io.logs`.
"""

from __future__ import annotations

import csv
import logging

import xarray as xr

from piezofgm.io.artifacts import NON_STUDY_PARAMS, jsonable
from piezofgm.io.logs import stage_logger


def params_dict(snakemake) -> dict:
    """The job's ``params`` as a plain dict (positional params are dropped)."""
    return {k: jsonable(getattr(snakemake.params, k)) for k in snakemake.params.keys()}


def study_kwargs(params: dict, *drop: str) -> dict:
    """The params a study function takes: all but the code digest, the config paths and ``drop``."""
    return {k: v for k, v in params.items() if k not in NON_STUDY_PARAMS and k not in drop}


def csv_rows(paths) -> list[dict]:
    """The rows of the CSV files at ``paths`` (an input list, possibly empty), one file after the other."""
    rows: list[dict] = []
    for path in paths:
        with open(path, newline="") as fh:
            rows += list(csv.DictReader(fh))
    return rows


def stage_impulse(snakemake, params: dict) -> float:
    """The impulse a stage simulates: ``loads.impulse``, or, with ``loads.impulse_match``, the one the
    scope's lqr stage computed (its artifact is then the job's ``lqr`` input)."""
    if params.get("impulse_match") is None:
        return params["impulse"]
    from piezofgm.studies.lqr import recorded_impulse

    lqr = snakemake.input.lqr
    return recorded_impulse(xr.load_dataset(lqr if isinstance(lqr, str) else lqr[0]))


def get_logger(snakemake) -> logging.Logger:
    """The job's logger (:func:`piezofgm.io.logs.stage_logger`): its first ``log`` file and stderr."""
    log_file = snakemake.log[0] if len(snakemake.log) > 0 else None
    wildcards = getattr(snakemake, "wildcards", None)
    case = dict(wildcards.items()) if wildcards is not None else {}
    return stage_logger(log_file, getattr(snakemake, "rule", "?"), case)
