"""The end-of-run summary: what a reader of the results wants to see first.

:func:`results_summary` reads a results directory; :func:`run_summary` turns the rows of ``claims.csv`` and ``table1.csv`` and
the names of the verified controllers into a few lines of text, printed by
the workflow when a run succeeds and by ``piezofgm summary``.
"""

from __future__ import annotations

import csv
import os
import re
from pathlib import Path
from typing import Mapping, Sequence

__all__ = ["run_summary", "results_summary", "controller_names", "worst_unflagged"]


def worst_unflagged(table1: Sequence[Mapping[str, str]]) -> tuple[float, Mapping[str, str]] | None:
    """The largest absolute deviation of Table 1 outside the cells flagged as the paper's inconsistencies.

    Examples
    --------
    >>> worst_unflagged([{"deviation_pct": "-0.2", "flag": ""}, {"deviation_pct": "1.4", "flag": "paper"}])
    (0.2, {'deviation_pct': '-0.2', 'flag': ''})
    >>> worst_unflagged([]) is None
    True
    """
    worst = None
    for row in table1:
        if row.get("flag") or row.get("deviation_pct", "") == "":
            continue
        dev = abs(float(row["deviation_pct"]))
        if worst is None or dev > worst[0]:
            worst = (dev, row)
    return worst


def _number_key(text: str) -> tuple:
    """Sort key reading the numbers in ``text`` as numbers (``n2 < n5 < n50 < n300``, ``6.2 < 6.10``)."""
    parts = re.split(r"(\d+(?:\.\d+)?)", text)
    return tuple((0, float(p), "") if i % 2 else (1, 0.0, p) for i, p in enumerate(parts) if p)


def _section_key(section: str) -> tuple:
    """Sort key of a paper section (``5``, ``6.2``, ``6.10``; text after them)."""
    return tuple((0, int(p), "") if p.isdigit() else (1, 0, p) for p in re.split(r"[.\s,]+", section) if p)


def controller_names(names: Sequence[str]) -> list[str]:
    """Controller artifact names in reading order: by kind, then by n as a number.

    Examples
    --------
    >>> controller_names(["robust_n300", "nominal_n50", "robust_n2", "robust_n50", "robust_n0.5"])
    ['nominal_n50', 'robust_n0.5', 'robust_n2', 'robust_n50', 'robust_n300']
    """
    return sorted(names, key=_number_key)


def _failing_by_section(claims: Sequence[Mapping[str, str]]) -> str:
    """``Sec. 6.2: 3, Sec. 6.3: 1``: failing claims by the first section their ``paper_section`` names
    (``6.2, Fig. 5`` and ``6.2`` are both Sec. 6.2)."""
    counts: dict[str, int] = {}
    for r in claims:
        if r.get("holds", "") == "False":
            first = re.search(r"\d+(?:\.\d+)*", r.get("paper_section", ""))
            section = first[0] if first else "?"
            counts[section] = counts.get(section, 0) + 1
    return ", ".join(f"Sec. {s}: {counts[s]}" for s in sorted(counts, key=_section_key))


