"""The HTML report, and the archive with its manifest and provenance."""

from __future__ import annotations

import csv
import importlib.util
import json
import re
import tarfile
from pathlib import Path

import pytest
import xarray as xr
from conftest import ROOT, artifacts, copy_run, read_config, run_snakemake

pytestmark = pytest.mark.pipeline


def _archive_module(wd):
    spec = importlib.util.spec_from_file_location("archive", wd / "workflow" / "scripts" / "archive.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def built(tiny_run, tmp_path_factory):
    return copy_run(tiny_run, tmp_path_factory.mktemp("report") / "wf")


def test_every_netcdf_carries_provenance_units_and_long_names(tiny_run):
    files = artifacts(tiny_run)
    assert files
    for rel in files:
        with xr.open_dataset(tiny_run / "results" / rel) as ds:
            for attr in ("Conventions", "title", "source", "config", "package_versions", "git_revision"):
                assert ds.attrs.get(attr), f"{rel}: no {attr}"
            json.loads(ds.attrs["config"])
            assert "numpy" in json.loads(ds.attrs["package_versions"])
            for name, var in {**ds.data_vars, **ds.coords}.items():
                assert "units" in var.attrs and "long_name" in var.attrs, f"{rel}: {name}"


TABLES = {"tables/table1.csv", "tables/claims.csv", "tables/control_comparison.csv"}


def test_every_table_has_a_provenance_sidecar(tiny_run):
    results = tiny_run / "results"
    tables = sorted(results.rglob("*.csv"))
    found = {p.relative_to(results).as_posix() for p in tables}
    assert TABLES <= found, f"tables not built: {sorted(TABLES - found)}"
    for csv in tables:
        side = csv.with_name(csv.name + ".provenance.json")
        assert side.exists(), f"{csv.name} has no provenance sidecar"
        prov = json.loads(side.read_text())
        for key in ("title", "source", "config", "package_versions", "git_revision"):
            assert key in prov, f"{side.name}: no {key}"


_STAMP = re.compile(r"20[0-9]{2}-[01][0-9]-[0-3][0-9][T ][0-2][0-9]:[0-5][0-9]")


def _texts(path):
    """The text a reader of ``path`` sees: a NetCDF file's attributes and string values."""
    if path.suffix != ".nc":
        return [path.read_text(errors="replace")]
    out = []
    with xr.open_dataset(path, decode_times=False) as ds:
        out += [str(v) for v in ds.attrs.values()]
        for var in {**ds.data_vars, **ds.coords}.values():
            out += [str(v) for v in var.attrs.values()]
            if var.dtype.kind in "OSU":
                out += [str(v) for v in var.values.ravel()]
    return out


def _clock_and_host_hits(results, hosts):
    """Files under ``results`` holding a wall-clock time or one of the host names (as a word)."""
    words = [re.compile(rf"(?<![A-Za-z0-9_-]){re.escape(h)}(?![A-Za-z0-9_-])") for h in hosts if h]
    hits = []
    for p in sorted(results.rglob("*")):
        if p.is_file() and p.suffix in {".nc", ".csv", ".md", ".json"} and "benchmarks" not in p.parts:
            for text in _texts(p):
                if _STAMP.search(text):
                    hits.append(f"{p.name} holds a timestamp")
                hits += [f"{p.name} holds the host name" for w in words if w.search(text)]
    return sorted(set(hits))


def _host_names():
    import socket

    return {socket.gethostname(), socket.getfqdn(), socket.gethostname().split(".")[0]}


def test_no_wall_clock_time_or_host_name_in_artifacts(tiny_run):
    hits = _clock_and_host_hits(tiny_run / "results", _host_names())
    assert not hits, hits


def test_the_host_name_check_finds_a_short_host_name(built, tmp_path):
    # Whatever its length: the check reads words of text, not raw bytes.
    import shutil

    results = tmp_path / "results"
    shutil.copytree(built / "results" / "tables", results / "tables")
    nc = artifacts(built)[0]
    (results / nc).parent.mkdir(parents=True, exist_ok=True)
    with xr.open_dataset(built / "results" / nc) as ds:
        ds.load().assign_attrs(source_host="vm").to_netcdf(results / nc)
    side = results / "tables" / "table1.csv.provenance.json"
    side.write_text(side.read_text().replace('"title"', '"host": "vm", "title"', 1))
    assert _clock_and_host_hits(results, {"vm"}) == [
        f"{Path(nc).name} holds the host name", "table1.csv.provenance.json holds the host name"]
    assert _clock_and_host_hits(results, {"vm-not-this-one"}) == []


def _caption_title(name):
    """The fixed opening words of the caption template workflow/report/<name>.rst: its
    first bold words up to a period, or, when its bold words are filled in by the job
    (figure_best.rst), its opening italic words."""
    text = (ROOT / "workflow" / "report" / f"{name}.rst").read_text()
    m = re.search(r"\*\*([^*{]+?\.)", text, re.S) or re.match(r"\*([^*{]+)\*", text)
    return " ".join(m[1].split())


# The caption templates a report item's job renders, where they are not the item's own
# workflow/report/<stem>.rst (assumptions.smk: the map figure is captioned as
# assumptions_map; a best-scenario figure joins figure_best.rst and its figure's template).
CAPTION_TEMPLATES = {
    "figures/assumptions.png": ["assumptions_map"],
    **{f"figures/{fig}_best.png": ["figure_best", fig] for fig in ("fig05", "fig06", "fig09")},
}
# Built files that are not report items: the ranking of the map's scenarios, which the
# assumptions checkpoint writes for the best-scenario figures.
NOT_REPORT_ITEMS = {"tables/assumptions_ranking.csv"}


def _report_captions(html):
    """{path: rendered caption} of the report's results (the JSON of its results script)."""
    start = html.index("var results = {") + len("var results = ")
    results, _ = json.JSONDecoder().raw_decode(html[start:])
    return {Path(path).as_posix(): res["caption"] or "" for path, res in results.items()}


def test_report_has_every_figure_and_table_with_its_caption(built):
    run_snakemake(built, "--report", "results/report.html")
    html = (built / "results" / "report.html").read_text(errors="replace")
    results = built / "results"
    items = sorted(p.relative_to(results).as_posix() for p in (results / "figures").glob("*.png"))
    items += sorted(p.relative_to(results).as_posix() for p in (results / "tables").glob("*.csv"))
    items = [i for i in items if i not in NOT_REPORT_ITEMS]
    assert items, "no figures or tables built"
    assert {"figures/fig05_best.png", "figures/stability_boundary.png", "tables/assumptions.csv"} <= set(items)
    captions = _report_captions(html)
    with open(results / "tables" / "assumptions_ranking.csv", newline="") as fh:
        best = [r["scenario"] for r in csv.DictReader(fh) if r["best"] == "True"][0]
    missing = []
    for item in items:
        found = [c for p, c in captions.items() if p == f"results/{item}" or p.endswith(f"/results/{item}")]
        caption = " ".join(found[0].split()) if found else ""
        templates = CAPTION_TEMPLATES.get(item, [Path(item).stem])
        words = [_caption_title(t) for t in templates]
        if item in {f"figures/{fig}_best.png" for fig in ("fig05", "fig06", "fig09")}:
            words.append(best)
        missing += [(item, w) for w in words if w not in caption]
    assert not missing, f"not in the report with their caption: {missing}"
    assert "Driven by" in html


def _leaves(tree, prefix=""):
    out = {}
    for k, v in tree.items():
        if isinstance(v, dict):  # an empty mapping: nothing used
            out.update(_leaves(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _resolved(path):
    with tarfile.open(path) as tar:
        return json.loads(tar.extractfile("config/config.resolved.json").read())


def test_archive_then_verify(built, tmp_path):
    archive = _archive_module(built)
    path = archive.create(built / "results", tmp_path)
    from piezofgm.studies.checks import check_pipeline_config

    # The resolved configuration is gathered from the artifacts; each of its
    # values is the run's (the config file the run was given, checked as the
    # Snakefile checks it), and it names the archive. A scenario's artifacts
    # record that scenario's configuration, under scenario_configs.<name>: each
    # of those values is the scenario's (the paper case with its overrides).
    from piezofgm.studies.scenarios import scenario_configs

    resolved = _resolved(path)
    given = check_pipeline_config(read_config(built))
    run = _leaves(given)
    built_scenarios = {p.name for p in (built / "results" / "scenarios").iterdir() if p.is_dir()}
    assert built_scenarios, "the run built no scenario"
    assert set(resolved.get("scenario_configs", {})) == built_scenarios
    run.update(_leaves({"scenario_configs": {n: c for n, c in scenario_configs(given).items()
                                             if n in built_scenarios}}))
    leaves = _leaves(resolved)
    assert {"beam.length", "reduction.modes", "montecarlo.samples", "simulation.dt"} <= set(leaves)
    for name in built_scenarios:
        assert f"scenario_configs.{name}.beam.length" in leaves
    assert {k: v for k, v in leaves.items() if run.get(k) != v} == {}
    assert path.name == f"piezofgm-{archive.artifacts.config_digest(resolved)}.tar.gz"
    assert archive.verify(path) == []
    with tarfile.open(path) as tar:
        names = set(tar.getnames())
        prov = json.loads(tar.extractfile("provenance.json").read())
    assert {"MANIFEST.sha256", "provenance.json", "config/config.resolved.json"} <= names
    assert {f"results/{r}" for r in artifacts(built)} <= names
    for key in ("package_versions", "git_revision", "platform", "archived_at"):
        assert key in prov
    # Through the command line too (what `make verify-archive FILE=...` runs).
    import subprocess
    import sys

    cli = [sys.executable, str(built / "workflow" / "scripts" / "archive.py"), "verify", str(path)]
    assert subprocess.run(cli, capture_output=True).returncode == 0


def _rewrite(path, dest, change):
    import io

    dest.parent.mkdir(parents=True, exist_ok=True)
    with tarfile.open(path) as src, tarfile.open(dest, "w:gz") as dst:
        for m in src.getmembers():
            data = change(m.name, src.extractfile(m).read())
            m.size = len(data)
            dst.addfile(m, io.BytesIO(data))
    return dest


def test_verify_detects_a_changed_member(built, tmp_path):
    archive = _archive_module(built)
    path = archive.create(built / "results", tmp_path)
    victim = f"results/{artifacts(built)[0]}"
    bad = _rewrite(path, tmp_path / "tampered" / path.name,
                   lambda name, data: data[:-1] + bytes([data[-1] ^ 1]) if name == victim else data)
    problems = archive.verify(bad)
    assert problems == [f"{victim}: checksum mismatch"]


def test_verify_checks_the_resolved_config_against_the_artifacts(built, tmp_path):
    # A resolved config (and manifest, and digest) rewritten consistently
    # still disagrees with what the archived artifacts record.
    archive = _archive_module(built)
    path = archive.create(built / "results", tmp_path)
    resolved = _resolved(path)
    resolved["reduction"]["modes"] += 1
    forged = (json.dumps(resolved, indent=2, sort_keys=True) + "\n").encode()
    digest = archive.artifacts.config_digest(resolved)
    members = {}

    def change(name, data):
        if name == "config/config.resolved.json":
            data = forged
        elif name == "provenance.json":
            prov = json.loads(data)
            prov["config_digest"] = digest
            data = (json.dumps(prov, indent=2, sort_keys=True) + "\n").encode()
        elif name == "MANIFEST.sha256":
            data = "".join(f"{archive._sha256(d)}  {n}\n" for n, d in members.items()).encode()
        members[name] = data
        return data

    bad = _rewrite(path, tmp_path / "forged" / f"piezofgm-{digest}.tar.gz", change)
    assert archive.verify(bad) == [
        "config/config.resolved.json is not the configuration the archived artifacts record"]


def _cli_verify(built, path):
    import subprocess
    import sys

    cli = [sys.executable, str(built / "workflow" / "scripts" / "archive.py"), "verify", str(path)]
    return subprocess.run(cli, capture_output=True, text=True)


def test_a_truncated_or_corrupt_archive_is_reported_in_one_line(built, tmp_path):
    archive = _archive_module(built)
    path = archive.create(built / "results", tmp_path)
    data = path.read_bytes()
    truncated = tmp_path / "truncated.tar.gz"
    truncated.write_bytes(data[: len(data) // 2])
    flipped = tmp_path / "flipped.tar.gz"
    flipped.write_bytes(data[:len(data) // 3] + bytes([data[len(data) // 3] ^ 0xFF]) + data[len(data) // 3 + 1:])
    for bad in (truncated, flipped):
        proc = _cli_verify(built, bad)
        lines = (proc.stdout + proc.stderr).strip().splitlines()
        assert proc.returncode == 1 and len(lines) == 1, lines
        assert lines[0].startswith(f"verify-archive: {bad}: ") and "Traceback" not in proc.stderr
    assert archive.verify(truncated)[0].startswith(f"cannot read {truncated}: truncated")


def test_a_renamed_archive_verifies_by_its_content(built, tmp_path):
    archive = _archive_module(built)
    path = archive.create(built / "results", tmp_path)
    renamed = tmp_path / "copy" / "my-results.tar.gz"
    renamed.parent.mkdir()
    renamed.write_bytes(path.read_bytes())
    assert archive.verify(renamed) == []
    assert _cli_verify(built, renamed).returncode == 0


@pytest.fixture(scope="module")
def mycase(built, tmp_path_factory):
    """The tiny run rebuilt with a --configfile overlay of 100 Monte Carlo samples."""
    wd = copy_run(built, tmp_path_factory.mktemp("mycase") / "wf")
    (wd / "mycase.yaml").write_text("montecarlo:\n  samples: 100\n")
    run_snakemake(wd, "--cores", "2", "--configfile", "mycase.yaml")
    return wd


def test_an_overlay_run_is_archived_with_the_values_its_artifacts_used(mycase, tmp_path):
    archive = _archive_module(mycase)
    path = archive.create(mycase / "results", tmp_path)
    assert _resolved(path)["montecarlo"]["samples"] == 100
    assert read_config(mycase)["montecarlo"]["samples"] != 100  # not the main config's value
    assert archive.verify(path) == []


def test_results_of_mixed_configurations_are_refused(mycase, tmp_path):
    # simulation.dt edited, then only the closed loop rebuilt: its artifact
    # used the new value, the Monte Carlo and LQR artifacts the old one.
    wd = copy_run(mycase, tmp_path / "wf")
    dt = read_config(wd)["simulation"]["dt"]
    (wd / "finer.yaml").write_text(f"montecarlo:\n  samples: 100\nsimulation:\n  dt: {dt / 2}\n")
    # (the target first: --configfile takes every word after it)
    run_snakemake(wd, "--cores", "1", "results/closedloop/closedloop_n2.nc", "--configfile", "finer.yaml")
    archive = _archive_module(wd)
    with pytest.raises(archive.ArchiveError) as err:
        archive.create(wd / "results", tmp_path / "out")
    lines = str(err.value).splitlines()
    assert len(lines) == 1, lines
    msg = lines[0]
    assert msg.startswith("results built from different configurations: simulation.dt = ")
    assert f"{dt / 2!r} in results/closedloop/closedloop_n2.nc" in msg
    assert f"{dt!r} in " in msg and "results/montecarlo/montecarlo_n2.nc" in msg
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


def test_makefile_has_archive_targets():
    text = (ROOT / "Makefile").read_text()
    assert re.search(r"^archive:", text, re.M) and re.search(r"^verify-archive:", text, re.M)
    assert "archive.py create" in text and "archive.py verify $(FILE)" in text
    assert "--config" not in text.split("archive.py create", 1)[1].splitlines()[0]
