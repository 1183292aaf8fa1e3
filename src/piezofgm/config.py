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
and says what is wrong, e.g. ``beam.thickness must be > 0, got -0.4``. They
apply the schema only: types, ranges, allowed values, unknown and missing
keys, and finiteness (every number of the configuration must be finite: JSON
Schema has no keyword for it, so the validator's ``number`` type refuses NaN
and infinities). The physics builds its typed case objects
(:class:`piezofgm.beam.case.BeamCase`) from the validated mapping without
checking it again.

The cross-key rules of the pipeline (values that are each valid but do not
fit together as stages of one run: an ``n`` used by a figure without a modal
artifact, control stages without piezo layers, ...) are not the library's
business: they live in :mod:`piezofgm.studies.checks`, which the workflow
calls.
"""

from __future__ import annotations

import copy
import difflib
import math
import numbers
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
    "raise_problems",
    "merge_config",
    "nstr",
    "DAMPING_KEYS",
    "DAMPING_RAYLEIGH",
]

#: The ``damping`` keys each ``damping.method`` uses (besides ``method`` itself):
#: what the modal stage reads, so what its rule passes (an edit of another key reruns nothing).
DAMPING_KEYS = {"modal_ratios": ("ratios", "modes"), "coefficients": ("a", "b"), "uniform": ("ratio",)}
#: Whether each ``damping.method`` is Rayleigh damping ``C = a K + b M`` (its ``a, b`` defined: the
#: modal stage records them, the material Monte Carlo can keep them); ``uniform`` is not.
DAMPING_RAYLEIGH = {"modal_ratios": True, "coefficients": True, "uniform": False}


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


def _is_non_finite(value: Any) -> bool:
    return isinstance(value, float) and not math.isfinite(value)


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
        if _is_non_finite(inst):
            return where, f"must be a finite number, got {_show(inst)}"
        want = " or ".join(_TYPE_WORDS.get(k, k) for k in kinds)
        msg = f"must be {want}, got {_show(inst)}"
        if isinstance(inst, str) and _looks_numeric(inst):
            if not math.isfinite(float(inst)):
                msg += (
                    " (text, not a number: YAML reads a bare nan or inf as text, and .nan or .inf "
                    "as a number; either way every number must be finite)"
                )
            elif re.search(r"[0-9.]e[0-9]", inst, flags=re.IGNORECASE):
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


def _is_finite_number(checker, instance) -> bool:
    """The schema's ``number``: a real number, not a boolean, and finite (no NaN, no inf)."""
    return (isinstance(instance, numbers.Real) and not isinstance(instance, bool)
            and math.isfinite(instance))


@lru_cache(maxsize=1)
def _validator_class():
    import jsonschema

    base = jsonschema.Draft202012Validator
    checker = base.TYPE_CHECKER.redefine("number", _is_finite_number)
    return jsonschema.validators.extend(base, type_checker=checker)


def _schema_problems(config: Mapping) -> list[tuple[str, str]]:
    validator = _validator_class()(schema())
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


def validate_config(config: Mapping) -> dict:
    """Validate a complete configuration against the schema.

    Parameters
    ----------
    config : mapping
        Every key of ``config/config.yaml`` (a missing key is an error).

    Returns
    -------
    dict
        A normalised copy (integral floats of integer keys become int).

    Raises
    ------
    ConfigError
        Naming the key path of the first problem; further problems are
        listed in the message and in ``ConfigError.problems``.

    Examples
    --------
    >>> cfg = default_config()
    >>> cfg["beam"]["thickness"] = float("nan")
    >>> validate_config(cfg)
    Traceback (most recent call last):
    ...
    piezofgm.config.ConfigError: beam.thickness must be a finite number, got nan
    """
    if not isinstance(config, Mapping):
        raise ConfigError("", f"the configuration must be a mapping of keys, got {_show(config)}")
    raise_problems(_schema_problems(config))
    return _normalise(dict(config), schema(), schema())


def raise_problems(problems: list[tuple[str, str]]) -> None:
    """Raise one :class:`ConfigError` for ``(key path, message)`` problems, if any.

    Parameters
    ----------
    problems : list of (str, str)
        The problems found, the first one first.

    Raises
    ------
    ConfigError
        With the first problem's path and all the problems' texts.
    """
    if problems:
        (path, msg), rest = problems[0], problems[1:]
        raise ConfigError(path, msg, [f"{p} {m}" if p else m for p, m in rest])


def resolve_config(config: Mapping | None = None) -> dict:
    """Merge ``config`` onto the defaults and validate the result.

    Parameters
    ----------
    config : mapping, optional
        A (possibly partial) configuration with the keys of
        ``config/config.yaml``; missing keys take the defaults (the paper case).

    Returns
    -------
    dict
        The complete, validated configuration.

    Raises
    ------
    ConfigError
        Naming the key path of the first invalid value.

    Examples
    --------
    >>> cfg = resolve_config({"beam": {"elements": 16}, "piezo": {"enabled": False}})
    >>> cfg["beam"]["elements"], cfg["beam"]["length"], cfg["piezo"]["enabled"]
    (16, 20.0, False)
    >>> resolve_config({"beam": {"shear_correction": 1.5}})
    Traceback (most recent call last):
    ...
    piezofgm.config.ConfigError: beam.shear_correction must be <= 1, got 1.5
    """
    if config is not None and not isinstance(config, Mapping):
        raise ConfigError("", f"the configuration must be a mapping of keys, got {_show(config)}")
    merged = merge_config(default_config(), dict(config or {}))
    return validate_config(merged)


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
        if isinstance(kind, list):
            kind = " or ".join(kind)
        allowed = _constraint_text(node)
        if "array" in kind.split(" or ") and "items" in node:
            item = _resolve_ref(node["items"], root)
            kind = kind.replace("array", f"list of {item.get('type', '')}")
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
