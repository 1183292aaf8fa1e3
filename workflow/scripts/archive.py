"""Archive the results of a run, and verify an archive.

    python workflow/scripts/archive.py create [--results results] [--out DIR]
    python workflow/scripts/archive.py verify FILE

``create`` writes ``<results>/archive/piezofgm-<config digest>.tar.gz`` holding

* ``results/...``: every file of the run (artifacts, tables, figures, logs,
  benchmarks, provenance sidecars; not earlier archives, not the temporary
  files of an interrupted job),
* ``config/config.resolved.json``: the configuration the results were built
  from, gathered from the artifacts' own provenance (every NetCDF artifact
  and table sidecar records, as ``config_used``, the configuration keys its
  stage used, in the shape of the configuration); its digest names the
  archive. No config file is read: what is archived is what the artifacts
  say they used,
* ``provenance.json``: package versions, git revision, platform, Python, the
  config digest and the time of archiving (UTC),
* ``MANIFEST.sha256``: the SHA-256 of every other member, in the format of
  ``sha256sum`` (so ``sha256sum -c MANIFEST.sha256`` also checks an
  unpacked archive).

Results built from different configurations (two artifacts that used
different values of the same key, e.g. after editing a key and rebuilding
only part of the pipeline) are refused, naming the key and the artifacts.

``verify`` recomputes every checksum, checks that the manifest lists exactly
the members, and that the resolved configuration is the one the archived
artifacts record and matches its digest; it exits non-zero naming each
problem (a truncated or corrupt file in one line). The archive's file name
is not checked: a renamed copy verifies by its content.

The archive's members have fixed owner, group and permissions, so two
archives of the same results differ only in ``provenance.json`` (time).
This module does file I/O only; it is a command-line utility of the
workflow, not part of the numerical library.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import gzip
import hashlib
import io
import json
import platform
import sys
import tarfile
import zlib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from piezofgm.config import merge_config  # noqa: E402
from piezofgm.io import artifacts  # noqa: E402

MANIFEST = "MANIFEST.sha256"
PROVENANCE = "provenance.json"
RESOLVED = "config/config.resolved.json"
SIDECAR = ".provenance.json"


class ArchiveError(Exception):
    """The results cannot be archived (one line per problem)."""


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _result_files(results: Path) -> list[Path]:
    out = []
    for p in sorted(results.rglob("*")):
        rel = p.relative_to(results)
        if not p.is_file() or rel.parts[0] == "archive":
            continue
        if p.name.startswith(".") and p.name.endswith(".part"):
            continue  # temporary file of an interrupted job
        out.append(p)
    return out


def _add(tar: tarfile.TarFile, name: str, data: bytes, mtime: float) -> None:
    info = tarfile.TarInfo(name)
    info.size = len(data)
    info.mtime = int(mtime)
    info.mode = 0o644
    info.uid = info.gid = 0
    info.uname = info.gname = ""
    tar.addfile(info, io.BytesIO(data))


def _config_used(name: str, data: bytes) -> dict | None:
    """The ``config_used`` record of an artifact (NetCDF or table sidecar); None if it is neither.

    Raises ArchiveError if the artifact has no record (built before the
    record existed: rebuild it) or cannot be read.
    """
    if name.endswith(".nc"):
        import netCDF4

        try:
            with netCDF4.Dataset("inmemory.nc", memory=data) as ds:
                text = ds.getncattr("config_used") if "config_used" in ds.ncattrs() else None
        except OSError as exc:
            raise ArchiveError(f"{name}: not a readable NetCDF file ({exc})") from None
    elif name.endswith(SIDECAR):
        text = json.loads(data).get("config_used")
    else:
        return None
    if text is None:
        raise ArchiveError(f"{name}: no config_used record in its provenance (built by an "
                           "older version; rebuild it)")
    return json.loads(text)


def _leaves(tree: dict, prefix: str = "") -> dict[str, object]:
    out = {}
    for k, v in tree.items():
        path = f"{prefix}{k}"
        if isinstance(v, dict):  # an empty mapping: nothing used
            out.update(_leaves(v, path + "."))
        else:
            out[path] = v
    return out


SCENARIO_RECORDS = "scenario_configs"


def _scenario_of(name: str) -> str | None:
    """The scenario of an archived file ``results/scenarios/<scenario>/...``; None for the paper case."""
    parts = name.split("/")
    return parts[2] if len(parts) > 3 and parts[:2] == ["results", "scenarios"] else None


def gathered_config(files: dict[str, bytes]) -> dict:
    """The union of the configuration records of the artifacts among ``files`` ({name: bytes}).

    A scenario's artifacts (``results/scenarios/<name>/``) record that
    scenario's configuration: their records are gathered apart, under
    ``scenario_configs.<name>``. Raises ArchiveError naming every key two
    artifacts used with different values, and the artifacts.
    """
    values: dict[str, dict[str, list[str]]] = {}
    merged: dict = {}
    for name in sorted(files):
        used = _config_used(name, files[name])
        if used is None:
            continue
        scenario = _scenario_of(name)
        if scenario is not None:
            used = {SCENARIO_RECORDS: {scenario: used}}
        for path, v in _leaves(used).items():
            values.setdefault(path, {}).setdefault(artifacts.config_json({"v": v}), []).append(name)
        merged = merge_config(merged, used)
    if not values:
        raise ArchiveError("no artifact with a configuration record among the results")
    mixed = []
    for path, by_value in sorted(values.items()):
        if len(by_value) > 1:
            parts = "; ".join(f"{json.loads(v)['v']!r} in {', '.join(names)}"
                              for v, names in sorted(by_value.items(), key=lambda kv: kv[1]))
            mixed.append(f"results built from different configurations: {path} = {parts}")
    if mixed:
        raise ArchiveError("\n".join(mixed))
    return merged


def create(results: Path, out_dir: Path | None = None) -> Path:
    """Write the archive of ``results`` and return its path.

    The archive's resolved configuration and name come from the artifacts'
    provenance (:func:`gathered_config`). Raises ArchiveError for mixed
    configurations, an artifact without a record or an empty directory.
    """
    results = Path(results)
    if not results.is_dir():
        raise ArchiveError(f"no results directory {results}")
    members: list[tuple[str, bytes, float]] = []
    for p in _result_files(results):
        members.append(
            (f"results/{p.relative_to(results).as_posix()}", p.read_bytes(), p.stat().st_mtime)
        )
    if not members:
        raise ArchiveError(f"{results} holds no files; run the workflow first")
    config = gathered_config({name: data for name, data, _ in members})
    digest = artifacts.config_digest(config)
    out_dir = Path(out_dir) if out_dir is not None else results / "archive"
    now = _dt.datetime.now(_dt.timezone.utc)
    members.append(
        (RESOLVED, (json.dumps(config, indent=2, sort_keys=True) + "\n").encode(), now.timestamp())
    )
    provenance = {
        "config_digest": digest,
        "config_source": "the config_used records of the archived artifacts",
        "git_revision": artifacts.git_revision(),
        "package_versions": artifacts.package_versions(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "archived_at": now.isoformat(timespec="seconds"),
        "result_files": sum(1 for name, _, _ in members if name.startswith("results/")),
    }
    members.append(
        (PROVENANCE, (json.dumps(provenance, indent=2, sort_keys=True) + "\n").encode(), now.timestamp())
    )
    manifest = "".join(f"{_sha256(data)}  {name}\n" for name, data, _ in members)
    members.append((MANIFEST, manifest.encode(), now.timestamp()))

    target = out_dir / f"piezofgm-{digest}.tar.gz"
    with artifacts.atomic_path(target) as tmp:
        with open(tmp, "wb") as raw:
            with gzip.GzipFile(fileobj=raw, mode="wb", mtime=0, filename="") as gz:
                with tarfile.open(fileobj=gz, mode="w", format=tarfile.PAX_FORMAT) as tar:
                    for name, data, mtime in members:
                        _add(tar, name, data, mtime)
    return target


def _read_members(archive: Path) -> tuple[dict[str, bytes], list[str]]:
    """Every regular member's bytes, and the problems of the others."""
    problems, contents = [], {}
    with tarfile.open(archive, mode="r:gz") as tar:
        for m in tar.getmembers():
            if not m.isfile():
                problems.append(f"{m.name}: not a regular file")
            elif m.name.startswith("/") or ".." in Path(m.name).parts:
                problems.append(f"{m.name}: unsafe member path")
            else:
                contents[m.name] = tar.extractfile(m).read()
    return contents, problems


