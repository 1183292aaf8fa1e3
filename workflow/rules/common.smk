# Shared helpers of the stage files: artifact naming, code digests, targets,
# report captions. Every stage file is included after this one.
from pathlib import Path

from piezofgm.io import closure
from piezofgm.studies.scenarios import NAME_PATTERN, PAPER, scenario_configs

RESULTS = "results"
REPORT_DIR = "../report"  # relative to workflow/rules/, where captions are resolved
CONDA_ENV = "../envs/piezofgm.yaml"  # relative to workflow/rules/

# Every stage file appends the files the default target must build: the paper
# case's to FINAL_TARGETS (also the target `paper`), the scenarios' and the
# assumption study's, which read every scenario, to STUDY_TARGETS.
FINAL_TARGETS = []
STUDY_TARGETS = []


# Scenarios (config/README.md, "Scenarios"; piezofgm.studies.scenarios): the
# stages a scenario runs are the paper case's rules with the wildcard {scope},
# "results" for the paper case and "results/scenarios/<name>" for a scenario;
# their params are functions of the job's scope config (scope_config), so that
# an edit of one scenario's override reruns that scenario's affected jobs only.
SCENARIO_DIR = f"{RESULTS}/scenarios"
SCENARIOS = scenario_configs(config)  # name -> validated config, without the paper case
SCENARIO_SCOPE = rf"{SCENARIO_DIR}/{NAME_PATTERN}"


def scope_of(name):
    """The directory of a scenario's artifacts: results for the paper case."""
    return RESULTS if name == PAPER else f"{SCENARIO_DIR}/{name}"


SCOPE_CONFIGS = {RESULTS: config, **{scope_of(n): c for n, c in SCENARIOS.items()}}


def scope_config(wildcards):
    """The configuration of a job's scope (the paper case or one scenario)."""
    try:
        return SCOPE_CONFIGS[wildcards.scope]
    except KeyError:
        raise ValueError(
            f"{wildcards.scope} is not a scenario of the configuration "
            f"(scenarios: {', '.join(SCENARIOS) or 'none'})"
        ) from None


def scoped(fn):
    """A param of the job's scope config: ``scoped(lambda cfg: ...)``."""
    return lambda wildcards: fn(scope_config(wildcards))


def scope_n(scope):
    """The controller n values of a scope (file-name text): its control.n_values."""
    return [nstr(n) for n in SCOPE_CONFIGS[scope]["control"]["n_values"]]


wildcard_constraints:
    n=r"[0-9]+(\.[0-9]+)?(e[+-]?[0-9]+)?",
    kind="nominal|robust",
    scope=rf"{RESULTS}(/scenarios/{NAME_PATTERN})?",


def nstr(n):
    """Canonical text of a volume-fraction index in file names (2.0 -> '2')."""
    return format(float(n), "g")


SCRIPTS_DIR = Path(workflow.basedir) / "workflow" / "scripts"


def code_digest(script):
    """Digest of the code a rule runs (its params change, so it reruns, when that changes).

    The code is the script workflow/scripts/<script> and the import closure of
    the piezofgm modules (and of pipeline_io) it imports, found by reading
    their import statements (piezofgm.io.closure): the study function, the
    library below it and the artifact writer are all covered, with no list
    kept by hand.
    """
    return closure.code_digest([SCRIPTS_DIR / script], search_path=[SCRIPTS_DIR])


def config_paths(**paths):
    """Where the config values among a rule's params come from: {param: dotted key path}.

    Every rule writing an artifact passes ``config_paths=config_paths(modes=
    "reduction.modes", beam="beam", ...)``: the artifact's provenance then
    records the values in the shape of the run's configuration
    (piezofgm.io.artifacts.config_used), which the archive gathers into the
    run's resolved configuration and checks for mixed values. Params the
    stage computes itself (a figure name, a derived list) are not named;
    the empty path names a param holding several whole sections.
    A path that is not a key of the configuration is refused here, at parse time.
    """
    for name, path in paths.items():
        node = config
        for key in path.split(".") if path else []:
            if not isinstance(node, dict) or key not in node:
                raise ValueError(
                    f"config_paths({name}={path!r}): {path} is not a config key"
                )
            node = node[key]
    return paths


def report_item(path, caption, category, subcategory=None, labels=None):
    """Flag an output for `snakemake --report` with its caption.

    Parameters
    ----------
    path : str
        The output file (a figure's PNG, a table's CSV).
    caption : str
        Name of the caption file workflow/report/<caption>.rst (e.g. "fig05"),
        which says what the item shows and which config values drive it.
    category, subcategory : str
        Grouping in the report ("Modal analysis", "Control", "Robustness",
        "Tables").
    labels : dict, optional
        Labels of the item in the report.
    """
    return report(
        path,
        caption=f"{REPORT_DIR}/{caption}.rst",
        category=category,
        subcategory=subcategory,
        labels=labels,
    )


# Short name kept for the figure rules.
report_fig = report_item
