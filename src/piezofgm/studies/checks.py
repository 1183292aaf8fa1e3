"""The pipeline's own rules of a configuration: keys that must fit together as one run.

:func:`piezofgm.config.validate_config` checks each value against the schema
(types, ranges, allowed values, finiteness); that is all the library's
functions need. A run of the workflow needs more: the stages share artifacts
named by ``n``, so the n lists must nest (every n of a controller has a modal
artifact, every n of a figure has what the figure reads), the reduced model
must leave truncated modes for the bound e(s), the control stages need the
piezo layers, and so on. Those cross-key rules are written here, once, and
only the workflow (the Snakefile) and the command line's ``check-config``
apply them, through :func:`check_pipeline_config`.

Each rule returns ``(key path, message)`` pairs; n values are compared by
their canonical text :func:`piezofgm.config.nstr` (the artifact file names),
so ``2`` and ``2.0`` are the same n.
"""

from __future__ import annotations

from typing import Iterable, Mapping

from piezofgm.config import nstr, raise_problems, validate_config

__all__ = ["check_pipeline_config", "pipeline_problems", "flexural_mode_count"]

Problems = list[tuple[str, str]]

_CONSTRAINED_W_DOFS = {"clamped-free": 2, "clamped-clamped": 4, "simply-supported": 2}


def flexural_mode_count(elements: int, boundary: str) -> int:
    """Number of flexural modes of the finite-element model.

    Every theory interpolates ``w0`` with cubic Hermite functions, so there
    are two transverse unknowns (``w0``, ``dw0/dx``) per node, less those the
    supports fix.

    Parameters
    ----------
    elements : int
        Number of beam elements.
    boundary : str
        ``"clamped-free"``, ``"clamped-clamped"`` or ``"simply-supported"``.

    Returns
    -------
    int
        ``2 (elements + 1)`` minus the fixed transverse unknowns.

    Examples
    --------
    >>> flexural_mode_count(8, "clamped-free"), flexural_mode_count(8, "clamped-clamped")
    (16, 14)
    """
    return 2 * (int(elements) + 1) - _CONSTRAINED_W_DOFS[boundary]


def _names(values: Iterable[float]) -> str:
    return "[" + ", ".join(nstr(v) for v in values) + "]"


def _repeated_n(config: Mapping) -> Problems:
    """n lists whose values would share an artifact file name."""
    out = []
    for key in ("modal.n_values", "table1.n_values", "control.n_values",
                "figures.fig4_n", "figures.fig8_n", "figures.fig10_n"):
        section, name = key.split(".")
        texts = [nstr(v) for v in config[section][name]]
        dup = sorted({t for t in texts if texts.count(t) > 1})
        if dup:
            out.append((key, f"has values that are the same n to 6 significant digits "
                             f"({', '.join(dup)}); artifact names use that precision"))
    return out


def _nested_n(config: Mapping) -> Problems:
    """Every n a stage uses has the artifacts it reads (modal, controller)."""
    modal, control, figures = config["modal"], config["control"], config["figures"]
    pools = {"modal.n_values": modal["n_values"], "control.n_values": control["n_values"]}
    out: Problems = []

    def subset(key: str, values: Iterable[float], pool_key: str) -> None:
        pool = {nstr(v) for v in pools[pool_key]}
        missing = [v for v in values if nstr(v) not in pool]
        if missing:
            out.append((key, f"uses n = {_names(missing)} not in {pool_key}; "
                             "add them there or remove them here"))

    def member(key: str, value: float, pool_key: str, why: str = "") -> None:
        if nstr(value) not in {nstr(v) for v in pools[pool_key]}:
            out.append((key, f"must be one of {pool_key} {_names(pools[pool_key])}{why}, "
                             f"got {nstr(value)}"))

    member("control.n_reference", control["n_reference"], "control.n_values",
           " (the reference figures need a controller for it)")
    subset("control.n_values", control["n_values"], "modal.n_values")
    subset("table1.n_values", config["table1"]["n_values"], "modal.n_values")
    member("figures.fig3_n", figures["fig3_n"], "modal.n_values")
    subset("figures.fig4_n", figures["fig4_n"], "modal.n_values")
    subset("figures.fig8_n", figures["fig8_n"], "control.n_values")
    subset("figures.fig10_n", figures["fig10_n"], "control.n_values")
    return out