def _check_manifest(contents: dict[str, bytes]) -> list[str]:
    problems, listed = [], {}
    for n, line in enumerate(contents[MANIFEST].decode(errors="replace").splitlines(), 1):
        digest, sep, name = line.partition("  ")
        if not sep or len(digest) != 64:
            problems.append(f"{MANIFEST} line {n} is malformed")
            continue
        listed[name] = digest
    for name, digest in sorted(listed.items()):
        if name not in contents:
            problems.append(f"{name}: listed in {MANIFEST} but missing")
        elif _sha256(contents[name]) != digest:
            problems.append(f"{name}: checksum mismatch")
    for name in sorted(set(contents) - set(listed) - {MANIFEST}):
        problems.append(f"{name}: not listed in {MANIFEST}")
    return problems


def _check_config(contents: dict[str, bytes]) -> list[str]:
    problems = []
    prov = json.loads(contents[PROVENANCE])
    config = json.loads(contents[RESOLVED])
    digest = artifacts.config_digest(config)
    if prov.get("config_digest") != digest:
        problems.append(f"{PROVENANCE}: config_digest does not match {RESOLVED}")
    try:
        recorded = gathered_config({k: v for k, v in contents.items() if k.startswith("results/")})
    except ArchiveError as exc:
        problems += str(exc).splitlines()
    else:
        if artifacts.config_digest(recorded) != digest:
            problems.append(f"{RESOLVED} is not the configuration the archived artifacts record")
    for key in ("git_revision", "package_versions", "platform", "archived_at"):
        if key not in prov:
            problems.append(f"{PROVENANCE}: no {key}")
    return problems


