"""Configuration schema, defaults, the pipeline's cross-key rules and the messages of bad configurations.

The expected messages are the documented contract of piezofgm.config and
piezofgm.studies.checks ("<dotted key path> <what is wrong>"); the bad values
are chosen by hand so that each one breaks exactly one rule of the schema or
of the pipeline's cross-key rules (config/README.md).
"""

from __future__ import annotations

import copy
import re
from pathlib import Path

import jsonschema
import pytest
import yaml

import piezofgm
from piezofgm.beam.case import BeamCase
from piezofgm.config import (
    ConfigError,
    default_config,
    describe_keys,
    resolve_config,
    schema,
    validate_config,
)
from piezofgm.studies.checks import check_pipeline_config, flexural_mode_count, pipeline_problems

from bad_configs import BAD_CONFIGS, apply_edit

ROOT = Path(__file__).resolve().parents[1]


def paper_config() -> dict:
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def test_schema_is_valid_draft_2020_12():
    jsonschema.Draft202012Validator.check_schema(schema())
    assert schema()["$schema"].endswith("2020-12/schema")


def test_default_config_is_the_paper_case_file():
    assert default_config() == paper_config()


def test_paper_config_passes_all_checks():
    assert validate_config(paper_config()) == paper_config()
    assert check_pipeline_config(paper_config()) == paper_config()
    assert pipeline_problems(paper_config()) == []


def test_workflow_schema_is_the_package_schema():
    linked = ROOT / "workflow" / "schemas" / "config.schema.yaml"
    assert yaml.safe_load(linked.read_text()) == schema()


def _walk(node, path=""):
    """Yield (path, node) for every property of the schema (refs resolved)."""
    root = schema()
    while "$ref" in node:
        target = root
        for part in node["$ref"].lstrip("#/").split("/"):
            target = target[part]
        node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
    yield path, node
    for key, sub in node.get("properties", {}).items():
        yield from _walk(sub, f"{path}.{key}" if path else key)


# The scenario sections: optional, and maps of names (open by design), with a default.
SCENARIO_SECTIONS = {"scenarios", "scenario_grids", "scenario_defaults"}
# Optional too, but a closed section of keys: which scenarios a run builds.
OPTIONAL_SECTIONS = SCENARIO_SECTIONS | {"study"}


def test_every_key_has_type_description_and_objects_are_closed():
    for path, node in _walk(schema()):
        assert "type" in node, path
        if path:
            assert node.get("description"), f"{path} has no description"
        if path in SCENARIO_SECTIONS:
            assert "default" in node, f"{path} has no default"
        elif node["type"] == "object":
            assert node.get("additionalProperties") is False, path
            optional = OPTIONAL_SECTIONS if not path else set()
            assert set(node.get("required", [])) == set(node["properties"]) - optional, path
        else:
            assert "default" in node, f"{path} has no default"


def test_every_key_documented_in_config_readme():
    text = (ROOT / "config" / "README.md").read_text()
    for row in describe_keys():
        assert f"`{row['key']}`" in text, f"{row['key']} missing from config/README.md"


def test_resolve_config_fills_defaults_of_a_partial_mapping():
    cfg = resolve_config({"beam": {"elements": 16}})
    assert cfg["beam"]["elements"] == 16
    assert cfg["beam"]["length"] == paper_config()["beam"]["length"]
    assert cfg["piezo"] == paper_config()["piezo"]


def test_integral_float_of_an_integer_key_becomes_int():
    cfg = resolve_config({"beam": {"elements": 16.0}})
    assert cfg["beam"]["elements"] == 16 and isinstance(cfg["beam"]["elements"], int)


def test_resolve_config_does_not_modify_its_argument():
    arg = {"beam": {"elements": 16.0}}
    resolve_config(arg)
    assert arg == {"beam": {"elements": 16.0}}


def test_flexural_mode_count_counts_free_transverse_unknowns():
    # Cubic Hermite w: 2 unknowns per node; a clamp fixes 2, a pin 1 each end.
    assert flexural_mode_count(8, "clamped-free") == 16
    assert flexural_mode_count(8, "clamped-clamped") == 14
    assert flexural_mode_count(8, "simply-supported") == 16


def test_the_library_does_not_apply_the_pipeline_rules():
    cfg = resolve_config({"control": {"n_reference": 7.0}})
    assert cfg["control"]["n_reference"] == 7.0
    with pytest.raises(ConfigError, match=r"^control\.n_reference must be one of control\.n_values"):
        check_pipeline_config(cfg)


def test_a_beam_without_piezo_layers_is_a_library_case_not_a_pipeline_one():
    # Nothing about control is involved in a modal analysis.
    res = piezofgm.modal_analysis({"piezo": {"enabled": False}}, n=2)
    assert res.piezo is False
    assert not res.b_actuator.any() and not res.c_sensor.any()
    # Paper, Table 1, n = 0 without piezo layers: f1 = 1.2045 Hz.
    f1 = piezofgm.modal_analysis({"piezo": {"enabled": False}}, n=0).frequencies_hz[0]
    assert abs(f1 - 1.2045) / 1.2045 < 3e-3
    # The pipeline refuses it: its control stages need the layers.
    cfg = resolve_config({"piezo": {"enabled": False}})
    with pytest.raises(ConfigError) as err:
        check_pipeline_config(cfg)
    assert err.value.path == "piezo.enabled"
    assert "the control stages" in str(err.value)