def _mode_counts(config: Mapping) -> Problems:
    """Mode numbers the stages use exist in the finite-element model."""
    beam = config["beam"]
    m_fe = flexural_mode_count(beam["elements"], beam["boundary"])
    fe_text = f"the flexural modes of the FE model (beam.elements = {beam['elements']}"
    out = []
    red = config["reduction"]["modes"]
    if red >= m_fe:
        out.append(("reduction.modes", f"must be < {m_fe}, {fe_text}, {beam['boundary']}): "
                                       f"truncated modes are needed for e(s), got {red}"))
    if config["table1"]["modes"] > m_fe:
        out.append(("table1.modes", f"must be <= {m_fe}, {fe_text}), got {config['table1']['modes']}"))
    damping = config["damping"]
    if damping["method"] == "modal_ratios" and max(damping["modes"]) > m_fe:
        out.append(("damping.modes", f"must be <= {m_fe}, {fe_text}), got {damping['modes']}"))
    return out


def _ranges_and_stages(config: Mapping) -> Problems:
    """Grids whose ends are reversed, undamped controlled modes, control without layers."""
    out = []
    damping = config["damping"]
    if damping["method"] == "coefficients" and damping["a"] == 0 and damping["b"] == 0:
        out.append(("damping.a", "and damping.b are both 0 with damping.method = coefficients: "
                                 "the open-loop modes would be undamped; give a > 0 or b > 0"))
    sweep, sim = config["sweep"], config["simulation"]
    if sweep["n_min"] >= sweep["n_max"]:
        out.append(("sweep.n_min", f"must be < sweep.n_max = {sweep['n_max']}, got {sweep['n_min']}"))
    if sim["w_min"] >= sim["w_max"]:
        out.append(("simulation.w_min",
                    f"must be < simulation.w_max = {sim['w_max']}, got {sim['w_min']}"))
    if sim["dt"] >= sim["t_end"]:
        out.append(("simulation.dt", f"must be < simulation.t_end = {sim['t_end']}, got {sim['dt']}"))
    elif sim["t_end"] / sim["dt"] > 1e6:
        out.append(("simulation.dt", f"gives {sim['t_end'] / sim['dt']:.3g} time steps "
                                     "(t_end / dt); at most 1e6 are allowed"))
    match = config["loads"]["impulse_match"]
    if match is not None and match["controller"] != "smaller_R" and config["lqr"]["selection"] != "matched":
        out.append(("loads.impulse_match.controller",
                    f"names the matched weight {match['controller']} but lqr.selection is "
                    f"{config['lqr']['selection']}; use smaller_R or lqr.selection: matched"))
    if not config["piezo"]["enabled"]:
        out.append(("piezo.enabled", "must be true: the control stages (control.n_values) "
                                     "need the actuator and sensor layers"))
    return out


def pipeline_problems(config: Mapping) -> Problems:
    """Cross-key problems of a configuration that passed the schema, for a run of the workflow.

    Parameters
    ----------
    config : mapping
        A complete configuration (every key present, types and ranges valid).

    Returns
    -------
    list of (str, str)
        ``(key path, message)`` pairs, empty if the values fit together.

    Examples
    --------
    >>> from piezofgm.config import resolve_config
    >>> pipeline_problems(resolve_config())
    []
    >>> pipeline_problems(resolve_config({"piezo": {"enabled": False}}))[0][0]
    'piezo.enabled'
    """
    return _repeated_n(config) + _nested_n(config) + _mode_counts(config) + _ranges_and_stages(config)


def check_pipeline_config(config: Mapping) -> dict:
    """Validate a complete configuration for a run of the workflow.

    The schema first (:func:`piezofgm.config.validate_config`), then, if the
    values are valid, the cross-key rules of :func:`pipeline_problems`, then
    every scenario (:func:`piezofgm.studies.scenarios.scenario_configs`: an
    empty grid, two scenarios of one name, an unknown key or a bad value in
    an override are refused naming the scenario and the key).

    Parameters
    ----------
    config : mapping
        Every key of ``config/config.yaml`` (a missing key is an error).

    Returns
    -------
    dict
        The normalised configuration (integral floats of integer keys become int).

    Raises
    ------
    piezofgm.config.ConfigError
        Naming the key path of the first problem; further problems are
        listed in the message and in ``ConfigError.problems``.

    Examples
    --------
    >>> from piezofgm.config import default_config
    >>> cfg = default_config()
    >>> cfg["control"]["n_reference"] = 7.0
    >>> check_pipeline_config(cfg)
    Traceback (most recent call last):
    ...
    piezofgm.config.ConfigError: control.n_reference must be one of control.n_values [2, 3, 5, 50, 300] (the reference figures need a controller for it), got 7
    """
    from piezofgm.studies.scenarios import scenario_configs

    valid = validate_config(config)
    raise_problems(pipeline_problems(valid))
    scenario_configs(valid)
    return valid
