"""No spurious differences: clean runs agree, and a killed run resumes to the same results.

* Two clean runs of the tiny pipeline (one local, one through the
  cluster-generic executor, see test_cluster_generic.py) give identical data
  and attributes in every NetCDF (compared with xarray) and identical tables.
* A run killed with SIGKILL in the middle of rebuilding one scenario
  (Snakemake gets no chance to clean up, so only the atomic writes protect the
  outputs) leaves no file that looks complete but is not; rerunning completes it, and the results equal a
  clean run's.
"""

from __future__ import annotations

import shutil

import pytest
import xarray as xr
from conftest import (
    artifacts,
    copy_run,
    final_targets_missing,
    kill_group,
    run_snakemake,
    start_snakemake,
    tail,
    wait_for,
)

pytestmark = pytest.mark.pipeline


def assert_same_results(a, b):
    """Every NetCDF identical (values, dims, attrs), tables byte-equal, same file set."""
    nc_a, nc_b = artifacts(a), artifacts(b)
    assert nc_a, "no NetCDF artifacts"
    assert nc_a == nc_b
    for rel in nc_a:
        with xr.open_dataset(a / "results" / rel) as da, xr.open_dataset(b / "results" / rel) as db:
            assert da.identical(db), f"{rel} differs"
    tables_a = artifacts(a, "tables/*") + artifacts(a, "claims/*")
    assert tables_a == artifacts(b, "tables/*") + artifacts(b, "claims/*")
    for rel in tables_a:
        assert (a / "results" / rel).read_bytes() == (b / "results" / rel).read_bytes(), rel
    figs = artifacts(a, "figures/*")
    assert figs == artifacts(b, "figures/*")


def test_two_clean_runs_are_identical(tiny_run, cluster_run):
    assert_same_results(tiny_run, cluster_run)


def _valid(path):
    """A file under its final name is complete (readable to its end)."""
    if path.suffix == ".nc":
        with xr.open_dataset(path) as ds:
            ds.load()
    elif path.suffix == ".png":
        assert path.read_bytes().endswith(b"IEND\xaeB`\x82"), path
    elif path.suffix == ".pdf":
        assert b"%%EOF" in path.read_bytes()[-64:], path


def test_killed_run_resumes_to_the_clean_result(tiny_run, tmp_path):
    # The tiny run with one scenario's results removed: its jobs (a third of the DAG, every
    # kind of stage) and the map after them are to be rebuilt. The run is killed once the
    # first of them are written, in the middle of that part of the DAG.
    wd = copy_run(tiny_run, tmp_path / "wf")
    scope = wd / "results" / "scenarios" / "same"
    shutil.rmtree(scope)
    proc = start_snakemake(wd, "--cores", "2")
    started = wait_for(lambda: len(list(scope.rglob("*.nc"))) >= 2 or proc.poll() is not None, timeout=300)
    kill_group(proc)
    out = proc.stdout.read()
    assert started and proc.returncode != 0, "the run finished before it could be killed:\n" + tail(out)
    assert final_targets_missing(wd), "nothing left to do after the kill"
    for p in (wd / "results").rglob("*"):
        if p.is_file() and not p.name.endswith(".part"):
            _valid(p)
    # A killed Snakemake leaves its lock (it cannot tell a crash from a
    # concurrent run): the user removes it, then reruns.
    locked = run_snakemake(wd, "--cores", "2", check=False)
    assert locked.returncode != 0 and "--unlock" in locked.stdout + locked.stderr
    run_snakemake(wd, "--unlock")
    run_snakemake(wd, "--cores", "2")
    assert not list((wd / "results").rglob(".*.part")), "temporary files left behind"
    assert_same_results(tiny_run, wd)
