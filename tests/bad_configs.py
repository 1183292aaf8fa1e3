"""Bad configurations shared by the library and the workflow tests.

Each case edits one key of the paper case (config/config.yaml) so that it
breaks one rule of the schema (``piezofgm.config.validate_config``, which the
library applies) or, with ``pipeline=True``, one cross-key rule of the
pipeline (``piezofgm.studies.checks``, which only the workflow applies);
``path`` is the key path the message must start with and ``pattern`` what it
must say.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

from piezofgm.config import schema

#: The boundary conditions and theories the schema offers (a new one changes the expected messages by itself).
BOUNDARY_ENUM = schema()["properties"]["beam"]["properties"]["boundary"]["enum"]
THEORY_ENUM = schema()["properties"]["beam"]["properties"]["theory"]["enum"]


@dataclass(frozen=True)
class BadConfig:
    name: str
    key: tuple[str, ...]  # the edited key
    value: Any = None  # new value (ignored when delete is set)
    delete: bool | None = None  # remove the key instead
    path: str = ""  # key path expected first in the message
    pattern: str = ""  # regular expression the message must match
    pipeline: bool = False  # a cross-key rule of the pipeline, not of the schema


def apply_edit(config: dict, case: BadConfig) -> dict:
    """A copy of ``config`` with the edit of ``case`` applied."""
    out = copy.deepcopy(config)
    node = out
    *parents, last = case.key
    for k in parents:
        node = node[k]
    if case.delete:
        del node[last]
    else:
        node[last] = copy.deepcopy(case.value)
    return out


BAD_CONFIGS = [
    BadConfig("negative-thickness", ("beam", "thickness"), -0.4, path="beam.thickness",
              pattern=r"must be > 0, got -0\.4$"),
    BadConfig("elements-text", ("beam", "elements"), "eight", path="beam.elements",
              pattern=r"must be an integer, got 'eight'"),
    BadConfig("elements-fraction", ("beam", "elements"), 8.5, path="beam.elements",
              pattern=r"must be an integer, got 8\.5"),
    BadConfig("unknown-boundary", ("beam", "boundary"), "free", path="beam.boundary",
              pattern=rf"must be one of {', '.join(BOUNDARY_ENUM)}; got 'free'"),
    BadConfig("unknown-theory", ("beam", "theory"), "timoshenko", path="beam.theory",
              pattern=rf"must be one of {', '.join(THEORY_ENUM)}; got 'timoshenko'"),
    BadConfig("misspelt-key", ("beam", "thicknes"), 0.4, path="beam.thicknes",
              pattern=r"is not a known key \(did you mean 'thickness'\?\)"),
    BadConfig("unknown-section", ("controller",), {"gain": 1.0}, path="controller",
              pattern=r"is not a known key"),
    BadConfig("missing-key", ("beam", "length"), delete=True, path="beam.length",
              pattern=r"is missing \(a required key\)"),
    BadConfig("missing-section", ("lqr",), delete=True, path="lqr",
              pattern=r"is missing"),
    BadConfig("nested-negative-modulus", ("beam", "top", "E"), -1.0, path="beam.top.E",
              pattern=r"must be > 0, got -1\.0"),
    BadConfig("poisson-too-large", ("piezo", "nu"), 0.5, path="piezo.nu",
              pattern=r"must be < 0\.5, got 0\.5"),
    BadConfig("exponent-read-as-text", ("piezo", "E"), "2.0e9", path="piezo.E",
              pattern=r"must be a number, got '2\.0e9' \(text.*70\.0e\+9\)"),
    BadConfig("boolean-as-text", ("piezo", "enabled"), "yes please", path="piezo.enabled",
              pattern=r"must be true or false"),
    BadConfig("repeated-damping-modes", ("damping", "modes"), [1, 1], path="damping.modes",
              pattern=r"must not repeat a value"),
    BadConfig("one-damping-ratio", ("damping", "ratios"), [0.01], path="damping.ratios",
              pattern=r"must have at least 2 item"),
    BadConfig("negative-n-in-list", ("modal", "n_values"), [0.0, -1.0, 2.0],
              path="modal.n_values[1]", pattern=r"must be >= 0, got -1\.0"),
    BadConfig("zero-lqr-weight", ("lqr", "R"), [1.0e-4, 0.0], path="lqr.R[1]",
              pattern=r"must be > 0, got 0\.0"),
    BadConfig("zero-time-step", ("simulation", "dt"), 0.0, path="simulation.dt",
              pattern=r"must be > 0, got 0\.0"),
    BadConfig("unknown-distribution", ("montecarlo", "material", "distribution"), "lognormal",
              path="montecarlo.material.distribution", pattern=r"must be one of normal, uniform"),
    BadConfig("unknown-figure-format", ("figures", "formats"), ["png", "jpg"],
              path="figures.formats[1]", pattern=r"must be one of png, pdf, svg"),
    BadConfig("samples-zero", ("montecarlo", "samples"), 0, path="montecarlo.samples",
              pattern=r"must be >= 1, got 0"),
    BadConfig("shear-correction-above-one", ("beam", "shear_correction"), 1.5,
              path="beam.shear_correction", pattern=r"must be <= 1, got 1\.5$"),
    # finiteness (JSON Schema has no keyword for it; the schema's number type refuses them)
    BadConfig("nan-length", ("beam", "length"), float("nan"), path="beam.length",
              pattern=r"must be a finite number, got nan$"),
    BadConfig("infinite-length", ("beam", "length"), float("inf"), path="beam.length",
              pattern=r"must be a finite number, got inf$"),
    BadConfig("nan-unbounded-e31", ("piezo", "e31"), float("nan"), path="piezo.e31",
              pattern=r"must be a finite number, got nan$"),
    BadConfig("infinite-n-in-list", ("table1", "n_values"), [0.0, float("inf")],
              path="table1.n_values[1]", pattern=r"must be a finite number, got inf$"),
    BadConfig("minus-infinity-upper-bounded", ("loads", "output_position"), float("-inf"),
              path="loads.output_position", pattern=r"must be a finite number, got -inf$"),
    BadConfig("zero-field-limit", ("piezo", "max_field"), 0.0, path="piezo.max_field", pattern=r"> 0"),
    BadConfig("infinite-field-limit", ("piezo", "max_field"), float("inf"), path="piezo.max_field",
              pattern=r"must be a finite number, got inf$"),
    BadConfig("negative-common-settling-time", ("lqr", "common_settling_time"), -10.0,
              path="lqr.common_settling_time", pattern=r"> 0"),
    BadConfig("zero-fig5-thickness", ("figures", "fig5_thickness"), [0.01, 0.0],
              path="figures.fig5_thickness[1]", pattern=r"> 0"),
    BadConfig("no-fig5-thickness", ("figures", "fig5_thickness"), [], path="figures.fig5_thickness",
              pattern=r"at least 1"),
    # cross-key rules of the pipeline
    BadConfig("control-n-without-reference", ("control", "n_values"), [3.0, 5.0],
              path="control.n_reference", pattern=r"must be one of control\.n_values \[3, 5\]", pipeline=True),
    BadConfig("fig3-n-without-modal-artifact", ("figures", "fig3_n"), 7.0, path="figures.fig3_n",
              pattern=r"must be one of modal\.n_values", pipeline=True),
    BadConfig("fig8-n-without-controller", ("figures", "fig8_n"), [2.0, 7.0], path="figures.fig8_n",
              pattern=r"uses n = \[7\] not in control\.n_values", pipeline=True),
    BadConfig("modal-n-without-control-n", ("modal", "n_values"), [0.0, 0.5, 2.0, 5.0, 50.0, 10000.0],
              path="control.n_values", pattern=r"uses n = \[3, 300\] not in modal\.n_values", pipeline=True),
    BadConfig("reduced-model-as-large-as-fe", ("reduction", "modes"), 16, path="reduction.modes",
              pattern=r"must be < 16, the flexural modes of the FE model", pipeline=True),
    BadConfig("sweep-range-reversed", ("sweep", "n_min"), 5000.0, path="sweep.n_min",
              pattern=r"must be < sweep\.n_max", pipeline=True),
    BadConfig("no-piezo-with-control", ("piezo", "enabled"), False, path="piezo.enabled",
              pattern=r"must be true: the control stages", pipeline=True),
    # loads, output and layers where the beam cannot move (x/L = 0 is the clamp of the
    # cantilever; a clamped-clamped or simply-supported beam holds w at both ends)
    BadConfig("clamped-clamped-with-tip-loads", ("beam", "boundary"), "clamped-clamped",
              path="loads.disturbance_position",
              pattern=r"= 1 is the end x = L, where the clamp of beam\.boundary = clamped-clamped holds the "
                      r"deflection.*0 < x/L < 1", pipeline=True),
    BadConfig("simply-supported-with-tip-loads", ("beam", "boundary"), "simply-supported",
              path="loads.disturbance_position",
              pattern=r"= 1 is the end x = L, where the roller of beam\.boundary = simply-supported", pipeline=True),
    BadConfig("output-at-the-clamp", ("loads", "output_position"), 0.0, path="loads.output_position",
              pattern=r"= 0 is the end x = 0, where the clamp of beam\.boundary = clamped-free holds the "
                      r"deflection, so the output y is 0.*0 < x/L <= 1$", pipeline=True),
    BadConfig("disturbance-at-the-clamp", ("loads", "disturbance_position"), 0.0,
              path="loads.disturbance_position", pattern=r"the force does no work", pipeline=True),
    BadConfig("no-piezoelectric-coupling", ("piezo", "e31"), 0.0, path="piezo.e31",
              pattern=r"is 0: the actuator and the sensor have zero gain on every mode", pipeline=True),
    BadConfig("same-n-twice-to-six-digits", ("table1", "n_values"), [0.0, 0.5, 0.5000000001],
              path="table1.n_values", pattern=r"same n to 6 significant digits \(0\.5\)", pipeline=True),
]

# The cases the workflow test runs through Snakemake (one process each): every
# kind of problem, 21 configurations (every boundary the schema offers but the paper's
# clamped-free, which the other workflow tests run, with the default loads).
# The library test runs all of them.
WORKFLOW_CASES = [
    c
    for c in BAD_CONFIGS
    if c.name
    in {
        "negative-thickness",
        "elements-text",
        "unknown-boundary",
        "misspelt-key",
        "unknown-section",
        "missing-key",
        "missing-section",
        "nested-negative-modulus",
        "exponent-read-as-text",
        "repeated-damping-modes",
        "negative-n-in-list",
        "zero-lqr-weight",
        "unknown-distribution",
        "control-n-without-reference",
        "fig8-n-without-controller",
        "reduced-model-as-large-as-fe",
        "no-piezo-with-control",
        "nan-length",
        "shear-correction-above-one",
        "clamped-clamped-with-tip-loads",
        "simply-supported-with-tip-loads",
    }
]
