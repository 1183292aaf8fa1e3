"""The pipeline through the cluster-generic executor, one sandboxed process per job.

profiles/local-cluster submits every job to a local stand-in for a batch
system (profiles/local-cluster/submit.py) that runs it in a fresh directory
holding only the workflow sources and the job's declared inputs. The tiny
pipeline completes that way (its results are compared with a local run in
test_identical_and_resume.py), and a job that reads an undeclared file fails.
"""

from __future__ import annotations

import shutil

import pytest
from conftest import ROOT, planned_jobs, run_snakemake

pytestmark = pytest.mark.pipeline


def test_cluster_run_is_complete_and_up_to_date(cluster_run):
    assert planned_jobs(cluster_run) == {}
    outs = list((cluster_run / ".snakemake" / "local-cluster").glob("job*.out"))
    assert len(outs) >= 3, "jobs did not go through the submit script"


def test_cluster_run_builds_the_tiny_scenarios_from_their_own_submissions(cluster_run):
    # tiny_config.yaml has two scenarios: each is built, and no submission holds jobs of both
    names = ("uniform_low", "same")
    for name in names:
        assert (cluster_run / "results" / "scenarios" / name / "tables" / "claims.csv").is_file(), name
    outs = [p.read_text() for p in (cluster_run / ".snakemake" / "local-cluster").glob("job*.out")]
    # a job of a scenario names its scope among its wildcards; the map's jobs (assumptions,
    # stability_boundary) read every scenario's files but are jobs of no scenario
    per_scenario = {name: [t for t in outs if f"scope=results/scenarios/{name}\n" in t
                           or f"scope=results/scenarios/{name}," in t] for name in names}
    for name in names:
        assert len(per_scenario[name]) >= 10, f"{name}: {len(per_scenario[name])} submissions"
    assert not [t for t in per_scenario["same"] if t in per_scenario["uniform_low"]]


def test_undeclared_input_fails_in_the_sandbox(tmp_path):
    wd = tmp_path / "wf"
    (wd / "config").mkdir(parents=True)
    shutil.copytree(ROOT / "profiles", wd / "profiles")
    (wd / "workflow").mkdir()
    (wd / "results").mkdir()
    (wd / "results" / "undeclared.txt").write_text("read behind the workflow's back\n")
    (wd / "Snakefile").write_text(
        "rule all:\n"
        "    input:\n"
        '        "results/sneaky.txt",\n\n\n'
        "rule sneaky:\n"
        "    output:\n"
        '        "results/sneaky.txt",\n'
        "    shell:\n"
        '        "cat results/undeclared.txt > {output}"\n'
    )
    local = run_snakemake(wd, "-n", "--workflow-profile", "none")
    assert local.returncode == 0
    proc = run_snakemake(
        wd, "--profile", "profiles/local-cluster", "--workflow-profile", "none", check=False
    )
    assert proc.returncode != 0, "a job read an undeclared file in the sandbox"
    assert not (wd / "results" / "sneaky.txt").exists()