def run_summary(claims: Sequence[Mapping[str, str]], table1: Sequence[Mapping[str, str]],
                controllers: Sequence[str], *, results: str = "results") -> str:
    """A short text summary of a run.

    Parameters
    ----------
    claims : sequence of mapping
        Rows of ``claims.csv`` (column ``holds``: ``"True"``, ``"False"`` or
        empty for a value that is only reported; ``paper_section``).
    table1 : sequence of mapping
        Rows of ``table1.csv`` (columns ``n``, ``mode``, ``piezo``,
        ``deviation_pct``, ``flag``); may be empty.
    controllers : sequence of str
        Names of the controllers the run wrote (each verified before it was
        written), e.g. ``"robust_n2"``.
    results : str
        Where the results are (for the closing lines).

    Returns
    -------
    str
        Lines: claims holding out of those evaluated, the failing ones
        counted by the paper section they cite first, and where each claim is explained
        (``tables/claims.md``), the worst Table 1 deviation that the paper's
        own inconsistencies do not explain, the verified controllers (by
        kind, then n as a number), and where the report, tables and figures
        are.

    Examples
    --------
    >>> claims = [{"claim": "a", "paper_section": "6.2", "holds": "True"},
    ...           {"claim": "b", "paper_section": "6.2", "holds": "False"},
    ...           {"claim": "c", "paper_section": "6.4", "holds": ""}]
    >>> table1 = [{"n": "0", "mode": "1", "piezo": "True", "deviation_pct": "0.0753", "flag": ""},
    ...           {"n": "0", "mode": "2", "piezo": "False", "deviation_pct": "1.4", "flag": "paper"}]
    >>> print(run_summary(claims, table1, ["nominal_n2", "robust_n2"]))
    claims: 1 of 2 evaluated hold (1 reported only)
    failing claims by paper section: Sec. 6.2: 1; each claim, its metric and threshold: results/tables/claims.md
    Table 1: worst unflagged deviation 0.0753 % (n = 0, mode 1, with piezo); 1 cell flagged as inconsistent in the paper
    controllers: 2 written, each verified (closed-loop stability, achieved H-infinity norm): nominal_n2, robust_n2
    report: snakemake --report results/report.html; tables: results/tables/; figures: results/figures/
    """
    evaluated = [r for r in claims if r.get("holds", "") in ("True", "False")]
    holding = sum(r["holds"] == "True" for r in evaluated)
    lines = [f"claims: {holding} of {len(evaluated)} evaluated hold "
             f"({len(claims) - len(evaluated)} reported only)"]
    failing = _failing_by_section(claims)
    if failing:
        lines.append(f"failing claims by paper section: {failing}; each claim, its metric and threshold: "
                     f"{results}/tables/claims.md")
    worst = worst_unflagged(table1)
    if worst is not None:
        dev, row = worst
        flagged = sum(bool(r.get("flag")) for r in table1)
        layers = "with" if row.get("piezo") == "True" else "without"
        lines.append(f"Table 1: worst unflagged deviation {dev:.4g} % (n = {row['n']}, mode {row['mode']}, "
                     f"{layers} piezo); {flagged} cell{'s' if flagged != 1 else ''} flagged as "
                     f"inconsistent in the paper")
    if controllers:
        lines.append(f"controllers: {len(controllers)} written, each verified (closed-loop stability, "
                     f"achieved H-infinity norm): {', '.join(controller_names(controllers))}")
    lines.append(f"report: snakemake --report {results}/report.html; tables: {results}/tables/; "
                 f"figures: {results}/figures/")
    return "\n".join(lines)


def _read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def results_summary(results: str | os.PathLike = "results") -> str | None:
    """The summary of :func:`run_summary` for a results directory.

    Parameters
    ----------
    results : str or path-like
        The directory of a run (``tables/claims.csv``, ``tables/table1.csv``,
        ``synthesis/*.nc``; a line points to ``tables/findings.md`` if the
        run wrote it).

    Returns
    -------
    str or None
        The summary text, or None if the directory holds no
        ``tables/claims.csv`` (the run has not built the tables).

    Examples
    --------
    >>> import tempfile
    >>> results_summary(tempfile.mkdtemp()) is None
    True
    """
    results = Path(results)
    claims_csv = results / "tables" / "claims.csv"
    if not claims_csv.is_file():
        return None
    table1_csv = results / "tables" / "table1.csv"
    table1 = _read_csv(table1_csv) if table1_csv.is_file() else []
    controllers = controller_names([p.stem for p in (results / "synthesis").glob("*.nc")])
    text = run_summary(_read_csv(claims_csv), table1, controllers, results=os.fspath(results))
    counts, outcomes = design_solve_counts(results)
    if counts:
        text += "\n" + _solve_line(counts, outcomes)
    findings = results / "tables" / "findings.md"
    if findings.is_file():
        text += (f"\nfindings: where each finding of the paper holds, the best reading and the paper numbers no "
                 f"reading reproduces: {os.fspath(findings)}")
    warned = _logged_warnings(results / "logs")
    if warned:
        where = ", ".join(f"{where} ({count})" for where, count in sorted(warned.items()))
        text += (f"\nsolver/library warnings: {sum(warned.values())} logged, each explained in its job's log "
                 f"under {os.fspath(results)}/logs/: {where}")
    return text


