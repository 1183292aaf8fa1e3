"""Stage ``findings``: where each finding of the paper holds, rendered from the run's tables.

The stage reads the assumption map (``tables/assumptions.csv``,
:mod:`piezofgm.studies.assumptions`), the paper case's claims
(``tables/claims.csv``: its ``paper_value`` column holds the paper's
numbers), Table 1 (``tables/table1.csv``) and the control comparison
(``tables/control_comparison.csv``), and writes ``tables/findings.md``.
Every sentence of it is rendered from those rows:

- the best reading (:func:`piezofgm.studies.assumptions.best_scenario`)
  with its criterion;
- what the paper case shows: Table 1's worst deviation outside the cells
  the paper gets inconsistent, the robust controller's figures over n, and
  the comparison with LQR and LQG;
- for every finding of the paper (a claim of
  :data:`~piezofgm.studies.assumptions.PAPER_FINDINGS`, its cases n taken
  together): its section, the readings where it holds, where it does not,
  and where it is not evaluated, by reason (:func:`not_evaluated_reason`:
  no controller with a proof that none exists, no controller without one,
  or another reason); whether the ranking scores it; the paper's number;
- the paper's numbers that no reading reproduces, with our values and the
  checks that quote the same number (e.g. the open-loop settling time, the
  limit the LQR approaches as R grows);
- the paper's robust design (``control.robust.multiplier: scalar``, one
  multiplier) against the D-K search (``per_block``): for each reading that
  changes the multiplier, the findings whose verdict differs from that of the
  reading with the other multiplier under the same truncation bound
  (:func:`method_pairs`); each such finding's block says which search makes
  it hold.

A reading is the paper case (``paper``) or a scenario. A claim a reading does
not compute (a case n it has not) is left out, not counted as not evaluated.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any, Mapping, Sequence

from piezofgm.studies.assumptions import (ASSUMPTIONS_COLUMNS, PAPER_SCENARIO, best_scenario, claim_key,
                                          is_paper_finding, scored_findings, verdict)
from piezofgm.studies.summary import worst_unflagged
from piezofgm.studies.synthesis_records import OUTCOME_TEXT
from piezofgm.studies.tables import Table

__all__ = ["METHODS", "MULTIPLIER_KEY", "BOUND_KEY", "statement_case", "not_evaluated_reason", "method_pairs",
           "findings_markdown"]

#: How the findings name the robust designs' multiplier searches (``control.robust.multiplier``).
METHODS = {"scalar": "the paper's method (one scalar multiplier)",
           "per_block": "the D-K search (one multiplier per block)"}
MULTIPLIER_KEY = "control.robust.multiplier"
BOUND_KEY = "reduction.error_bound.kind"

_CASE = re.compile(r" \(n = (?P<n>[^)]*)\)")
_RECORD = re.compile(r"controller certified \(LMI search\), n = (?P<n>\S+)$")
_ABSENT = "not evaluated: this scenario's claims table has no such claim"
#: Claims of the paper case's claims table shown in "what the paper case shows" (the LQR comparison).
_LQR_CLAIMS = ("same performance with less voltage than", "better performance than",
               "LQR settling time tends to the open-loop settling time")


def statement_case(key: str) -> tuple[str, str]:
    """A normalised claim name split into the statement and its case n (``""`` if it has none).

    Examples
    --------
    >>> statement_case("robust controller stabilises the full model (n = 2)")
    ('robust controller stabilises the full model', '2')
    >>> statement_case("smaller n needs a larger initial control voltage (robust controller, per design)")
    ('smaller n needs a larger initial control voltage (robust controller, per design)', '')
    """
    m = _CASE.search(str(key))
    if not m:
        return str(key), ""
    return str(key)[: m.start()] + str(key)[m.end():], m.group("n")


def not_evaluated_reason(metric: Any) -> str:
    """Why a cell of the map has no verdict, from its metric (``""`` if it is not "not evaluated").

    A design without a controller is named as such, with a proof that none
    exists (``<kind> synthesis infeasible``) apart from one without a proof
    (the undecided outcomes: a solver failure, a failed verification, a search
    that found none); the record's details after the outcome are cut.

    Examples
    --------
    >>> not_evaluated_reason("not evaluated: robust synthesis without a controller: solver failure "
    ...                      "(no proof either way): stage synthesis, kind robust, n = 2: ...")
    'no controller, undecided (robust synthesis without a controller: solver failure (no proof either way))'
    >>> not_evaluated_reason("not evaluated: robust synthesis infeasible: no controller exists (proof): Parrott")
    'no controller, proven infeasible (robust synthesis infeasible: no controller exists (proof))'
    >>> not_evaluated_reason("not evaluated: a trend over n, and this scenario has fewer than two n values; m")
    'a trend over n, and this scenario has fewer than two n values'
    >>> not_evaluated_reason("settling time (s)")
    ''
    """
    text = str(metric)
    if not text.startswith("not evaluated"):
        return ""
    label = ": ".join(text[len("not evaluated"):].lstrip(": ").split("; ")[0].split(": ")[:2])
    if " synthesis infeasible" in label:
        return f"no controller, proven infeasible ({label})"
    if any(t in label for t in OUTCOME_TEXT.values()):
        return f"no controller, undecided ({label})"
    return label


def _reading_cases(rows: Sequence[Mapping[str, Any]]) -> dict[str, set[str]]:
    """Reading -> the cases n it computes: those of its claims with a verdict, and those its synthesis
    records name (``<kind> controller certified (LMI search), n = <n>``: a reading without a controller)."""
    cases: dict[str, set[str]] = {}
    for r in rows:
        s, claim = str(r["scenario"]), str(r["claim"])
        found = cases.setdefault(s, set())
        record = _RECORD.search(claim)
        if record and not str(r.get("metric", "")).startswith(_ABSENT):
            found.add(record.group("n"))
        elif verdict(r["holds"]) != "":
            found.add(statement_case(claim)[1])
    return cases


def _label(r: Mapping[str, Any], cases: Mapping[str, set[str]]) -> str:
    """A finding's cell of the map as ``holds``, ``does not hold`` or ``not evaluated, <reason>``; ``""`` for
    a row the findings leave out (not a paper finding, a reported value, a case the reading does not compute)."""
    n = statement_case(str(r["claim"]))[1]
    if (not is_paper_finding(r["claim"]) or str(r.get("threshold", "")).startswith("(reported")
            or (n and n not in cases.get(str(r["scenario"]), ()))):
        return ""
    h = verdict(r["holds"])
    return ("holds" if h is True else "does not hold" if h is False
            else f"not evaluated, {not_evaluated_reason(r.get('metric', ''))}")


def _cells(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict]:
    """Statement -> its section, keys, and readings by verdict (:func:`_label`)."""
    out: dict[str, dict] = {}
    cases = _reading_cases(rows)
    for r in rows:
        label = _label(r, cases)
        if not label:
            continue
        key = str(r["claim"])
        statement, n = statement_case(key)
        info = out.setdefault(statement, {"section": r.get("paper_section", ""), "keys": [], "verdicts": {}})
        if key not in info["keys"]:
            info["keys"].append(key)
        info["verdicts"].setdefault(label, {}).setdefault(str(r["scenario"]), []).append(n)
    return out


def _readings(by_reading: Mapping[str, Sequence[str]]) -> str:
    """```a` (n = 2, 3), `b``` (no n for a claim without a case)."""
    parts = []
    for s, ns in by_reading.items():
        cases = [n for n in ns if n]
        parts.append(f"`{s}`" + (f" (n = {', '.join(cases)})" if cases else ""))
    return ", ".join(parts)


def _num(x: Any) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def _range(values: Sequence[Any], unit: str = "") -> str:
    """``a to b`` (``a`` if equal) of the finite values, ``""`` if there are none."""
    v = [x for x in map(_num, values) if math.isfinite(x)]
    if not v:
        return ""
    lo, hi = min(v), max(v)
    return (f"{lo:.4g}" if f"{lo:.4g}" == f"{hi:.4g}" else f"{lo:.4g} to {hi:.4g}") + unit


def _best_block(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    ranking = best_scenario(Table(list(rows), ASSUMPTIONS_COLUMNS, "")).rows
    top = ranking[0]
    lines = ["## The best reading", "",
             f"`{top['scenario']}`: {top['findings_holding']} of {top['findings_scored']} scored paper findings "
             f"hold (overrides `{top['overrides']}`).", "", f"Criterion: {top['criterion']}.", ""]
    paper = [r for r in ranking if r["scenario"] == PAPER_SCENARIO]
    if paper and top["scenario"] != PAPER_SCENARIO:
        lines += [f"The paper case: {paper[0]['findings_holding']} of {paper[0]['findings_scored']} "
                  f"(rank {paper[0]['rank']} of {len(ranking)}).", ""]
    return lines


def _paper_case_block(claims: Sequence[Mapping[str, Any]], table1: Sequence[Mapping[str, Any]],
                      comparison: Sequence[Mapping[str, Any]]) -> list[str]:
    lines = ["## What the paper case shows", ""]
    worst = worst_unflagged(table1)
    if worst is not None:
        dev, row = worst
        flagged = sum(bool(r.get("flag")) for r in table1)
        layers = "with" if str(row.get("piezo")) == "True" else "without"
        lines.append(f"- Table 1: worst deviation {dev:.4g} % (n = {row['n']}, mode {row['mode']}, {layers} piezo "
                     f"layers) outside the cells flagged as inconsistent in the paper ({flagged} of {len(table1)} "
                     "cells; `table1.md` gives each reason).")
    robust = [r for r in comparison if r.get("controller") == "robust"]
    if robust:
        stable = sum(_num(r.get("stable_full")) == 1 for r in robust)
        figures = [("settling time", "settling_time_s", " s"), ("peak voltage", "peak_V_V", " V"),
                   ("guaranteed stability margin", "guaranteed_margin", " x the designed box"),
                   ("Monte Carlo stable fraction over the modal box", "mc_modal_stable", ""),
                   ("under the material scatter", "mc_material_stable", "")]
        parts = [f"{name} {_range([r.get(col) for r in robust], unit)}" for name, col, unit in figures
                 if _range([r.get(col) for r in robust])]
        lines.append(f"- Robust controller (`control_comparison.csv`, n = {', '.join(str(r['n']) for r in robust)}):"
                     f" stable on the full model at {stable} of {len(robust)} n; " + "; ".join(parts) + ".")
    for r in claims:
        key = claim_key(r["claim"])[0]
        if key.startswith(_LQR_CLAIMS):
            h = verdict(r.get("holds"))
            what = "holds" if h is True else "does not hold" if h is False else "reported"
            value = f"{_num(r['value']):.4g}" if math.isfinite(_num(r.get("value"))) else r.get("value", "")
            lines.append(f"- {key}: {r['metric']} = {value} ({what}).")
    return lines + [""]


def _finding_blocks(cells: Mapping[str, dict], scored: set[str], paper_values: Mapping[str, str],
                    methods: Mapping[str, Sequence[str]]) -> list[str]:
    lines = ["## Where each finding of the paper holds", ""]
    order = ["holds", "does not hold"]
    for statement, info in cells.items():
        lines += [f"### {statement} (Sec. {info['section']})", ""]
        labels = order + sorted(k for k in info["verdicts"] if k not in order)
        lines += [f"- {label}: {_readings(info['verdicts'][label])}" for label in labels if label in info["verdicts"]]
        counted = [statement_case(k)[1] or "-" for k in info["keys"] if k in scored]
        lines.append(f"- scored in the ranking: {'at n = ' + ', '.join(counted) if counted else 'no'}")
        quoted = {paper_values[k] for k in info["keys"] if k in paper_values}
        if quoted:
            lines.append(f"- the paper's number: {', '.join(sorted(quoted))}")
        lines += list(methods.get(statement, ()))
        lines.append("")
    return lines


def _unreproduced_block(rows: Sequence[Mapping[str, Any]], paper_values: Mapping[str, str]) -> list[str]:
    cases = _reading_cases(rows)
    by_key: dict[str, list[Mapping[str, Any]]] = {}
    for r in rows:
        n = statement_case(str(r["claim"]))[1]
        if not n or n in cases.get(str(r["scenario"]), ()):
            by_key.setdefault(str(r["claim"]), []).append(r)
    lines = ["## Paper numbers no reading reproduces", ""]
    for key, paper in paper_values.items():
        cells = by_key.get(key, [])
        if not is_paper_finding(key) or any(verdict(r["holds"]) is True for r in cells):
            continue
        judged = [r for r in cells if verdict(r["holds"]) != ""]
        ours = ", ".join(f"`{r['scenario']}` {r['value']}" for r in judged) or "no reading evaluates it"
        lines.append(f"- **{key}** (Sec. {cells[0]['paper_section'] if cells else ''}): paper {paper}; ours: {ours}"
                     + (f" ({_what(judged[0])})" if judged else "") + ".")
        for other, opaper in paper_values.items():
            if other == key or opaper != paper or is_paper_finding(other):
                continue
            groups = [(label, [r for r in by_key.get(other, []) if verdict(r["holds"]) is want])
                      for label, want in (("holds in", True), ("does not hold in", False))]
            groups = [(label, found) for label, found in groups if found]
            if groups:
                lines.append(f"  - {other} ({_what(groups[0][1][0])}): " + "; ".join(
                    f"{label} " + ", ".join(f"`{r['scenario']}` ({r['value']})" for r in found)
                    for label, found in groups) + ".")
    if len(lines) == 2:
        lines.append("Every paper number is reproduced by at least one reading.")
    return lines + [""]


def _what(row: Mapping[str, Any]) -> str:
    """A claim's metric (without the reading's own part) and threshold."""
    return f"{str(row['metric']).split(' [in this scenario')[0]}; threshold {row['threshold']}"


def _overrides(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict]:
    """Reading -> its overrides (the map's JSON column, or a mapping)."""
    return {str(r["scenario"]): json.loads(r["overrides"]) if isinstance(r["overrides"], str) else dict(r["overrides"])
            for r in rows}


def method_pairs(rows: Sequence[Mapping[str, Any]], *, multiplier: str, error_bound: str) -> list[tuple[str, str, str]]:
    """The readings to compare for the multiplier search: ``(bound, reading, other)``.

    For every reading whose ``control.robust.multiplier`` differs from the
    paper case's (``multiplier``), the reading with the paper case's multiplier
    under the same truncation bound (``reduction.error_bound.kind``, else
    ``error_bound``) with the fewest overrides (then the paper case, then the
    name); ``reading`` is ``""`` where there is none.

    Examples
    --------
    >>> rows = [{"scenario": s, "overrides": json.dumps(o)} for s, o in (("paper", {}),
    ...         ("eq46", {"reduction.error_bound.kind": "paper"}),
    ...         ("s_fitted", {"control.robust.multiplier": "scalar"}),
    ...         ("s_eq46", {"control.robust.multiplier": "scalar", "reduction.error_bound.kind": "paper"}))]
    >>> method_pairs(rows, multiplier="per_block", error_bound="fitted")
    [('fitted', 'paper', 's_fitted'), ('paper', 'eq46', 's_eq46')]
    """
    over = _overrides(rows)
    mult = {s: o.get(MULTIPLIER_KEY, multiplier) for s, o in over.items()}
    bound = {s: o.get(BOUND_KEY, error_bound) for s, o in over.items()}
    pairs = []
    for s in over:
        if mult[s] == multiplier:
            continue
        same = sorted((c for c in over if mult[c] == multiplier and bound[c] == bound[s]),
                      key=lambda c: (len(over[c]), c != PAPER_SCENARIO, c))
        pairs.append((bound[s], same[0] if same else "", s))
    return pairs


def _method_notes(rows: Sequence[Mapping[str, Any]], multiplier: str, error_bound: str) -> dict[str, list[str]]:
    """Statement -> a line per compared pair (:func:`method_pairs`) and case n where the verdicts differ,
    saying which multiplier search makes the finding hold."""
    over = _overrides(rows)
    cases = _reading_cases(rows)
    cell = {(str(r["scenario"]), str(r["claim"])): _label(r, cases) for r in rows if _label(r, cases)}
    notes: dict[str, list[str]] = {}
    for bound, base, other in method_pairs(rows, multiplier=multiplier, error_bound=error_bound):
        mo = over[other].get(MULTIPLIER_KEY, multiplier)
        for (s, key), label in cell.items():
            if s != base or cell.get((other, key), label) == label:
                continue
            holding = [METHODS.get(m, m) for m, r in ((multiplier, base), (mo, other)) if cell[(r, key)] == "holds"]
            statement, n = statement_case(key)
            what = f"holds with {holding[0]} only" if holding else "holds with neither"
            notes.setdefault(statement, []).append(
                f"- the multiplier search (bound `{bound}`{f', n = {n}' if n else ''}): {what} (`{base}`: {label}; "
                f"`{other}`: {cell[(other, key)]})")
    return notes


def _method_block(rows: Sequence[Mapping[str, Any]], multiplier: str, error_bound: str) -> list[str]:
    lines = ["## The paper's method against the D-K search", ""]
    pairs = method_pairs(rows, multiplier=multiplier, error_bound=error_bound)
    if not pairs:
        return lines + [f"No reading changes `{MULTIPLIER_KEY}` from the paper case's `{multiplier}`.", ""]
    over = _overrides(rows)
    cases = _reading_cases(rows)
    cell = {(str(r["scenario"]), str(r["claim"])): _label(r, cases) for r in rows if _label(r, cases)}
    for bound, base, other in pairs:
        mo = over[other].get(MULTIPLIER_KEY, multiplier)
        name_b, name_o = METHODS.get(multiplier, multiplier), METHODS.get(mo, mo)
        if not base:
            lines += [f"- truncation bound `{bound}`: `{other}` ({name_o}) has no reading with {name_b} to compare.",
                      ""]
            continue
        keys = [k for (s, k) in cell if s == base and (other, k) in cell]
        differ = [k for k in keys if cell[(base, k)] != cell[(other, k)]]
        lines.append(f"- truncation bound `{bound}`: `{base}` ({name_b}) against `{other}` ({name_o}): "
                     f"{len(keys) - len(differ)} of {len(keys)} findings have the same verdict"
                     + ("; they differ in:" if differ else "."))
        lines += [f"  - {k}: {cell[(base, k)]} with {name_b}; {cell[(other, k)]} with {name_o}" for k in differ]
    return lines + [""]


def findings_markdown(assumptions: Sequence[Mapping[str, Any]], claims: Sequence[Mapping[str, Any]],
                      table1: Sequence[Mapping[str, Any]], comparison: Sequence[Mapping[str, Any]], *,
                      multiplier: str = "per_block", error_bound: str = "fitted") -> str:
    """``tables/findings.md``: where each finding of the paper holds, from the tables of a run.

    Parameters
    ----------
    assumptions : sequence of mapping
        Rows of ``tables/assumptions.csv`` (columns
        :data:`~piezofgm.studies.assumptions.ASSUMPTIONS_COLUMNS`, as read
        from the CSV or as :func:`~piezofgm.studies.assumptions.assumption_map`
        gives them).
    claims : sequence of mapping
        Rows of the paper case's ``tables/claims.csv`` (``paper_value``: the
        paper's number of a claim, empty for none).
    table1, comparison : sequence of mapping
        Rows of ``tables/table1.csv`` and ``tables/control_comparison.csv``
        (either may be empty).
    multiplier, error_bound : str
        The paper case's ``control.robust.multiplier`` and
        ``reduction.error_bound.kind`` (a scenario's, where its overrides do
        not set them).

    Returns
    -------
    str
        The Markdown text (module docstring).

    Raises
    ------
    ValueError
        If the map has no reading.

    Examples
    --------
    >>> rows = [{"scenario": "paper", "overrides": "{}", "claim": "robust controller stabilises the full model "
    ...          "(n = 2)", "paper_section": "6.3", "metric": "m", "value": "-0.1", "threshold": "< 0", "holds": "True"}]
    >>> text = findings_markdown(rows, [], [], [])
    >>> "- holds: `paper` (n = 2)" in text.splitlines()
    True
    """
    rows = list(assumptions)
    if not rows:
        raise ValueError("the assumption map has no reading")
    readings = list(dict.fromkeys(str(r["scenario"]) for r in rows))
    paper_values = {claim_key(r["claim"])[0]: str(r["paper_value"]) for r in claims
                    if str(r.get("paper_value", "") or "").strip()}
    cells = _cells(rows)
    scored = set(scored_findings(Table(rows, ASSUMPTIONS_COLUMNS, "")))
    head = ["# Findings of this run", "",
            f"Rendered by the `findings` stage from `assumptions.csv` (the assumption map: {len(readings)} readings, "
            f"the paper case `{PAPER_SCENARIO}` and {len(readings) - 1} scenarios), `claims.csv`, `table1.csv` and "
            f"`control_comparison.csv` of this run; {len(cells)} findings of the paper. A reading that does not "
            "compute a case n is left out of that case.", ""]
    return "\n".join(head + _best_block(rows) + _paper_case_block(claims, table1, comparison)
                     + _finding_blocks(cells, scored, paper_values, _method_notes(rows, multiplier, error_bound))
                     + _unreproduced_block(rows, paper_values)
                     + _method_block(rows, multiplier, error_bound)).rstrip() + "\n"