def test_beam_case_takes_the_validated_values_unchanged():
    cfg = resolve_config({"beam": {"shear_correction": 1.0, "theory": "fsdt"},
                          "damping": {"method": "coefficients", "a": 1e-3, "b": 0.05}})
    case = BeamCase.from_config(cfg)
    assert (case.shear_correction, case.theory, case.elements) == (1.0, "fsdt", 8)
    assert case.damping == {"method": "coefficients", "a": 1e-3, "b": 0.05}
    assert (case.top.E, case.bottom.rho, case.piezo.e31) == (151.0e9, 2707.0, 0.0464)
    # The one range check of the shear factor is the schema's, and modal_analysis applies it.
    with pytest.raises(ConfigError, match=r"^beam\.shear_correction must be <= 1, got 1\.5"):
        piezofgm.modal_analysis({"beam": {"shear_correction": 1.5}}, n=2)
    # A typed case is used as it is.
    assert piezofgm.modal_analysis(case, 2.0, n_modes=2).info["theory"] == "fsdt"


@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")])
@pytest.mark.parametrize("key", ["beam.thickness", "beam.shear_correction", "piezo.e31",
                                 "damping.a", "control.backoff", "lqr.R[0]"])
def test_every_number_must_be_finite(key, value):
    section, name = key.split(".")
    index = None
    if name.endswith("]"):
        name, index = name[:-3], int(name[-2])
    edit = {section: {name: value}}
    if index is not None:
        values = list(default_config()[section][name])
        values[index] = value
        edit = {section: {name: values}}
    with pytest.raises(ConfigError) as err:
        resolve_config(edit)
    assert err.value.path == key
    assert str(err.value).splitlines()[0] == f"{key} must be a finite number, got {value!r}"


def test_non_finite_numbers_read_from_yaml_are_refused():
    text = "beam:\n  length: .nan\nsimulation:\n  t_end: .inf\n"
    with pytest.raises(ConfigError) as err:
        resolve_config(yaml.safe_load(text))
    assert err.value.problems == ["beam.length must be a finite number, got nan",
                                  "simulation.t_end must be a finite number, got inf"]


def test_thickness_message_is_the_documented_one():
    with pytest.raises(ConfigError) as err:
        resolve_config({"beam": {"thickness": -0.4}})
    assert str(err.value) == "beam.thickness must be > 0, got -0.4"
    assert err.value.path == "beam.thickness"


def test_several_problems_are_all_listed_first_one_first():
    with pytest.raises(ConfigError) as err:
        resolve_config({"beam": {"thickness": -0.4, "width": 0}})
    assert err.value.path == "beam.thickness"
    assert len(err.value.problems) == 2
    assert "beam.width must be > 0, got 0" in str(err.value)


def test_unknown_key_suggests_the_close_one():
    with pytest.raises(ConfigError, match=r"did you mean 'thickness'"):
        resolve_config({"beam": {"thicknes": 0.4}})


def test_not_a_mapping():
    with pytest.raises(ConfigError, match="must be a mapping"):
        resolve_config([1, 2])  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match=r"^beam must be a mapping"):
        resolve_config({"beam": 3})


@pytest.mark.parametrize("case", BAD_CONFIGS, ids=[c.name for c in BAD_CONFIGS])
def test_bad_config_is_rejected_with_its_key_path(case):
    # What the workflow applies: the schema, then the pipeline's cross-key rules.
    cfg = apply_edit(paper_config(), case)
    with pytest.raises(ConfigError) as err:
        check_pipeline_config(cfg)
    assert err.value.path == case.path
    message = str(err.value).splitlines()[0]
    assert message.startswith(case.path + " ")
    assert re.search(case.pattern, message), message


@pytest.mark.parametrize("case", BAD_CONFIGS, ids=[c.name for c in BAD_CONFIGS])
def test_the_library_refuses_schema_problems_and_accepts_pipeline_ones(case):
    cfg = apply_edit(paper_config(), case)
    if case.pipeline:
        assert validate_config(cfg) == cfg
    else:
        with pytest.raises(ConfigError) as err:
            validate_config(cfg)
        assert err.value.path == case.path


@pytest.mark.parametrize(
    "case",
    [c for c in BAD_CONFIGS if c.delete is None],
    ids=[c.name for c in BAD_CONFIGS if c.delete is None],
)
def test_bad_value_is_rejected_by_resolve_config_too(case):
    # The same edit as a partial mapping merged onto the defaults.
    edit: dict = {}
    node = edit
    *parents, last = case.key
    for k in parents:
        node = node.setdefault(k, {})
    node[last] = copy.deepcopy(case.value)
    if case.pipeline:
        with pytest.raises(ConfigError) as err:
            check_pipeline_config(resolve_config(edit))
    else:
        with pytest.raises(ConfigError) as err:
            resolve_config(edit)
    assert err.value.path == case.path


def test_missing_key_is_an_error_for_a_complete_config_only():
    cfg = paper_config()
    del cfg["beam"]["length"]
    with pytest.raises(ConfigError, match=r"^beam\.length is missing"):
        validate_config(cfg)
    # The library fills it from the defaults instead.
    assert resolve_config(cfg)["beam"]["length"] == paper_config()["beam"]["length"]
