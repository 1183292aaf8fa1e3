"""The artifact writer (piezofgm.io.artifacts) and the stage scripts' Snakemake adapter (workflow/scripts/pipeline_io.py)."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

SCRIPTS = Path(__file__).resolve().parents[1] / "workflow" / "scripts"
sys.path.insert(0, str(SCRIPTS))

import pipeline_io  # noqa: E402
from piezofgm.io import artifacts  # noqa: E402


def _ds():
    return xr.Dataset(
        {"f": ("mode", np.array([1.0, 6.0]), {"units": "Hz", "long_name": "frequency"})},
        coords={"mode": ("mode", [1, 2], {"units": "1", "long_name": "mode number"})},
    )


def test_atomic_path_leaves_no_target_when_the_writer_fails(tmp_path):
    target = tmp_path / "a.nc"
    with pytest.raises(RuntimeError):
        with artifacts.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_a_killed_writer_leaves_no_target(tmp_path):
    # The process dies (no cleanup at all) in the middle of writing.
    target = tmp_path / "b.nc"
    code = textwrap.dedent(
        f"""
        import os, sys
        from piezofgm.io import artifacts
        with artifacts.atomic_path({str(target)!r}) as tmp:
            tmp.write_bytes(b"x" * 1000)
            os._exit(9)
        """
    )
    assert subprocess.run([sys.executable, "-c", code]).returncode == 9
    assert not target.exists()
    leftovers = list(tmp_path.glob(".b.nc.*.part"))
    assert len(leftovers) == 1
    # The next attempt at the same target removes the leftover.
    artifacts.write_netcdf(_ds(), target, config={}, title="t", source="s")
    assert target.exists() and not list(tmp_path.glob(".b.nc.*.part"))


def test_write_netcdf_requires_units_and_long_names(tmp_path):
    ds = _ds()
    del ds["f"].attrs["units"]
    with pytest.raises(ValueError, match="f: units"):
        artifacts.write_netcdf(ds, tmp_path / "c.nc", config={}, title="t", source="s")
    assert not (tmp_path / "c.nc").exists()


def test_write_netcdf_provenance_and_identical_bytes(tmp_path):
    cfg = {"beam": {"elements": 8}}
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    artifacts.write_netcdf(_ds(), a, config=cfg, title="t", source="modal")
    artifacts.write_netcdf(_ds(), b, config=cfg, title="t", source="modal")
    assert hashlib.sha256(a.read_bytes()).digest() == hashlib.sha256(b.read_bytes()).digest()
    with xr.open_dataset(a) as ds:
        assert ds.attrs["Conventions"].startswith("CF-")
        assert json.loads(ds.attrs["config"]) == cfg
        assert ds.attrs["config_digest"] == artifacts.config_digest(cfg)
        assert "numpy" in json.loads(ds.attrs["package_versions"])
        assert ds.attrs["git_revision"]


def test_run_times_are_not_stored(tmp_path):
    ds = _ds()
    ds.attrs["synthesis_info"] = json.dumps({"times.total": 1.3, "level": 2.0, "times": {"a": 1}})
    ds.attrs["elapsed_s"] = 3.0
    ds.attrs["settling_time_s"] = 8.4
    artifacts.write_netcdf(ds, tmp_path / "d.nc", config={}, title="t", source="s")
    with xr.open_dataset(tmp_path / "d.nc") as out:
        assert json.loads(out.attrs["synthesis_info"]) == {"level": 2.0}
        assert "elapsed_s" not in out.attrs
        assert out.attrs["settling_time_s"] == 8.4


def test_write_table_csv_markdown_and_sidecar(tmp_path):
    rows = [{"n": 0.0, "f_hz": 1.18721234}, {"n": 0.5, "f_hz": 1.0668}]
    csv, md = tmp_path / "t.csv", tmp_path / "t.md"
    artifacts.write_table(rows, csv, md, config={"a": 1}, title="Table", source="table1")
    assert csv.read_text().splitlines() == ["n,f_hz", "0,1.18721", "0.5,1.0668"]
    prov = json.loads((tmp_path / "t.csv.provenance.json").read_text())
    assert prov["source"] == "table1" and json.loads(prov["config"]) == {"a": 1}
    assert "| n | f_hz |" in md.read_text()


def test_save_figure_gives_the_same_bytes_twice(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    paths1 = [tmp_path / "f1.png", tmp_path / "f1.pdf"]
    paths2 = [tmp_path / "f2.png", tmp_path / "f2.pdf"]
    artifacts.save_figure(fig, paths1, dpi=50)
    artifacts.save_figure(fig, paths2, dpi=50)
    plt.close(fig)
    for p, q in zip(paths1, paths2):
        assert p.read_bytes() == q.read_bytes(), p.suffix


def test_failing_job_writes_its_traceback_to_the_log(tmp_path):
    log = tmp_path / "logs" / "job.log"
    code = textwrap.dedent(
        f"""
        import sys
        sys.path.insert(0, {str(SCRIPTS)!r})
        import pipeline_io
        class S:
            log = [{str(log)!r}]
        pipeline_io.get_logger(S).info("starting")
        raise RuntimeError("stage synthesis, kind robust, n = 2: infeasible")
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 1
    text = log.read_text()
    assert "starting" in text and "stage synthesis, kind robust, n = 2: infeasible" in text
    assert "Traceback" in text


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077])
def test_written_files_follow_the_umask(tmp_path, mask):
    # Every artifact goes through atomic_path: its temporary file must not
    # leave the result with mkstemp's private mode 0600.
    import os

    old = os.umask(mask)
    try:
        target = tmp_path / "r.nc"
        artifacts.write_netcdf(_ds(), target, config={}, title="t", source="s")
        with artifacts.atomic_path(tmp_path / "t.csv") as tmp:
            tmp.write_text("a\n")
    finally:
        os.umask(old)
    for f in (target, tmp_path / "t.csv"):
        assert f.stat().st_mode & 0o777 == 0o666 & ~mask


def test_csv_rows_reads_every_file_in_order_and_nothing_for_no_input(tmp_path):
    (tmp_path / "a.csv").write_text("claim,holds\nA,True\nB,\n")
    (tmp_path / "b.csv").write_text("claim,holds\nC,False\n")
    rows = pipeline_io.csv_rows([tmp_path / "a.csv", tmp_path / "b.csv"])
    assert rows == [{"claim": "A", "holds": "True"}, {"claim": "B", "holds": ""}, {"claim": "C", "holds": "False"}]
    assert pipeline_io.csv_rows([]) == []
