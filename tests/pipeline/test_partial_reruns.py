"""An edit of config/config.yaml reruns exactly the stages it affects.

Each test copies the built tiny workflow (results and Snakemake metadata),
edits one key and asks Snakemake for a dry run. The expected sets of rules
are written down here from the table "Which rules rerun after an edit" of
docs/reruns.md (what each stage reads), not derived from the workflow's own
rule graph, so a wrong dependency in a rule file fails a test instead of
moving its expectation; ``test_expected_sets_are_the_docs_table`` keeps this
file and that table the same.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import (
    ROOT,
    copy_run,
    edit_config,
    planned_job_list,
    planned_jobs,
    read_config,
    require_rules,
    run_snakemake,
    write_config,
)

pytestmark = pytest.mark.pipeline

FIGURES = {f"figure_fig{i:02d}" for i in range(1, 13)}
_FROM_MODAL = {"modal", "table1", "reduction", "synthesis", "closedloop", "thickness", "control_claims",
               "lqr", "montecarlo", "margins", "margins_check", "tables"} | (FIGURES - {"figure_fig01", "figure_fig02"})

# The tiny run's scenarios (tiny_config.yaml) inherit every key they do not override, so a paper-case
# edit reruns their jobs too (same rules, their tables: scenario_tables; the map's stability per scope),
# and the assumption map, the stability boundary, the best scenario's figures and the findings, which read
# every scenario.
SCENARIO_RULES = {"scenario_tables", "stability"}
MAP = {"assumptions", "stability_boundary", "figure_fig05_best", "figure_fig06_best", "figure_fig09_best",
       "findings"}
# an edit of one scenario's override: that scenario's jobs from the modal stage on, and the map
_SCENARIO_FROM_MODAL = {"modal", "reduction", "synthesis", "closedloop", "lqr", "montecarlo", "margins",
                        "margins_check", "control_claims", "scenario_tables", "stability"}

# docs/reruns.md, "Which rules rerun after an edit of the paper case".
EXPECTED = {
    "beam.elements": _FROM_MODAL | {"sweep", "figure_fig02"} | SCENARIO_RULES | MAP,
    "piezo.e31": _FROM_MODAL | SCENARIO_RULES | MAP,
    "lqr.q_scale": {"lqr", "montecarlo", "margins", "margins_check", "tables", "figure_fig08", "figure_fig11",
                    "figure_fig12"} | SCENARIO_RULES | MAP,
    "lqr.R": set(),
    # the paper case's damping is modal_ratios: the uniform ratio is not passed to any rule
    # (uniform_low sets its own ratio, same keeps modal_ratios)
    "damping.ratio": set(),
    # the margins do not read the Monte Carlo: only the check of the samples against them reruns;
    # neither does the stability stage (nor, so, the boundary)
    "montecarlo.samples": {"montecarlo", "margins_check", "tables", "figure_fig08", "scenario_tables"}
                          | (MAP - {"stability_boundary"}),
    "figures.style": FIGURES | MAP,
    "figures.dpi": FIGURES | MAP,
    # the code digest of a rule covers the import closure of its script: stability.py imports
    # piezofgm.studies.stability, which draws the boundary with piezofgm.plotting; table1.py and
    # tables.py (rules table1, tables, scenario_tables) import piezofgm.studies.captions, which
    # imports piezofgm.studies.assumptions and .stability (the map's caption values)
    "src/piezofgm/plotting/": FIGURES | MAP | {"table1", "tables", "scenario_tables", "stability"},
    "scenarios.uniform_low.damping.ratio": _SCENARIO_FROM_MODAL | MAP,
}
ALL_RULES = _FROM_MODAL | FIGURES | {"materials", "sweep"} | SCENARIO_RULES | MAP


def _docs_table() -> dict[str, set[str]]:
    """Rows of the rerun table of docs/reruns.md: edited key -> rules named as rerunning."""
    text = (ROOT / "docs" / "reruns.md").read_text()
    start = text.index("| edit | rules that rerun |")
    rows = {}
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        edit, rules = [c.strip() for c in line.strip("|").split("|")]
        rules = rules.split("(not")[0].split("(the")[0]
        named = set(re.findall(r"`(\w+)`", rules))
        for a, b in re.findall(r"`figure_fig(\d+)` to `figure_fig(\d+)`", rules):
            named |= {f"figure_fig{i:02d}" for i in range(int(a), int(b) + 1)}
        for key in re.findall(r"`([\w./]+)`", edit.split("(")[0]):
            rows[key] = named
    return rows


def test_expected_sets_are_the_docs_table():
    assert _docs_table() == EXPECTED


@pytest.fixture
def wd(tiny_run, tmp_path):
    return copy_run(tiny_run, tmp_path / "wf")


def _plan(wd, edit):
    edit_config(wd, edit)
    return planned_jobs(wd)


def test_the_workflow_has_the_rules_of_the_table(tiny_run):
    require_rules(tiny_run, *sorted(ALL_RULES))


def test_noop_rerun_plans_nothing(tiny_run):
    assert planned_jobs(tiny_run) == {}


def test_rewritten_config_with_same_values_plans_nothing(wd):
    # Same values, different key order and layout: no rerun.
    cfg = read_config(wd)
    reordered = {k: cfg[k] for k in reversed(list(cfg))}
    write_config(wd, reordered)
    assert planned_jobs(wd) == {}


def _edit(key, change):
    def edit(c):
        *sections, name = key.split(".")
        node = c
        for section in sections:
            node = node[section]
        node[name] = change(node[name])

    return edit


@pytest.mark.parametrize(
    "key, change",
    [
        ("lqr.q_scale", lambda v: v * 2.0),
        ("lqr.R", lambda v: [v[0] * 2.0, *v[1:]]),
        ("damping.ratio", lambda v: v * 0.5),
        ("montecarlo.samples", lambda v: v + 5),
        ("piezo.e31", lambda v: v * 1.1),
        ("beam.elements", lambda v: 10),
        ("figures.style", lambda v: "classic"),
        ("figures.dpi", lambda v: v + 10),
        ("scenarios.uniform_low.damping.ratio", lambda v: v * 0.8),
    ],
)
def test_an_edit_reruns_the_rules_of_the_docs_table(wd, key, change):
    cfg = read_config(wd)
    # The rows are for the paper case's choices.
    assert cfg["lqr"]["selection"] == "matched" and cfg["piezo"]["sensor_stiffening"] is False
    assert cfg["damping"]["method"] == "modal_ratios"
    assert cfg["beam"]["elements"] != 10
    jobs = _plan(wd, _edit(key, change))
    assert set(jobs) == EXPECTED[key], (
        f"missing {sorted(EXPECTED[key] - set(jobs))}, unexpected {sorted(set(jobs) - EXPECTED[key])}"
    )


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
    # change in the plotting package: exactly the rules whose code imports it rerun.
    import shutil

    import conftest

    import piezofgm

    src = wd.parent / "lib"
    shutil.copytree(Path(piezofgm.__file__).parent, src / "piezofgm",
                    ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setitem(conftest.EXTRA_ENV, "PYTHONPATH", str(src))
    assert planned_jobs(wd) == {}
    init = src / "piezofgm" / "plotting" / "__init__.py"
    init.write_text(init.read_text() + "\n# a changed line\n")
    assert set(planned_jobs(wd)) == EXPECTED["src/piezofgm/plotting/"]
