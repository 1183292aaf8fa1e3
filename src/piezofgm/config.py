"""Configuration: defaults, merging and validation.

The JSON schema ``piezofgm/schema/config.schema.yaml`` (also used by the
workflow's ``validate``) is the single source of the keys, their types, ranges
and defaults. :func:`resolve_config` fills missing keys with the defaults and
raises :class:`ConfigError` naming the key path of the first problem.
"""

from __future__ import annotations

import copy
from functools import lru_cache
from importlib import resources
from typing import Any, Mapping

import yaml


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type or out of range.

    The message starts with the dotted key path, e.g.
    ``beam.thickness must be > 0, got -0.4``.
    """

    def __init__(self, path: str, message: str):
        self.path = path
        super().__init__(f"{path} {message}" if path else message)


@lru_cache(maxsize=1)
def schema() -> dict:
    """The configuration schema as a dict."""
    text = resources.files("piezofgm").joinpath("schema/config.schema.yaml").read_text()
    return yaml.safe_load(text)


def _defaults(node: Mapping) -> Any:
    if node.get("type") == "object" and "properties" in node:
        return {k: _defaults(v) for k, v in node["properties"].items()}
    return copy.deepcopy(node.get("default"))


def default_config() -> dict:
    """The full default configuration (the paper case)."""
    return _defaults(schema())


def _merge(base: dict, over: Mapping) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def resolve_config(config: Mapping | None = None) -> dict:
    """Merge ``config`` onto the defaults and validate the result.

    Parameters
    ----------
    config : mapping, optional
        A (possibly partial) configuration with the keys of
        ``config/config.yaml``; missing keys take the defaults.

    Returns
    -------
    dict
        The complete, validated configuration.

    Raises
    ------
    ConfigError
        Naming the key path of the first invalid value.
    """
    merged = _merge(default_config(), dict(config or {}))
    validate_config(merged)
    return merged


def validate_config(config: Mapping) -> None:
    """Validate a complete configuration against the schema.

    Raises
    ------
    ConfigError
        Naming the key path and what is wrong.
    """
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema())
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        path = ".".join(str(p) for p in e.absolute_path)
        raise ConfigError(path, e.message)
