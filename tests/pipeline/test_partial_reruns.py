"""An edit of config/config.yaml reruns exactly the stages it affects.

Each test copies the built tiny workflow (results and Snakemake metadata),
edits one key and asks Snakemake for a dry run. The expected set of rules
comes from the workflow's own rule graph (``--rulegraph``): the rules that
use the key, and every rule downstream of them, and nothing else.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import (
    copy_run,
    downstream,
    edit_config,
    figure_rules,
    planned_job_list,
    planned_jobs,
    read_config,
    require_rules,
    rule_outputs,
    run_snakemake,
    write_config,
)

pytestmark = pytest.mark.pipeline


@pytest.fixture
def wd(tiny_run, tmp_path):
    return copy_run(tiny_run, tmp_path / "wf")


def _plan(wd, edit):
    edit_config(wd, edit)
    return planned_jobs(wd)


def test_noop_rerun_plans_nothing(tiny_run):
    assert planned_jobs(tiny_run) == {}


def test_rewritten_config_with_same_values_plans_nothing(wd):
    # Same values, different key order and layout: no rerun.
    cfg = read_config(wd)
    reordered = {k: cfg[k] for k in reversed(list(cfg))}
    write_config(wd, reordered)
    assert planned_jobs(wd) == {}


def test_lqr_weight_reruns_lqr_and_its_readers_only(wd, graph_of_tiny_run):
    require_rules(wd, "lqr")

    def edit(c):
        c["lqr"]["q_scale"] *= 2.0

    jobs = _plan(wd, edit)
    assert set(jobs) == downstream(graph_of_tiny_run, "lqr"), jobs


def test_unused_lqr_weights_rerun_nothing(wd, graph_of_tiny_run):
    # With lqr.selection: matched the R values are searched, so the list
    # lqr.R is not used and an edit of it must not rerun anything.
    require_rules(wd, "lqr")

    def edit(c):
        assert c["lqr"]["selection"] == "matched"
        c["lqr"]["R"][0] *= 2.0

    assert _plan(wd, edit) == {}


def test_montecarlo_samples_reruns_montecarlo_and_its_readers_only(wd, graph_of_tiny_run):
    require_rules(wd, "montecarlo")

    def edit(c):
        c["montecarlo"]["samples"] += 5

    jobs = _plan(wd, edit)
    assert set(jobs) == downstream(graph_of_tiny_run, "montecarlo"), jobs


def test_piezo_e31_reruns_from_modal_on_but_not_materials(wd, graph_of_tiny_run):
    require_rules(wd, "materials", "modal")

    def edit(c):
        c["piezo"]["e31"] *= 1.1

    jobs = _plan(wd, edit)
    assert "materials" not in jobs, jobs
    expected = downstream(graph_of_tiny_run, "modal")
    assert expected <= set(jobs), sorted(expected - set(jobs))
    # Besides the modal stage, only stages that compute their own FE models
    # from the piezo data (the Fig. 2 sweep, Table 1) may rerun.
    allowed = downstream(graph_of_tiny_run, "modal", "sweep", "table1")
    assert set(jobs) <= allowed, sorted(set(jobs) - allowed)


def test_beam_elements_reruns_from_modal_on_but_not_materials(wd, graph_of_tiny_run):
    require_rules(wd, "materials", "modal")

    def edit(c):
        c["beam"]["elements"] = 10

    jobs = _plan(wd, edit)
    assert "materials" not in jobs, jobs
    assert downstream(graph_of_tiny_run, "modal") <= set(jobs)
    assert set(jobs) <= downstream(graph_of_tiny_run, "modal", "sweep", "table1")


def test_figure_style_reruns_figures_only(wd):
    figures = figure_rules(rule_outputs(wd))
    if not figures:
        pytest.skip("no figure rules in the workflow yet")

    def edit(c):
        c["figures"]["style"] = "classic"

    jobs = _plan(wd, edit)
    assert set(jobs) == figures, jobs


def test_figure_dpi_reruns_figures_only(wd):
    figures = figure_rules(rule_outputs(wd))
    if not figures:
        pytest.skip("no figure rules in the workflow yet")

    def edit(c):
        c["figures"]["dpi"] += 10

    jobs = _plan(wd, edit)
    assert jobs and set(jobs) <= figures, jobs


def test_new_control_n_adds_its_jobs_without_rerunning_other_n(wd):
    require_rules(wd, "modal", "reduction", "synthesis")
    old_n = {format(float(n), "g") for n in read_config(wd)["modal"]["n_values"]}

    def edit(c):
        c["modal"]["n_values"].append(5.0)
        c["control"]["n_values"].append(5.0)

    edit_config(wd, edit)
    jobs = planned_job_list(wd)
    per_n = [j for j in jobs if "n" in j["wildcards"]]
    assert per_n, jobs
    rerun_old = [j for j in per_n if j["wildcards"]["n"] in old_n]
    assert not rerun_old, rerun_old
    assert {j["rule"] for j in per_n} >= {"modal", "reduction", "synthesis"}


def test_rebuilt_upstream_with_identical_content_triggers_nothing(wd):
    require_rules(wd, "materials", "modal")
    targets = ["results/materials/materials.nc", "results/modal/modal_n2.nc"]
    before = {t: ((wd / t).read_bytes(), (wd / t).stat().st_mtime_ns) for t in targets}
    run_snakemake(wd, "--cores", "2", "--force", *targets)
    for t in targets:
        data, mtime = before[t]
        assert (wd / t).stat().st_mtime_ns > mtime, f"{t} was not rebuilt"
        assert (wd / t).read_bytes() == data, f"{t} changed content when rebuilt"
    assert planned_jobs(wd) == {}


def test_library_code_change_reruns_the_rules_importing_it(wd, monkeypatch):
    # A copy of the library, first identical (nothing to do), then with a
    # change in the plotting package: exactly the figure rules rerun.
    import shutil

    import conftest

    import piezofgm

    figures = figure_rules(rule_outputs(wd))
    if not figures:
        pytest.skip("no figure rules in the workflow yet")
    src = wd.parent / "lib"
    shutil.copytree(Path(piezofgm.__file__).parent, src / "piezofgm",
                    ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setitem(conftest.EXTRA_ENV, "PYTHONPATH", str(src))
    assert planned_jobs(wd) == {}
    init = src / "piezofgm" / "plotting" / "__init__.py"
    init.write_text(init.read_text() + "\n# a changed line\n")
    assert set(planned_jobs(wd)) == figures
