"""Scenarios: named readings of the assumptions the paper leaves unsaid.

A configuration may carry three sections besides the paper case's keys:

``scenarios``
    ``name -> overrides``: a nested partial configuration (the shape of
    ``config/config.yaml``) changing any keys of the paper case.
``scenario_grids``
    ``grid -> {dotted.key: [values, ...]}``: the product of the values,
    one scenario per point. A point's name is the grid's name followed by
    ``_<dotted.key>=<value>`` for every key with more than one value, in the
    order given (``uniform_damping.ratio=0.002_control.effort_weight=3e-08``);
    keys with one value are the same in every point, and the grid's name
    says them. Numbers are written as ``format(v, "g")``, booleans as
    ``true``/``false``.
``scenario_defaults``
    A nested partial configuration applied under every scenario's own
    overrides (to keep scenarios cheap, e.g. ``control.n_values: [2.0]``).
``study``
    ``scenarios: all | none | [names]``: which of them a run builds
    (:func:`select_scenarios`); an overlay cannot remove the sections above
    (overlays merge key by key), but it can set ``study: {scenarios: none}``.

The paper case is the scenario ``paper`` with no overrides; its artifacts
stay under ``results/``, a scenario's under ``results/scenarios/<name>/``.
A scenario's configuration is the paper case with ``scenario_defaults`` and
then its overrides merged on top (:func:`piezofgm.config.merge_config`);
it is validated like the main configuration, and every error names the
scenario and the key.
"""

from __future__ import annotations

import itertools
import re
from typing import TYPE_CHECKING, Any, Mapping, Sequence

from piezofgm.config import ConfigError, merge_config, raise_problems, validate_config

if TYPE_CHECKING:  # the Snakefile imports this module: no xarray at planning time
    import xarray as xr

__all__ = ["PAPER", "SCENARIO_KEYS", "NAME_PATTERN", "expand_scenarios", "select_scenarios",
           "scenario_config", "scenario_configs", "flatten", "nest", "infeasible_tables", "NO_COMPARISON"]

#: Name of the paper case among the scenarios.
PAPER = "paper"
#: The configuration sections that define or select scenarios (not keys of a scenario).
SCENARIO_KEYS = ("scenarios", "scenario_grids", "scenario_defaults", "study")
#: Characters of a scenario name (it is a directory name and a wildcard value).
NAME_PATTERN = r"[A-Za-z0-9_.=+-]+"

#: Stages that do not run per scenario: their keys' cross-key rules are not checked there.
_PAPER_ONLY_SECTIONS = ("figures", "table1", "sweep")


def flatten(tree: Mapping, prefix: str = "") -> dict[str, Any]:
    """A nested mapping as ``{dotted.key: value}`` (lists and scalars are leaves).

    Examples
    --------
    >>> flatten({"damping": {"method": "uniform", "ratio": 0.002}, "control": {}})
    {'damping.method': 'uniform', 'damping.ratio': 0.002}
    """
    out: dict[str, Any] = {}
    for k, v in tree.items():
        path = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten(v, path + "."))
        else:
            out[path] = v
    return out


def nest(flat: Mapping[str, Any]) -> dict:
    """``{dotted.key: value}`` as a nested mapping (the inverse of :func:`flatten`).

    Examples
    --------
    >>> nest({"damping.method": "uniform", "damping.ratio": 0.002})
    {'damping': {'method': 'uniform', 'ratio': 0.002}}
    """
    out: dict = {}
    for path, value in flat.items():
        node = value
        for key in reversed(path.split(".")):
            node = {key: node}
        out = merge_config(out, node)
    return out


def _value_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return format(value, "g")
    return str(value)