def _logged_warnings(logs: Path) -> dict[str, int]:
    """Python warnings (a solver's) the stage logs recorded, counted by stage and case.

    The lines are those of ``workflow/scripts/pipeline_io.py``:
    ``WARNING stage <rule>, <case>: Python warning <category> from <file>: <text>``
    (a stage's own warnings, e.g. an unmatched LQR weight, are not counted). The
    paper case's scope (``scope = results``) is left out, a scenario's is named
    ``scenario <name>``.
    """
    counts: dict[str, int] = {}
    for log in sorted(logs.rglob("*.log")) if logs.is_dir() else []:
        for line in log.read_text(errors="replace").splitlines():
            if line.startswith("WARNING stage ") and ": Python warning " in line:
                where = line[len("WARNING "):].split(": Python warning ", 1)[0]
                where = re.sub(r", scope = (?:\S*/)?scenarios/([^,/]+)", r", scenario \1", where)
                where = re.sub(r", scope = [^,]+", "", where)
                counts[where] = counts.get(where, 0) + 1
    return counts


def design_solve_counts(results: str | os.PathLike) -> tuple[dict[str, int], dict[str, int]]:
    """The LMI solves of every design of a run, by final status, and the designs by outcome.

    Reads the synthesis artifacts of the run and of its scenarios
    (``synthesis/*.nc``, ``scenarios/*/synthesis/*.nc``): a controller's counts
    from its ``synthesis_info`` (``solve_counts.<status>``), a record's from its
    ``solve_counts`` attribute; a controller's outcome is ``verified``, a
    record's its ``outcome``.

    Returns
    -------
    (dict, dict)
        Solves by status (``inaccurate_rejected``: inaccurate solutions that
        failed the residual check, also counted as ``optimal_inaccurate``) and
        designs by outcome (``unreadable``: a file that is not a NetCDF file).

    Examples
    --------
    >>> import tempfile
    >>> design_solve_counts(tempfile.mkdtemp())
    ({}, {})
    """
    import json

    import netCDF4

    results = Path(results)
    counts: dict[str, int] = {}
    outcomes: dict[str, int] = {}
    files = sorted(results.glob("synthesis/*.nc")) + sorted(results.glob("scenarios/*/synthesis/*.nc"))
    for path in files:
        try:
            with netCDF4.Dataset(path) as nc:
                attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
        except OSError:  # not (yet) a NetCDF file: counted, not read
            outcomes["unreadable"] = outcomes.get("unreadable", 0) + 1
            continue
        if "synthesis_info" in attrs:
            info = json.loads(attrs["synthesis_info"])
            found = {k.split(".", 1)[1]: int(v) for k, v in info.items() if k.startswith("solve_counts.")}
            outcome = "verified"
        else:
            found = {k: int(v) for k, v in json.loads(attrs.get("solve_counts", "{}")).items()}
            outcome = str(attrs.get("outcome", "not_found"))
        outcomes[outcome] = outcomes.get(outcome, 0) + 1
        for k, v in found.items():
            counts[k] = counts.get(k, 0) + v
    return counts, outcomes


def _solve_line(counts: Mapping[str, int], outcomes: Mapping[str, int]) -> str:
    total = sum(v for k, v in counts.items() if k != "inaccurate_rejected")
    parts = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
    designs = ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items()))
    return f"LMI solves: {total} ({parts}); designs by outcome: {designs}"
