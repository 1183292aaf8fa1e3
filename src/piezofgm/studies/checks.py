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

import numpy as np

from piezofgm.beam.fe import BOUNDARY_ENDS, THEORIES, support_dof_names
from piezofgm.config import merge_config, nstr, raise_problems, schema, validate_config

__all__ = ["check_pipeline_config", "pipeline_problems", "flexural_mode_count", "HELD_TRANSVERSE",
           "held_positions", "layers_move_no_mode", "run_plan"]

Problems = list[tuple[str, str]]

#: Transverse unknowns (``w0``, ``dw0/dx``) of its node that each kind of support
#: (:data:`piezofgm.beam.fe.SUPPORTS`) takes from the flexural modes.
HELD_TRANSVERSE = {"clamped": 2, "pinned": 1, "roller": 1, "free": 0}

#: How a message names the support of an end (an entry per kind of support, too).
_SUPPORT_WORDS = {"clamped": "the clamp", "pinned": "the pin", "roller": "the roller", "free": "a free end"}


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
        A boundary condition of :data:`piezofgm.beam.fe.BOUNDARY_ENDS`.

    Returns
    -------
    int
        ``2 (elements + 1)`` minus the transverse unknowns the two supports
        fix (:data:`HELD_TRANSVERSE`).

    Examples
    --------
    >>> flexural_mode_count(8, "clamped-free"), flexural_mode_count(8, "clamped-clamped")
    (16, 14)
    """
    return 2 * (int(elements) + 1) - sum(HELD_TRANSVERSE[s] for s in BOUNDARY_ENDS[boundary])


def held_positions(boundary: str) -> dict[float, str]:
    """Positions x/L where the supports of ``boundary`` hold the deflection ``w0``.

    Parameters
    ----------
    boundary : str
        A boundary condition of :data:`piezofgm.beam.fe.BOUNDARY_ENDS`.

    Returns
    -------
    dict
        ``x/L -> kind of support`` for each end whose support holds ``w0``
        (:func:`piezofgm.beam.fe.support_dof_names`; the deflection is
        exactly 0 there in every mode, whatever the theory).

    Examples
    --------
    >>> held_positions("clamped-free"), held_positions("simply-supported")
    ({0.0: 'clamped'}, {0.0: 'pinned', 1.0: 'roller'})
    """
    return {x: s for x, s in zip((0.0, 1.0), BOUNDARY_ENDS[boundary])
            if all("w0" in support_dof_names(s, theory) for theory in THEORIES)}


def layers_move_no_mode(config: Mapping) -> bool:
    """Whether the supports hold every DOF the full-length piezo layers act on.

    The actuator's load and the sensor's charge are the layer's strain
    integral ``int_0^L (e0 + <z> k1 + <z^3> k3) dx``, which depends only on
    ``u0``, ``phi`` and ``dw0/dx`` at the two ends (the strains are
    derivatives). If the supports hold all of them that carry weight
    (``clamped-clamped``), the integral vanishes on every admissible
    displacement: the actuator and the sensor have zero gain on every mode.
    The layers' element vectors (:func:`piezofgm.beam.fe.element_strain_resultant`)
    are tested on one element spanning the beam (the integral is exact and
    the same on any mesh), without assembling the model.

    Parameters
    ----------
    config : mapping
        A complete configuration that passed the schema.

    Returns
    -------
    bool
        True if the actuator and sensor vectors vanish on the free DOFs
        (to 1e-9 of their size).

    Examples
    --------
    >>> from piezofgm.config import resolve_config
    >>> layers_move_no_mode(resolve_config({"beam": {"boundary": "clamped-clamped"}}))
    True
    >>> layers_move_no_mode(resolve_config({"beam": {"boundary": "simply-supported"}}))
    False
    """
    from piezofgm.beam.fe import dof_names, element_strain_resultant, theory_c1
    from piezofgm.beam.piezo import PiezoLayers, thickness_means

    beam = config["beam"]
    theory, h = beam["theory"], float(beam["thickness"])
    layers = PiezoLayers.from_mapping(config["piezo"])
    free = np.array([name not in support_dof_names(support, theory)
                     for support in BOUNDARY_ENDS[beam["boundary"]] for name in dof_names(theory)])
    for z1, z2 in (layers.actuator_span(h), layers.sensor_span(h)):
        g = element_strain_resultant(float(beam["length"]), theory, theory_c1(theory, h),
                                     *thickness_means(z1, z2))
        if np.linalg.norm(g[free]) > 1e-9 * np.linalg.norm(g):
            return False
    return True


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


def _supports_and_gains(config: Mapping) -> Problems:
    """Loads and output where the beam can move; actuator and sensor that reach the modes."""
    boundary = config["beam"]["boundary"]
    held = held_positions(boundary)
    out = []
    lo = "<" if 0.0 in held else "<="
    hi = "<" if 1.0 in held else "<="
    for key, what in (("disturbance_position", "the force does no work (the disturbance gain b_force is "
                                               "0 on every mode)"),
                      ("output_position", "the output y is 0 whatever the beam does (c_output is 0 on "
                                          "every mode)")):
        x = float(config["loads"][key])
        if x in held:
            end = "x = 0" if x == 0.0 else "x = L"
            out.append((f"loads.{key}", f"= {x:g} is the end {end}, where {_SUPPORT_WORDS[held[x]]} of "
                                        f"beam.boundary = {boundary} holds the deflection, so {what}; "
                                        f"put it where the beam moves, 0 {lo} x/L {hi} 1"))
    pz = config["piezo"]
    if not pz["enabled"]:
        return out
    if pz["e31"] == 0:
        out.append(("piezo.e31", "is 0: the actuator and the sensor have zero gain on every mode "
                                 "(the control stages need e31 != 0)"))
    elif layers_move_no_mode(config):
        offered = schema()["properties"]["beam"]["properties"]["boundary"]["enum"]
        usable = [b for b in offered if b != boundary
                  and not layers_move_no_mode(merge_config(config, {"beam": {"boundary": b}}))]
        out.append(("beam.boundary", f"= {boundary} holds every DOF the full-length piezo layers act on "
                                     "(u0, phi and dw0/dx at both ends): the actuator and the sensor have "
                                     "zero gain on every mode, so the control stages (control.n_values) "
                                     "cannot act on the beam; "
                                     + (f"use {' or '.join(usable)}" if usable else "no boundary the schema "
                                        "offers leaves them a mode")))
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
    return (_repeated_n(config) + _nested_n(config) + _mode_counts(config) + _supports_and_gains(config)
            + _ranges_and_stages(config))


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


def _sizes(cfg: Mapping) -> str:
    mc = cfg["montecarlo"]
    return (f"controllers at n = {_names(cfg['control']['n_values'])}, Monte Carlo {mc['samples']} samples "
            f"and {mc['material_samples']} material samples per n")


def run_plan(config: Mapping) -> str:
    """What a run of the workflow with a checked configuration builds, in a few lines.

    Parameters
    ----------
    config : mapping
        A configuration that passed :func:`check_pipeline_config`.

    Returns
    -------
    str
        The paper case's n values (modal artifacts, Table 1, controllers)
        and Monte Carlo sizes, and the scenarios ``study.scenarios`` selects
        (how many of how many, with their sizes), as ``piezofgm
        check-config`` prints them.

    Examples
    --------
    >>> from piezofgm.config import merge_config, resolve_config
    >>> cfg = merge_config(resolve_config(), {"study": {"scenarios": "none"}})
    >>> print(run_plan(cfg))
    the run builds:
      paper case: modal artifacts at n = [0, 0.5, 2, 3, 5, 50, 300, 10000], Table 1 at n = [0, 0.5, 5, 50, 10000], controllers at n = [2, 3, 5, 50, 300], Monte Carlo 1000 samples and 200 material samples per n
      scenarios: 0 of 19 (study.scenarios: none)
    """
    from piezofgm.studies.scenarios import expand_scenarios, scenario_configs

    chosen = (config.get("study") or {}).get("scenarios", "all")
    every = len(expand_scenarios(merge_config(config, {"study": {"scenarios": "all"}}))) - 1
    configs = scenario_configs(config)
    lines = ["the run builds:",
             f"  paper case: modal artifacts at n = {_names(config['modal']['n_values'])}, Table 1 at "
             f"n = {_names(config['table1']['n_values'])}, {_sizes(config)}",
             f"  scenarios: {len(configs)} of {every} (study.scenarios: "
             f"{chosen if isinstance(chosen, str) else ', '.join(chosen)})"]
    groups: dict[str, list[str]] = {}
    for name, cfg in configs.items():
        groups.setdefault(_sizes(cfg), []).append(name)
    for sizes, names in groups.items():
        lines.append(f"    {len(names)} with {sizes}")
    return "\n".join(lines)
