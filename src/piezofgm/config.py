"""Configuration: defaults, merging and validation.

The JSON schema ``piezofgm/schema/config.schema.yaml`` (also used by the
workflow's ``validate``) is the single source of the keys, their types, ranges
and defaults; its defaults are the paper case (``config/config.yaml``).

Two entry points:

* :func:`resolve_config` (library use) merges a possibly partial mapping onto
  the defaults, validates the result and returns it;
* :func:`validate_config` (workflow use) checks a *complete* configuration:
  a key missing from the file is an error, not silently defaulted.

Both raise :class:`ConfigError` whose message starts with the dotted key path
and says what is wrong, e.g. ``beam.thickness must be > 0, got -0.4``. After
the schema (types, ranges, allowed values, unknown and missing keys), the
cross-key consistency checks of :func:`consistency_problems` run: values that
are each valid but do not fit together (an ``n`` used by a figure without a
modal artifact, a reduced model with as many modes as the finite-element
model has, ...).
"""

from __future__ import annotations

import copy
import difflib
import re
from functools import lru_cache
from importlib import resources
from typing import Any, Iterable, Mapping

import yaml

__all__ = [
    "ConfigError",
    "schema",
    "default_config",
    "resolve_config",
    "validate_config",
    "consistency_problems",
    "flexural_mode_count",
    "nstr",
]


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type, out of range or inconsistent.

    Parameters
    ----------
    path : str
        Dotted key path of the offending value (``"beam.thickness"``,
        ``"modal.n_values[2]"``); empty for the configuration as a whole.
    message : str
        What is wrong, phrased to follow the key path.
    others : sequence of str, optional
        Further problems found in the same configuration (full sentences).

    Attributes
    ----------
    path : str
        The key path of the first problem.
    problems : list of str
        Every problem found, the first one first.
    """

    def __init__(self, path: str, message: str, others: Iterable[str] = ()):
        self.path = path
        first = f"{path} {message}" if path else message
        self.problems = [first, *others]
        text = first
        if len(self.problems) > 1:
            text += "\n" + "\n".join(f"  also: {p}" for p in self.problems[1:])
        super().__init__(text)


@lru_cache(maxsize=1)
def schema() -> dict:
    """The configuration schema.

    Returns
    -------
    dict
        The JSON schema (draft 2020-12) of the configuration.
    """
    text = resources.files("piezofgm").joinpath("schema/config.schema.yaml").read_text()
    return yaml.safe_load(text)


def _resolve_ref(node: Mapping, root: Mapping) -> dict:
    """Merge a local ``$ref`` into its node (the schema only uses ``#/$defs/...``)."""
    node = dict(node)
    while "$ref" in node:
        ref = node.pop("$ref")
        target: Any = root
        for part in ref.lstrip("#/").split("/"):
            target = target[part]
        node = {**target, **node}
    return node


def _defaults(node: Mapping, root: Mapping) -> Any:
    node = _resolve_ref(node, root)
    if "default" in node:
        return copy.deepcopy(node["default"])
    if node.get("type") == "object" and "properties" in node:
        return {k: _defaults(v, root) for k, v in node["properties"].items()}
    return None


def default_config() -> dict:
    """The full default configuration: the paper case.

    Returns
    -------
    dict
        A fresh copy (safe to modify) with every key of ``config/config.yaml``.
    """
    return _defaults(schema(), schema())


def merge_config(base: Mapping, over: Mapping) -> dict:
    """Recursive merge of configuration mappings, ``over`` winning.

    Nested mappings are merged key by key; any other value (lists included)
    is replaced, as Snakemake merges a ``--configfile`` onto ``configfile:``.
    Neither argument is modified.
    """
    out = copy.deepcopy(dict(base))
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_config(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def nstr(n: float) -> str:
    """Canonical text of a volume-fraction index (file names, messages).

    Parameters
    ----------
    n : float
        The index.

    Returns
    -------
    str
        ``format(float(n), "g")``: ``2.0 -> "2"``, ``0.5 -> "0.5"``.
    """
    return format(float(n), "g")


# -- schema errors in words ---------------------------------------------------

_TYPE_WORDS = {
    "number": "a number",
    "integer": "an integer",
    "string": "a string",
    "boolean": "true or false",
    "array": "a list",
    "object": "a mapping of keys",
    "null": "empty",
}


def _key_path(parts: Iterable[Any]) -> str:
    out = ""
    for p in parts:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "nothing (null)"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        return repr(list(value))
    return repr(value)


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _schema_error_text(error) -> tuple[str, str]:
    """(key path, message) of a jsonschema ValidationError, in plain words."""
    path = _key_path(error.absolute_path)
    kind = error.validator
    value = error.validator_value
    inst = error.instance
    where = path or "the configuration"
    if kind == "type":
        kinds = value if isinstance(value, list) else [value]
        want = " or ".join(_TYPE_WORDS.get(k, k) for k in kinds)
        msg = f"must be {want}, got {_show(inst)}"
        if isinstance(inst, str) and _looks_numeric(inst):
            if re.search(r"[0-9.]e[0-9]", inst, flags=re.IGNORECASE):
                msg += (
                    " (text, not a number: YAML reads 70.0e9 as text; "
                    "write the exponent with a sign, 70.0e+9)"
                )
            else:
                msg += " (text, not a number: remove the quotes)"
        return where, msg
    if kind == "minimum":
        return where, f"must be >= {value}, got {_show(inst)}"
    if kind == "exclusiveMinimum":
        return where, f"must be > {value}, got {_show(inst)}"
    if kind == "maximum":
        return where, f"must be <= {value}, got {_show(inst)}"
    if kind == "exclusiveMaximum":
        return where, f"must be < {value}, got {_show(inst)}"
    if kind == "enum":
        allowed = ", ".join(str(v) for v in value)
        return where, f"must be one of {allowed}; got {_show(inst)}"
    if kind == "additionalProperties":
        known = sorted((error.schema.get("properties") or {}).keys())
        extra = sorted(str(k) for k in inst if k not in known)
        key = extra[0]
        kpath = f"{path}.{key}" if path else key
        msg = "is not a known key"
        close = difflib.get_close_matches(key, known, n=1)
        if close:
            msg += f" (did you mean {close[0]!r}?)"
        section = f"{path} accepts" if path else "top-level keys are"
        msg += f"; {section}: {', '.join(known)}"
        if len(extra) > 1:
            msg += f"; other unknown keys here: {', '.join(extra[1:])}"
        return kpath, msg
    if kind == "required":
        missing = [k for k in value if k not in inst]
        key = missing[0]
        kpath = f"{path}.{key}" if path else key
        msg = "is missing (a required key"
        if len(missing) > 1:
            msg += f"; also missing here: {', '.join(missing[1:])}"
        return kpath, msg + ")"
    if kind == "minItems":
        return where, f"must have at least {value} item(s), got {len(inst)}"
    if kind == "maxItems":
        return where, f"must have at most {value} item(s), got {len(inst)}"
    if kind == "uniqueItems":
        return where, f"must not repeat a value, got {_show(inst)}"
    if kind == "minLength":
        return where, f"must not be empty, got {_show(inst)}"
    return where, error.message


def _schema_problems(config: Mapping) -> list[tuple[str, str]]:
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema())
    errors = list(validator.iter_errors(config))

    def order(e):
        # Deepest, most specific first within a path; then by path.
        return ([str(p) for p in e.absolute_path], e.validator != "type")

    out = []
    seen = set()
    for e in sorted(errors, key=order):
        item = _schema_error_text(e)
        if item not in seen:
            seen.add(item)
            out.append(item)
    return out


# -- cross-key consistency ------------------------------------------------------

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
    """
    return 2 * (int(elements) + 1) - _CONSTRAINED_W_DOFS[boundary]


def _n_set(values: Iterable[float]) -> set[str]:
    return {nstr(v) for v in values}


def _names(values: Iterable[float]) -> str:
    return "[" + ", ".join(nstr(v) for v in values) + "]"


def consistency_problems(config: Mapping) -> list[tuple[str, str]]:
    """Cross-key problems of a configuration that passed the schema.

    Parameters
    ----------
    config : mapping
        A complete configuration (every key present, types and ranges valid).

    Returns
    -------
    list of (str, str)
        ``(key path, message)`` pairs, empty if the values fit together.
        n values are compared by their canonical text :func:`nstr` (the
        artifact file names), so ``2`` and ``2.0`` are the same n.
    """
    out: list[tuple[str, str]] = []
    beam, modal, control, figures = (
        config["beam"],
        config["modal"],
        config["control"],
        config["figures"],
    )

    # n lists whose values would share an artifact file name.
    for key, values in (
        ("modal.n_values", modal["n_values"]),
        ("table1.n_values", config["table1"]["n_values"]),
        ("control.n_values", control["n_values"]),
        ("figures.fig4_n", figures["fig4_n"]),
        ("figures.fig8_n", figures["fig8_n"]),
        ("figures.fig10_n", figures["fig10_n"]),
    ):
        texts = [nstr(v) for v in values]
        dup = sorted({t for t in texts if texts.count(t) > 1})
        if dup:
            out.append(
                (
                    key,
                    f"has values that are the same n to 6 significant digits ({', '.join(dup)}); "
                    "artifact names use that precision",
                )
            )

    modal_n = _n_set(modal["n_values"])
    control_n = _n_set(control["n_values"])

    def subset(key: str, values: Iterable[float], pool: set[str], pool_key: str) -> None:
        missing = [v for v in values if nstr(v) not in pool]
        if missing:
            out.append(
                (
                    key,
                    f"uses n = {_names(missing)} not in {pool_key}; add them there or remove them here",
                )
            )

    def member(key, value, pool, pool_key, pool_values, why=""):
        if nstr(value) not in pool:
            out.append((key, f"must be one of {pool_key} {_names(pool_values)}{why}, got {nstr(value)}"))

    member("control.n_reference", control["n_reference"], control_n, "control.n_values",
           control["n_values"], " (the reference figures need a controller for it)")
    subset("control.n_values", control["n_values"], modal_n, "modal.n_values")
    subset("table1.n_values", config["table1"]["n_values"], modal_n, "modal.n_values")
    member("figures.fig3_n", figures["fig3_n"], modal_n, "modal.n_values", modal["n_values"])
    subset("figures.fig4_n", figures["fig4_n"], modal_n, "modal.n_values")
    subset("figures.fig8_n", figures["fig8_n"], control_n, "control.n_values")
    subset("figures.fig10_n", figures["fig10_n"], control_n, "control.n_values")

    m_fe = flexural_mode_count(beam["elements"], beam["boundary"])
    red = config["reduction"]["modes"]
    if red >= m_fe:
        out.append(
            (
                "reduction.modes",
                f"must be < {m_fe}, the flexural modes of the FE model "
                f"(beam.elements = {beam['elements']}, {beam['boundary']}): "
                f"truncated modes are needed for e(s), got {red}",
            )
        )
    if config["table1"]["modes"] > m_fe:
        out.append(
            (
                "table1.modes",
                f"must be <= {m_fe}, the flexural modes of the FE model "
                f"(beam.elements = {beam['elements']}), got {config['table1']['modes']}",
            )
        )
    damping = config["damping"]
    if damping["method"] == "modal_ratios" and max(damping["modes"]) > m_fe:
        out.append(
            (
                "damping.modes",
                f"must be <= {m_fe}, the flexural modes of the FE model "
                f"(beam.elements = {beam['elements']}), got {damping['modes']}",
            )
        )
    if damping["method"] == "coefficients" and damping["a"] == 0 and damping["b"] == 0:
        out.append(
            (
                "damping.a",
                "and damping.b are both 0 with damping.method = coefficients: the open-loop "
                "modes would be undamped; give a > 0 or b > 0",
            )
        )

    sweep = config["sweep"]
    if sweep["n_min"] >= sweep["n_max"]:
        out.append(
            (
                "sweep.n_min",
                f"must be < sweep.n_max = {sweep['n_max']}, got {sweep['n_min']}",
            )
        )
    sim = config["simulation"]
    if sim["w_min"] >= sim["w_max"]:
        out.append(
            (
                "simulation.w_min",
                f"must be < simulation.w_max = {sim['w_max']}, got {sim['w_min']}",
            )
        )
    if sim["dt"] >= sim["t_end"]:
        out.append(
            (
                "simulation.dt",
                f"must be < simulation.t_end = {sim['t_end']}, got {sim['dt']}",
            )
        )
    elif sim["t_end"] / sim["dt"] > 1e6:
        out.append(
            (
                "simulation.dt",
                f"gives {sim['t_end'] / sim['dt']:.3g} time steps (t_end / dt); at most 1e6 are allowed",
            )
        )
    if not config["piezo"]["enabled"]:
        out.append(
            (
                "piezo.enabled",
                "must be true: the control stages (control.n_values) need the actuator "
                "and sensor layers",
            )
        )
    return out


# -- normalisation and entry points --------------------------------------------


def _normalise(value: Any, node: Mapping, root: Mapping) -> Any:
    """Integral floats to int where the schema says integer (8.0 -> 8)."""
    node = _resolve_ref(node, root)
    kind = node.get("type")
    if kind == "object" and isinstance(value, Mapping):
        props = node.get("properties", {})
        return {k: _normalise(v, props[k], root) if k in props else v for k, v in value.items()}
    if kind == "array" and isinstance(value, list) and "items" in node:
        return [_normalise(v, node["items"], root) for v in value]
    if kind == "integer" and isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def validate_config(config: Mapping, *, consistency: bool = True) -> dict:
    """Validate a complete configuration.

    Parameters
    ----------
    config : mapping
        Every key of ``config/config.yaml`` (a missing key is an error).
    consistency : bool, default True
        Also run the cross-key checks of :func:`consistency_problems`.

    Returns
    -------
    dict
        A normalised copy (integral floats of integer keys become int).

    Raises
    ------
    ConfigError
        Naming the key path of the first problem; further problems are
        listed in the message and in ``ConfigError.problems``.
    """
    if not isinstance(config, Mapping):
        raise ConfigError("", f"the configuration must be a mapping of keys, got {_show(config)}")
    problems = _schema_problems(config)
    if not problems and consistency:
        problems = consistency_problems(config)
    if problems:
        (path, msg), rest = problems[0], problems[1:]
        raise ConfigError(path, msg, [f"{p} {m}" if p else m for p, m in rest])
    return _normalise(dict(config), schema(), schema())


def resolve_config(config: Mapping | None = None, *, consistency: bool = True) -> dict:
    """Merge ``config`` onto the defaults and validate the result.

    Parameters
    ----------
    config : mapping, optional
        A (possibly partial) configuration with the keys of
        ``config/config.yaml``; missing keys take the defaults (the paper case).
    consistency : bool, default True
        Also run the cross-key checks of :func:`consistency_problems`. A
        library call that studies one case may switch them off.

    Returns
    -------
    dict
        The complete, validated configuration.

    Raises
    ------
    ConfigError
        Naming the key path of the first invalid value.
    """
    if config is not None and not isinstance(config, Mapping):
        raise ConfigError("", f"the configuration must be a mapping of keys, got {_show(config)}")
    merged = merge_config(default_config(), dict(config or {}))
    return validate_config(merged, consistency=consistency)


# -- documentation ---------------------------------------------------------------


def _constraint_text(node: Mapping) -> str:
    parts = []
    if "enum" in node:
        parts.append(" \\| ".join(str(v) for v in node["enum"]))
    for key, sym in (
        ("minimum", ">="),
        ("exclusiveMinimum", ">"),
        ("maximum", "<="),
        ("exclusiveMaximum", "<"),
    ):
        if key in node:
            parts.append(f"{sym} {node[key]}")
    if "minItems" in node or "maxItems" in node:
        lo, hi = node.get("minItems"), node.get("maxItems")
        parts.append(f"{lo} items" if lo == hi else f"at least {lo} item(s)" if hi is None else f"{lo}-{hi} items")
    if node.get("uniqueItems"):
        parts.append("distinct")
    return ", ".join(parts)


def _default_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return format(value, ".10g")
    if isinstance(value, list):
        return "[" + ", ".join(_default_text(v) for v in value) + "]"
    return str(value)


def describe_keys() -> list[dict[str, str]]:
    """Every leaf key of the schema, for documentation.

    Returns
    -------
    list of dict
        One dict per key with ``key`` (dotted path), ``type``, ``allowed``
        (range or values), ``default`` and ``description``, in schema order.
    """
    root = schema()
    rows: list[dict[str, str]] = []

    def walk(node: Mapping, path: str) -> None:
        node = _resolve_ref(node, root)
        if node.get("type") == "object" and "properties" in node:
            for k, v in node["properties"].items():
                walk(v, f"{path}.{k}" if path else k)
            return
        kind = node.get("type", "")
        allowed = _constraint_text(node)
        if kind == "array" and "items" in node:
            item = _resolve_ref(node["items"], root)
            kind = f"list of {item.get('type', '')}"
            inner = _constraint_text(item)
            allowed = ", ".join(p for p in (allowed, f"each {inner}" if inner else "") if p)
        rows.append(
            {
                "key": path,
                "type": kind,
                "allowed": allowed,
                "default": _default_text(node.get("default")),
                "description": " ".join(str(node.get("description", "")).split()),
            }
        )

    walk(root, "")
    return rows


def keys_markdown() -> str:
    """Markdown tables of every key, one per section (the key list of config/README.md).

    Returns
    -------
    str
        ``### `section` `` headings, each with a table of key, type,
        allowed values, default and meaning.
    """
    sections: dict[str, list[dict[str, str]]] = {}
    for row in describe_keys():
        sections.setdefault(row["key"].split(".")[0], []).append(row)
    out = []
    for sec, rows in sections.items():
        desc = " ".join(schema()["properties"][sec].get("description", "").split())
        out += [f"### `{sec}`", "", desc, "", "| key | type | allowed | default | meaning |", "|---|---|---|---|---|"]
        out += [
            f"| `{r['key']}` | {r['type']} | {r['allowed']} | `{r['default']}` | {r['description']} |"
            for r in rows
        ]
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover - maintenance aid
    # python -m piezofgm.config  > the "Keys" part of config/README.md
    print(keys_markdown())
