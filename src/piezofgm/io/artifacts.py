"""Artifact writing shared by the pipeline stages.

Every artifact the pipeline writes goes through this module, so that all of
them carry the same provenance (config section used, package versions, git
revision), every NetCDF variable has ``units`` and ``long_name``, and every
file appears atomically (written to a temporary file beside the target, then
renamed): an interrupted job never leaves a file that looks complete.

No wall-clock time and no host name is ever written into an artifact, so a
rebuilt artifact with the same content is byte-for-byte identical in its data.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import logging
import os
import subprocess
import sys
import tempfile
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from piezofgm.config import merge_config

PACKAGES = (
    "piezofgm",
    "numpy",
    "scipy",
    "cvxpy",
    "clarabel",
    "control",
    "xarray",
    "netCDF4",
    "matplotlib",
    "snakemake",
)


def jsonable(obj: Any) -> Any:
    """Convert params (Snakemake Namedlists, numpy scalars) to plain JSON types."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):
        return obj.item()
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)




def config_json(config: Mapping) -> str:
    """Canonical JSON text of a config section (sorted keys, no spaces)."""
    return json.dumps(jsonable(config), sort_keys=True, separators=(",", ":"))


def config_digest(config: Mapping) -> str:
    """First 16 hex digits of the SHA-256 of :func:`config_json`."""
    return hashlib.sha256(config_json(config).encode()).hexdigest()[:16]