def _grid_points(grid: str, keys: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The named points of one grid (``scenario_grids.<grid>``)."""
    where = f"scenario_grids.{grid}"
    if not isinstance(keys, Mapping) or not keys:
        raise ConfigError(where, "is an empty grid: give at least one dotted key with a list of values")
    for key, values in keys.items():
        if not isinstance(values, list) or not values:
            raise ConfigError(f"{where}.{key}", f"must be a non-empty list of values, got {values!r}")
        if any(isinstance(v, (Mapping, list)) for v in values):
            raise ConfigError(f"{where}.{key}", f"values must be numbers, strings or booleans, got {values!r}")
        if len({_value_text(v) for v in values}) != len(values):
            raise ConfigError(f"{where}.{key}", f"has repeated values {values!r} (two points of one name)")
    points = {}
    for combo in itertools.product(*keys.values()):
        point = dict(zip(keys, combo))
        name = grid + "".join(f"_{k}={_value_text(v)}" for k, v in point.items() if len(keys[k]) > 1)
        points[name] = point
    return points


def _check_name(name: str, where: str) -> None:
    if not isinstance(name, str) or not re.fullmatch(NAME_PATTERN, name):
        raise ConfigError(where, f"gives the scenario name {name!r}: a name is made of letters, digits "
                                 "and _ . = + - only (it names a directory)")
    if name == PAPER:
        raise ConfigError(where, f"gives the scenario name {PAPER!r}, which is the paper case "
                                 "(results/, no overrides): two scenarios of one name")


def expand_scenarios(config: Mapping) -> dict[str, dict[str, Any]]:
    """The scenarios a run builds, with their overrides (those ``study.scenarios`` selects).

    Parameters
    ----------
    config : mapping
        A configuration, possibly with ``scenarios``, ``scenario_grids`` and
        ``scenario_defaults`` (missing sections are empty).

    Returns
    -------
    dict
        ``name -> {dotted.key: value}``: ``paper`` first with ``{}``, then the
        named scenarios in their order, then the points of every grid, less
        those ``study.scenarios`` leaves out (:func:`select_scenarios`). Each
        scenario's overrides are ``scenario_defaults`` with its own on top.

    Raises
    ------
    piezofgm.config.ConfigError
        For an empty grid (no keys, or a key without values), a name that
        is not a file name or is ``paper``, or two scenarios of one name
        (a named scenario and a grid point, or two grids' points), or a
        name of ``study.scenarios`` that is neither a scenario nor a grid;
        the message names the section and the scenario. The overrides
        themselves are checked by :func:`scenario_config`.

    Examples
    --------
    >>> cfg = {"scenario_defaults": {"control": {"n_values": [2.0]}},
    ...        "scenario_grids": {"uniform": {"damping.method": ["uniform"],
    ...                                       "damping.ratio": [0.001, 0.01]}}}
    >>> for name, over in expand_scenarios(cfg).items():
    ...     print(name, over)
    paper {}
    uniform_damping.ratio=0.001 {'control.n_values': [2.0], 'damping.method': 'uniform', 'damping.ratio': 0.001}
    uniform_damping.ratio=0.01 {'control.n_values': [2.0], 'damping.method': 'uniform', 'damping.ratio': 0.01}
    """
    named = config.get("scenarios") or {}
    grids = config.get("scenario_grids") or {}
    defaults = flatten(config.get("scenario_defaults") or {})
    out: dict[str, dict[str, Any]] = {PAPER: {}}
    origin: dict[str, str] = {}
    for name, over in named.items():
        _check_name(name, f"scenarios.{name}")
        if not isinstance(over, Mapping):
            raise ConfigError(f"scenarios.{name}", f"must be a mapping of overrides, got {over!r}")
        out[name] = {**defaults, **flatten(over)}
        origin[name] = f"scenarios.{name}"
    for grid, keys in grids.items():
        for name, point in _grid_points(grid, keys).items():
            _check_name(name, f"scenario_grids.{grid}")
            if name in out:
                raise ConfigError(f"scenario_grids.{grid}", f"gives the scenario {name!r}, also given by "
                                                            f"{origin[name]}: two scenarios of one name")
            out[name] = {**defaults, **point}
            origin[name] = f"scenario_grids.{grid}"
    keep = select_scenarios(config, origin)
    return {name: over for name, over in out.items() if name == PAPER or name in keep}


def select_scenarios(config: Mapping, origin: Mapping[str, str]) -> list[str]:
    """The scenarios ``study.scenarios`` selects, in their order.

    Parameters
    ----------
    config : mapping
        A configuration; a missing ``study`` section selects every scenario.
    origin : mapping
        Every scenario's name -> where it comes from (``scenarios.<name>`` or
        ``scenario_grids.<grid>``), in order.

    Returns
    -------
    list of str
        ``all``: every name; ``none``: none (the paper case alone); a list:
        the scenarios it names, a grid's name standing for all its points.

    Raises
    ------
    piezofgm.config.ConfigError
        For another text than ``all`` or ``none``, or a listed name that is
        neither a scenario nor a grid (naming the known ones).

    Examples
    --------
    >>> origin = {"impulse": "scenarios.impulse", "w_a=1": "scenario_grids.w", "w_a=2": "scenario_grids.w"}
    >>> select_scenarios({"study": {"scenarios": ["w"]}}, origin)
    ['w_a=1', 'w_a=2']
    >>> select_scenarios({"study": {"scenarios": "none"}}, origin)
    []
    >>> select_scenarios({"study": {"scenarios": ["impulse", "w_a=3"]}}, origin)
    Traceback (most recent call last):
    ...
    piezofgm.config.ConfigError: study.scenarios[1] names no scenario or grid: 'w_a=3'; scenarios: impulse, w_a=1, w_a=2; grids: w
    """
    chosen = (config.get("study") or {}).get("scenarios", "all")
    if isinstance(chosen, str):
        if chosen not in ("all", "none"):
            raise ConfigError("study.scenarios", f"must be all, none or a list of scenario or grid names, "
                                                 f"got {chosen!r}")
        return list(origin) if chosen == "all" else []
    grids = {where.split(".", 1)[1] for where in origin.values() if where.startswith("scenario_grids.")}
    grids |= set(config.get("scenario_grids") or {})
    picked = set()
    for i, name in enumerate(chosen):
        if name in origin:
            picked.add(name)
        elif name in grids:
            picked |= {s for s, where in origin.items() if where == f"scenario_grids.{name}"}
        else:
            raise ConfigError(f"study.scenarios[{i}]", f"names no scenario or grid: {name!r}; scenarios: "
                                                       f"{', '.join(origin) or 'none'}; grids: "
                                                       f"{', '.join(sorted(grids)) or 'none'}")
    return [name for name in origin if name in picked]


def _base(config: Mapping) -> dict:
    return {k: v for k, v in config.items() if k not in SCENARIO_KEYS}


def _scenario_problems(cfg: Mapping) -> list[tuple[str, str]]:
    """The pipeline's cross-key rules for the stages a scenario runs (no figures, Table 1 or sweep;
    its modal artifacts are those of its control.n_values)."""
    from piezofgm.studies.checks import pipeline_problems

    probe = merge_config(cfg, {"modal": {"n_values": list(cfg["control"]["n_values"])}})
    return [(p, m) for p, m in pipeline_problems(probe)
            if p.split(".")[0] not in _PAPER_ONLY_SECTIONS]


def _resolved(base: Mapping, name: str, overrides: Mapping[str, Any]) -> dict:
    where = f"scenario {name!r}"
    nested = nest(overrides)
    inner = sorted(set(nested) & set(SCENARIO_KEYS))
    if inner:
        raise ConfigError(f"{where}:", f"{inner[0]} cannot be set inside a scenario")
    try:
        cfg = validate_config(merge_config(base, nested))
        raise_problems(_scenario_problems(cfg))
    except ConfigError as err:
        raise ConfigError(f"{where}:", err.problems[0], [f"{where}: {p}" for p in err.problems[1:]]) from None
    return cfg


def scenario_config(config: Mapping, name: str) -> dict:
    """The validated configuration of one scenario.

    Parameters
    ----------
    config : mapping
        A complete configuration (every key of ``config/config.yaml``) with
        its scenario sections.
    name : str
        A scenario of :func:`expand_scenarios`, or ``paper``.

    Returns
    -------
    dict
        The paper case with the scenario's overrides (``scenario_defaults``
        included), validated against the schema and the cross-key rules of
        the stages a scenario runs, without the scenario sections. For
        ``paper``: the paper case itself.

    Raises
    ------
    piezofgm.config.ConfigError
        If the scenario is unknown, or an override is an unknown key or an
        invalid value; the message names the scenario and the key.

    Examples
    --------
    >>> from piezofgm.config import default_config
    >>> cfg = {**default_config(), "scenario_grids": {},
    ...        "scenarios": {"low": {"damping": {"method": "uniform", "ratio": 0.002}}}}
    >>> scenario_config(cfg, "low")["damping"]["ratio"]
    0.002
    >>> cfg["scenarios"]["low"]["damping"]["ratoi"] = 0.1
    >>> scenario_config(cfg, "low")
    Traceback (most recent call last):
    ...
    piezofgm.config.ConfigError: scenario 'low': damping.ratoi is not a known key (did you mean 'ratio'?); damping accepts: a, b, method, modes, ratio, ratios
    """
    scenarios = expand_scenarios(config)
    if name not in scenarios:
        raise ConfigError("scenarios", f"has no scenario {name!r}; known: {', '.join(scenarios)}")
    base = _base(config)
    if name == PAPER:
        return validate_config(base)
    return _resolved(base, name, scenarios[name])


def scenario_configs(config: Mapping) -> dict[str, dict]:
    """Every scenario's validated configuration (``paper`` excluded), in the order of :func:`expand_scenarios`.

    Raises
    ------
    piezofgm.config.ConfigError
        At the first bad scenario, naming it and the key.

    Examples
    --------
    >>> from piezofgm.config import default_config
    >>> cfg = {**default_config(), "scenarios": {},
    ...        "scenario_grids": {"w": {"control.effort_weight": [1e-8, 3e-8]}}}
    >>> list(scenario_configs(cfg))
    ['w_control.effort_weight=1e-08', 'w_control.effort_weight=3e-08']
    """
    base = _base(config)
    return {name: _resolved(base, name, over)
            for name, over in expand_scenarios(config).items() if name != PAPER}


#: The caption of both tables of a scope whose designs found no verified controller.
NO_COMPARISON = ("No controller comparison: a design of this scenario found no verified controller "
                 "(claims.csv states which, and why).\n")


def infeasible_tables(records: Sequence[xr.Dataset], fragment: Sequence[Mapping[str, Any]] = ()):
    """The tables of a scope in which a design found no verified controller.

    Parameters
    ----------
    records : sequence of xarray.Dataset
        The scope's synthesis artifacts (``control.on_infeasible: record``):
        controllers and records with ``feasible`` = 0 and the ``reason``.
    fragment : sequence of mapping, optional
        The rows of the scope's ``control_claims`` stage
        (:func:`piezofgm.studies.claims.control_claims`: the claims of the
        designs that have a controller, and the truncation bounds), if it was
        built; empty for none.

    Returns
    -------
    (Table, Table)
        The control comparison (no rows: there is no controller to compare)
        and the claims: one row per design, ``<kind> controller certified
        (LMI search), n = <n>``: True with a controller, False only where the
        record proves that none exists (outcome ``infeasible``), not evaluated
        (empty) for the undecided outcomes; the reason in the metric. Then
        the rows of ``fragment`` as they are (``paper_value`` empty): where the
        nominal design has a controller and the robust one has none, the
        nominal claims of Figs. 5-6 keep their verdicts.

    Examples
    --------
    >>> from piezofgm.studies.synthesis_records import infeasible_record
    >>> proof = {"omega": 39.3, "value": 1.38}
    >>> _, claims = infeasible_tables([infeasible_record("robust", 2.0, "Parrott's bound 1.38 at 39.3 rad/s",
    ...                                                  outcome="infeasible", certificate=proof)])
    >>> [(r["claim"], r["holds"]) for r in claims.rows]
    [('robust controller certified (LMI search), n = 2', False)]
    >>> _, claims = infeasible_tables([infeasible_record("robust", 2.0, "the solver failed",
    ...                                                  outcome="solver_failure")])
    >>> claims.rows[0]["holds"], claims.rows[0]["metric"]
    ('', 'not evaluated: solver failure (no proof either way): the solver failed')
    >>> spill = {"claim": "nominal controller destabilises the full model (n = 2)", "paper_section": "6.2, Fig. 6",
    ...          "metric": "spectral abscissa (1/s)", "value": "0.5", "threshold": ">= 0", "holds": "True"}
    >>> _, claims = infeasible_tables([infeasible_record("robust", 2.0, "the solver failed",
    ...                                                  outcome="solver_failure")], [spill])
    >>> [(r["claim"], r["holds"]) for r in claims.rows][1:]
    [('nominal controller destabilises the full model (n = 2)', 'True')]
    """
    from piezofgm.io.names import Synthesis
    from piezofgm.studies.synthesis_records import OUTCOME_TEXT, is_feasible
    from piezofgm.studies.tables import CLAIMS_COLUMNS, COMPARISON_COLUMNS, Table

    rows = []
    for ds in records:
        kind, ok = ds.attrs.get(Synthesis.KIND_ATTR, "?"), is_feasible(ds)
        outcome = "verified" if ok else str(ds.attrs.get("outcome", "not_found"))
        reason = "" if ok else str(ds[Synthesis.REASON].values)
        if ok:
            metric, holds = "verified controller found", True
        elif outcome == "infeasible":  # proven: no controller exists for the formulation
            metric, holds = f"no controller exists (proof): {reason}", False
        else:  # undecided: a solver failure, a failed verification, or a search without proof
            metric, holds = f"not evaluated: {OUTCOME_TEXT.get(outcome, outcome)}: {reason}", ""
        rows.append({"claim": f"{kind} controller certified (LMI search), n = {float(ds[Synthesis.N]):g}",
                     "paper_section": "5, 6", "metric": metric, "value": int(ok), "paper_value": "",
                     "threshold": 1, "holds": holds})
    rows += [{**{k: r.get(k, "") for k in CLAIMS_COLUMNS}, "paper_value": ""} for r in fragment]
    comparison = Table([], COMPARISON_COLUMNS, "Controllers compared on the full-order model (none: a design "
                                               "found no verified controller)")
    return comparison, Table(rows, CLAIMS_COLUMNS, "Claims of the paper and their verdicts in this reproduction")