def verify(archive: Path) -> list[str]:
    """Problems found in ``archive`` (empty if it is sound); by content, whatever its name."""
    archive = Path(archive)
    try:
        contents, problems = _read_members(archive)
    except (OSError, EOFError, tarfile.TarError, zlib.error) as exc:
        what = "truncated" if isinstance(exc, EOFError) else "corrupt or not a .tar.gz"
        return [f"cannot read {archive}: {what} ({type(exc).__name__}: {exc})"]
    if MANIFEST not in contents:
        return problems + [f"{MANIFEST} missing"]
    problems += _check_manifest(contents)
    for required in (PROVENANCE, RESOLVED):
        if required not in contents:
            problems.append(f"{required} missing")
    if not any(n.startswith("results/") for n in contents):
        problems.append("no results in the archive")
    elif not problems:
        try:
            problems += _check_config(contents)
        except (ValueError, UnicodeDecodeError) as exc:
            problems.append(f"{PROVENANCE} or {RESOLVED} is not valid JSON ({exc})")
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("create", help="archive the results")
    c.add_argument("--results", default="results")
    c.add_argument("--out", default=None, help="directory (default: <results>/archive)")
    v = sub.add_parser("verify", help="check an archive")
    v.add_argument("file")
    args = parser.parse_args(argv)
    if args.command == "create":
        try:
            print(create(Path(args.results), args.out))
        except ArchiveError as exc:
            for line in str(exc).splitlines():
                print(f"archive: {line}", file=sys.stderr)
            return 1
        return 0
    problems = verify(Path(args.file))
    if len(problems) == 1:
        print(f"verify-archive: {args.file}: {problems[0]}", file=sys.stderr)
        return 1
    for p in problems:
        print(f"verify-archive: {p}", file=sys.stderr)
    if problems:
        print(f"verify-archive: {args.file}: {len(problems)} problems", file=sys.stderr)
        return 1
    print(f"verify-archive: {args.file}: OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