def package_versions() -> dict[str, str]:
    """Installed versions of the packages the results depend on."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def git_revision() -> str:
    """Git revision of the working directory, with ``-dirty`` if modified."""
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


# Params that only trigger reruns (the digest of the library code a rule
# imports) are not stored: the code is identified by the git revision and the
# package version, and a code change that leaves a result unchanged must give
# the same bytes, so that the stages downstream do not rerun.
RERUN_ONLY_PARAMS = ("code",)

# The param naming where in the run's configuration each of the other params
# comes from ({param: dotted key path}); read by :func:`config_used`, not
# stored as a value and not passed to a study function.
CONFIG_PATHS_PARAM = "config_paths"
NON_STUDY_PARAMS = RERUN_ONLY_PARAMS + (CONFIG_PATHS_PARAM,)


def config_used(config: Mapping) -> dict:
    """The configuration keys a job used, in the shape of the run's configuration.

    Parameters
    ----------
    config : mapping
        The job's params; ``config["config_paths"]`` maps the name of each
        param taken from the run's configuration to its dotted key path
        (``{"modes": "reduction.modes"}``; the empty path for a param holding
        several sections). Params it does not name (values
        of the stage itself, such as a figure's name) are not configuration.

    Returns
    -------
    dict
        The nested sub-configuration (``{"reduction": {"modes": 2}}``); a
        mapping value is stored as the section (or the part of it) it is.

    Raises
    ------
    KeyError
        If a path names a param the job does not have.

    Examples
    --------
    >>> config_used({"modes": 2, "figure": "fig03",
    ...              "config_paths": {"modes": "reduction.modes"}})
    {'reduction': {'modes': 2}}
    """
    out: dict = {}
    for name, path in sorted(dict(config.get(CONFIG_PATHS_PARAM) or {}).items()):
        if name not in config:
            raise KeyError(f"config_paths names {name!r}, which is not a param of the job")
        value = jsonable(config[name])
        for key in reversed(str(path).split(".") if path else []):
            value = {key: value}
        out = merge_config(out, value)
    return out


def provenance(config: Mapping, title: str, source: str) -> dict[str, str]:
    """Global attributes of an artifact (CF-style plus provenance).

    ``config`` (the job's params, as JSON with its digest) and
    ``config_used`` (the configuration keys they come from, in the shape of
    the run's configuration, see :func:`config_used`; what an archive
    gathers and checks).
    """
    used = config_used(config)
    config = {k: v for k, v in config.items() if k not in NON_STUDY_PARAMS}
    return {
        "Conventions": "CF-1.10",
        "title": title,
        "institution": "piezofgm",
        "source": source,
        "references": "Xu, Li & Guo (2018), Smart Structures and Systems",
        "config": config_json(config),
        "config_digest": config_digest(config),
        "config_used": config_json(used),
        "package_versions": json.dumps(package_versions(), sort_keys=True),
        "git_revision": git_revision(),
    }


def _umask() -> int:
    """The process's file-mode creation mask (read without changing it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; rename it to ``path`` on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # Leftovers of an earlier, killed attempt at the same target.
    for stale in path.parent.glob(f".{path.name}.*.part"):
        stale.unlink(missing_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    # mkstemp creates the file with mode 0600; the result gets the mode any
    # other tool would give a new file (0666 less the umask).
    os.chmod(tmp, 0o666 & ~_umask())
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def variable(dims, data, units: str, long_name: str, **attrs) -> tuple:
    """An xarray variable tuple ``(dims, data, attrs)`` with units and long name.

    Parameters
    ----------
    dims : str or tuple of str
        Dimension names (``()`` for a scalar).
    data : array_like
        Values.
    units, long_name : str
        CF attributes every artifact variable carries.
    **attrs
        Further attributes.
    """
    return (dims, np.asarray(data), {"units": units, "long_name": long_name, **attrs})


def check_metadata(ds) -> None:
    """Raise ValueError if a variable or coordinate lacks units or long_name."""
    missing = [
        f"{name}: {attr}"
        for name, var in {**ds.data_vars, **ds.coords}.items()
        for attr in ("units", "long_name")
        if attr not in var.attrs
    ]
    if missing:
        raise ValueError("artifact variables without metadata: " + ", ".join(missing))


# Keys (or dotted-key segments) that hold run times: they differ between two
# runs of the same job, so they belong in the log and the benchmark file, not
# in an artifact (a rebuilt artifact must have the same bytes).
RUN_TIME_KEYS = frozenset(
    {"times", "timing", "timings", "elapsed", "elapsed_s", "wall_time", "cpu_time",
     "solve_time", "setup_time", "runtime", "run_time"}
)


def is_run_time_key(key: str) -> bool:
    """True if a (dotted) key names a run time: a segment in :data:`RUN_TIME_KEYS`,
    ``time`` or ``time_<step>``."""
    parts = (part.lower() for part in str(key).split("."))
    return any(p in RUN_TIME_KEYS or p == "time" or p.startswith("time_") for p in parts)


def _drop_run_times(obj: Any, prefix: str, dropped: list[str]) -> Any:
    if isinstance(obj, Mapping):
        out = {}
        for k, v in obj.items():
            name = f"{prefix}.{k}" if prefix else str(k)
            if is_run_time_key(k):
                dropped.append(name)
            else:
                out[k] = _drop_run_times(v, name, dropped)
        return out
    return obj


def strip_run_times(attrs: Mapping[str, Any]) -> tuple[dict, list[str]]:
    """Remove run-time entries from attributes (also inside JSON-valued ones).

    Returns
    -------
    (dict, list of str)
        The cleaned attributes and the dotted names of what was removed.
    """
    dropped: list[str] = []
    out: dict = {}
    for k, v in attrs.items():
        if is_run_time_key(k):
            dropped.append(k)
            continue
        if isinstance(v, str) and v.startswith("{"):
            try:
                parsed = json.loads(v)
            except ValueError:
                parsed = None
            if isinstance(parsed, dict):
                n = len(dropped)
                cleaned = _drop_run_times(parsed, k, dropped)
                if len(dropped) > n:
                    v = json.dumps(cleaned, sort_keys=True)
        out[k] = v
    return out, dropped


def write_netcdf(ds, path, *, config: Mapping, title: str, source: str) -> None:
    """Write an xarray Dataset as NetCDF-4 with provenance, atomically.

    Parameters
    ----------
    ds : xarray.Dataset
        Every data variable and coordinate must have ``units`` and ``long_name``.
    path : path-like
        Target file.
    config : mapping
        The config values the job used (stored as JSON with its digest).
    title, source : str
        CF ``title`` and ``source`` attributes (``source``: the stage).
    """
    check_metadata(ds)
    ds = ds.copy()
    ds.attrs, dropped = strip_run_times(ds.attrs)
    if dropped:
        logging.getLogger("piezofgm.stage").info(
            "not stored in %s (run times vary between runs; see the benchmark file): %s",
            Path(path).name,
            ", ".join(dropped),
        )
    ds.attrs.update(provenance(config, title, source))
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, format="NETCDF4", engine="netcdf4")


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return format(v, ".6g")
    if hasattr(v, "item"):
        return _fmt(v.item())
    return "" if v is None else str(v)


def write_table(
    rows: Sequence[Mapping[str, Any]],
    csv_path,
    md_path=None,
    *,
    config: Mapping,
    title: str,
    source: str,
    columns: Iterable[str] | None = None,
) -> None:
    """Write a table as CSV (with a ``.provenance.json`` sidecar) and Markdown.

    The CSV stays plain (one header row) so any tool reads it; its provenance
    sits in ``<csv>.provenance.json``. The Markdown file, for people, carries
    the title and provenance as a leading comment.
    """
    columns = list(columns) if columns is not None else list(rows[0].keys())
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for r in rows:
        writer.writerow([_fmt(r.get(c)) for c in columns])
    prov = provenance(config, title, source)
    with atomic_path(csv_path) as tmp:
        tmp.write_text(buf.getvalue())
    with atomic_path(str(csv_path) + ".provenance.json") as tmp:
        tmp.write_text(json.dumps(prov, indent=2, sort_keys=True) + "\n")
    if md_path is not None:
        lines = [
            _markdown_comment(title, source, prov),
            "",
            f"**{title}**",
            "",
            "| " + " | ".join(columns) + " |",
            "|" + "|".join("---" for _ in columns) + "|",
        ]
        lines += ["| " + " | ".join(_fmt(r.get(c)) for c in columns) + " |" for r in rows]
        with atomic_path(md_path) as tmp:
            tmp.write_text("\n".join(lines) + "\n")


def _markdown_comment(title: str, source: str, prov: Mapping[str, str]) -> str:
    """The leading comment of a Markdown file: what it is and where it comes from."""
    return f"<!-- {title}; source: {source}; config digest {prov['config_digest']}; git {prov['git_revision']} -->"


def write_markdown(text: str, path, *, config: Mapping, title: str, source: str) -> None:
    """Write a Markdown document, atomically, after a comment naming its title, source and provenance
    (the config digest of the job's params and the git revision), with the provenance in a
    ``<path>.provenance.json`` sidecar, as :func:`write_table` does for a CSV (the archive gathers
    its ``config_used``)."""
    prov = provenance(config, title, source)
    with atomic_path(path) as tmp:
        tmp.write_text(_markdown_comment(title, source, prov) + "\n\n" + text)
    with atomic_path(str(path) + ".provenance.json") as tmp:
        tmp.write_text(json.dumps(prov, indent=2, sort_keys=True) + "\n")


def save_figure(fig, paths: Iterable, *, dpi: int = 150) -> None:
    """Save a matplotlib figure to each path (format from the suffix), atomically.

    PNG and PDF metadata that would embed the creation time are removed, so
    the same figure gives the same bytes.
    """
    for p in paths:
        suffix = Path(p).suffix.lstrip(".")
        meta = {"Software": None} if suffix == "png" else {"CreationDate": None, "Producer": None}
        with atomic_path(p) as tmp:
            fig.savefig(tmp, format=suffix, dpi=dpi, metadata=meta)
