"""The archive's configuration comes from the artifacts' provenance (fast, no pipeline run)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from piezofgm.io import artifacts

SCRIPT = Path(__file__).resolve().parents[1] / "workflow" / "scripts" / "archive.py"


@pytest.fixture(scope="module")
def archive():
    spec = importlib.util.spec_from_file_location("archive_script", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _artifact(path: Path, params: dict) -> None:
    ds = xr.Dataset({"x": (("i",), np.arange(3.0), {"units": "1", "long_name": "x"})},
                    coords={"i": ("i", np.arange(3), {"units": "1", "long_name": "index"})})
    path.parent.mkdir(parents=True, exist_ok=True)
    artifacts.write_netcdf(ds, path, config=params, title="t", source="stage test")


def _results(tmp_path, modes_b):
    results = tmp_path / "results"
    _artifact(results / "reduction" / "a.nc", {
        "modes": 2, "uncertainty": {"stiffness": 0.1}, "figure": "fig03",
        "config_paths": {"modes": "reduction.modes", "uncertainty": "reduction.uncertainty"}})
    _artifact(results / "closedloop" / "b.nc", {
        "modes": modes_b, "dt": 0.05,
        "config_paths": {"modes": "reduction.modes", "dt": "simulation.dt"}})
    artifacts.write_table([{"n": 2}], results / "tables" / "t.csv", None, title="t", source="stage t",
                          config={"physics": {"beam": {"length": 1.5}}, "config_paths": {"physics": ""}})
    return results


def test_the_resolved_config_is_the_union_of_what_the_artifacts_used(archive, tmp_path):
    results = _results(tmp_path, modes_b=2)
    path = archive.create(results, tmp_path / "out")
    with __import__("tarfile").open(path) as tar:
        resolved = json.loads(tar.extractfile("config/config.resolved.json").read())
    assert resolved == {"reduction": {"modes": 2, "uncertainty": {"stiffness": 0.1}},
                        "simulation": {"dt": 0.05}, "beam": {"length": 1.5}}
    assert path.name == f"piezofgm-{artifacts.config_digest(resolved)}.tar.gz"
    assert archive.verify(path) == []


def test_mixed_values_of_one_key_are_refused_naming_key_and_artifacts(archive, tmp_path):
    results = _results(tmp_path, modes_b=3)
    with pytest.raises(archive.ArchiveError) as err:
        archive.create(results, tmp_path / "out")
    assert str(err.value) == ("results built from different configurations: reduction.modes = "
                              "3 in results/closedloop/b.nc; 2 in results/reduction/a.nc")
    assert not (tmp_path / "out").exists()


def test_a_scenario_records_its_own_configuration_apart(archive, tmp_path):
    results = _results(tmp_path, modes_b=2)
    _artifact(results / "scenarios" / "four" / "closedloop" / "b.nc", {
        "modes": 4, "dt": 0.05, "config_paths": {"modes": "reduction.modes", "dt": "simulation.dt"}})
    path = archive.create(results, tmp_path / "out")
    with __import__("tarfile").open(path) as tar:
        resolved = json.loads(tar.extractfile("config/config.resolved.json").read())
    assert resolved["reduction"]["modes"] == 2
    assert resolved["scenario_configs"] == {"four": {"reduction": {"modes": 4}, "simulation": {"dt": 0.05}}}
    assert archive.verify(path) == []


def test_an_artifact_without_a_record_is_refused(archive, tmp_path):
    results = _results(tmp_path, modes_b=2)
    import netCDF4

    with netCDF4.Dataset(results / "closedloop" / "b.nc", "a") as ds:
        ds.delncattr("config_used")
    with pytest.raises(archive.ArchiveError, match=r"results/closedloop/b.nc: no config_used record"):
        archive.create(results, tmp_path / "out")


def test_config_used_names_only_mapped_params():
    used = artifacts.config_used({"n": 2.0, "modes": 2, "config_paths": {"modes": "reduction.modes"}})
    assert used == {"reduction": {"modes": 2}}
    with pytest.raises(KeyError, match="'dt'"):
        artifacts.config_used({"config_paths": {"dt": "simulation.dt"}})
