# Helpers of the assumption study (assumptions.smk): the scenarios of the map,
# the artifacts each contributes, and the best scenario chosen by the
# assumptions checkpoint. Included by assumptions.smk, after common.smk.
import csv

from piezofgm.studies.scenarios import expand_scenarios

# Scenario name -> its dotted overrides (scenario_defaults included); the paper case first.
# The scenarios in their order (the map's row order); each one's overrides sorted by
# key, so that a param of the map rules does not change when the keys of an unchanged
# scenario are written in another order (which would rerun the map).
MAP_OVERRIDES = {
    name: dict(sorted(over.items())) for name, over in expand_scenarios(config).items()
}
MAP_SCENARIOS = list(MAP_OVERRIDES)


def scenario_nref(name):
    """control.n_reference of a scenario (file-name text)."""
    return nstr(SCOPE_CONFIGS[scope_of(name)]["control"]["n_reference"])


def stability_artifact(name):
    """The stability artifact of a scenario, at its control.n_reference."""
    return f"{scope_of(name)}/stability/stability_n{scenario_nref(name)}.nc"


def map_feasible(name):
    """Whether a scenario's synthesis certified its controllers: scope_feasible(scope)
    of the scenario rules (it reads their synthesis checkpoint); every scenario
    counts as feasible in a workflow without it."""
    check = globals().get("scope_feasible")
    return True if check is None else check(scope_of(name))


def map_records(wildcards):
    """The synthesis artifacts of every scenario of the map (none in a workflow
    without the scenario rules): an input of the jobs that ask map_feasible, so
    that a rerun of the synthesis checkpoint plans them again."""
    records = globals().get("scope_records")
    if records is None:
        return []
    for s in MAP_SCENARIOS:
        map_feasible(s)  # waits for the checkpoint where an artifact is missing
    return [f for s in MAP_SCENARIOS for f in records(scope_of(s))]


def claims_of(name):
    """The claims table of a scenario."""
    return f"{scope_of(name)}/tables/claims.csv"


def figure_files(fig):
    """The files of a figure under results/figures, one per figures.formats."""
    return [f"{RESULTS}/figures/{fig}.{ext}" for ext in config["figures"]["formats"]]


def captioned_figure(fig, category, item=None):
    """The figure files, the PNG flagged for the report with the caption its job
    renders (that of the report item ``item``, default the figure's name)."""
    return [
        captioned_item(f, item or fig, category) if f.endswith(".png") else f
        for f in figure_files(fig)
    ]


def assumptions_ranking():
    """The ranking the assumptions checkpoint wrote. A job run on its own (cluster,
    sandbox) reads the ranking it was given: the checkpoint counts as complete only
    when all its outputs are there, and would otherwise be rerun inside the job."""
    path = f"{RESULTS}/tables/assumptions_ranking.csv"
    if workflow.remote_exec and Path(path).exists():
        return path
    return checkpoints.assumptions.get().output.ranking


def best_scenario_name():
    """The best scenario, from the ranking the assumptions checkpoint wrote."""
    with open(assumptions_ranking(), newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["best"] == "True"]
    return rows[0]["scenario"]


def best_figure_input(fig):
    """Input function of Fig. 5, 6 or 9 of the best scenario: its artifact and the ranking."""
    kind, stage = (
        ("thickness", "thickness") if fig == "fig05" else ("closedloop", "closedloop")
    )

    def inputs(wildcards):
        name = best_scenario_name()
        return {
            kind: f"{scope_of(name)}/{stage}/{stage}_n{scenario_nref(name)}.nc",
            "ranking": assumptions_ranking(),
        }

    return inputs


def joined_templates(*items):
    """Caption templates of several items, one after the other (a param)."""
    parts = [caption_template(item) for item in items]
    return lambda wildcards: "".join(part(wildcards) for part in parts)
