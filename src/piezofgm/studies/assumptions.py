"""Stage ``assumptions``: the claims of the paper evaluated in every scenario (the assumption map).

The paper leaves the damping, the disturbance, the impulse and the design
weights unsaid; each scenario of the study is one reading of them
(:mod:`piezofgm.studies.scenarios`). This stage lines up the claims table
(``tables/claims.csv``) of the paper case (scenario ``paper``, overrides
``{}``) and of every scenario, claim by claim:

- Claims are aligned by their *normalised* name (:func:`claim_key`). Some
  claim names quote a value that changes with the scenario: the truncation
  bound's kind (``e(s) of the uncertain model (fitted)``), the LQR design
  the paper's "smaller R" is matched to (``; ours: lqr_R_settling (R = ...)``),
  the designs over the field limit (``; exceeded by ...``) and the target of
  the LQR voltage trend (``(LQR at one settling time, 10 s)``). These parts
  are cut from the name and quoted in the metric of the row instead
  (``[in this scenario: ...]``). The ``(n = ...)`` of a claim is its case
  and stays in the name.
- A claim of the union that a scenario has not produced (a case ``n`` the
  scenario does not compute, say) has an empty ``holds`` and its metric
  starts with ``not evaluated:`` and the reason; so does a claim the
  scenario produced without a verdict (a trend over ``n`` with one ``n``).
  Reported values (threshold ``(reported...)``) carry no verdict anywhere.

A scenario whose synthesis found no controller states it in its claims
table (a claim ``robust controller certified ...`` or ``nominal controller
certified ...``): it does not hold where the synthesis record proves that no
controller exists (``not evaluated: <kind> synthesis infeasible ...`` on every
claim the scenario does not state), and it is not evaluated where the record
is undecided (a solver failure, a failed verification, a search without
proof: ``not evaluated: <kind> synthesis without a controller ...``).

The best scenario (:func:`best_scenario`): among the claims that state a
finding of the paper (:data:`PAPER_FINDINGS`) and have a verdict in *every*
scenario with certified controllers (so that each is scored on the same
claims), the scenario in which the most of them hold. Ties go to the
scenario with the fewest overrides (the paper case first), then to the first
name in alphabetical order. Scenarios without a certified controller are
ranked after all others (their score counts the same claims, most of which
they cannot evaluate), so that one is never the best unless every scenario
lacks a controller.
"""

from __future__ import annotations

import json
import re
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from piezofgm.studies.synthesis_records import OUTCOME_TEXT
from piezofgm.studies.tables import Table

if TYPE_CHECKING:  # the figures import matplotlib when they are drawn, not at the import of the tables' code
    from matplotlib.figure import Figure

__all__ = ["ASSUMPTIONS_COLUMNS", "RANKING_COLUMNS", "PAPER_FINDINGS", "PAPER_SCENARIO", "claim_key",
           "is_paper_finding", "verdict", "infeasible_reason", "assumption_map", "scored_findings", "best_scenario", "assumptions", "short_label", "map_status",
           "assumption_figure", "assumption_caption_values", "best_row", "best_values",
           "best_figure"]

ASSUMPTIONS_COLUMNS = ("scenario", "overrides", "claim", "paper_section", "metric", "value", "threshold", "holds")
RANKING_COLUMNS = ("rank", "scenario", "overrides", "certified", "findings_holding", "findings_scored", "best",
                   "criterion")
#: Name of the paper case among the scenarios.
PAPER_SCENARIO = "paper"

#: Beginnings of the normalised claim names that state a finding of the paper
#: (Secs. 6.2-6.4 and the conclusions): spillover of the nominal design, the
#: robust design's stability, suppression and lack of amplification, the
#: voltage trend in n, the quoted settling times and voltage, the comparison
#: with LQR, and the paper's own truncation bound e(s). Not findings of the
#: paper: our checks (the uncertain model's e(s), the field limits, the
#: material scatter, the LQR's open-loop limit) and reported values.
PAPER_FINDINGS = (
    "nominal controller suppresses mode",
    "nominal controller excites higher modes of the full model",
    "robust controller stabilises the full model",
    "robust controller amplifies no FE mode",
    "robust controller suppresses mode",
    "robust controller suppresses the full-model response",
    "robust controller stable over the designed modal box",
    "smaller n needs a larger initial control voltage",
    "settling time of the robust controller",
    "settling time of LQR with the smaller R",
    "settling time of LQR with the larger R",
    "peak voltage of LQR with the smaller R",
    "same performance with less voltage than",
    "better performance than",
    "the paper's e(s) bounds our truncation error",
)

# (pattern, replacement): the scenario-dependent parts of claim names (module docstring).
_NORMALISE = (
    (re.compile(r"^e\(s\) of the uncertain model \((?P<v>[^)]*)\)"), "e(s) of the uncertain model"),
    (re.compile(r"\(LQR at one settling time, (?P<v>[^)]*)\)"), "(LQR at one settling time)"),
    (re.compile(r"; (?P<v>ours: .*)$"), ""),
    (re.compile(r"; (?P<v>exceeded by .*)$"), ""),
)
_CASE = re.compile(r"\(n = (?P<n>[^)]*)\)")
#: The case of a synthesis record's claim, "<kind> controller certified (LMI search), n = <n>"
#: (:func:`piezofgm.studies.scenarios.infeasible_tables`).
_RECORD_CASE = re.compile(r", n = (?P<n>\S+)$")
#: The designs whose claim "<kind> controller certified ..." says that the synthesis found a controller.
CERTIFIED = ("robust", "nominal")
_WHY_MAX = 120


def claim_key(claim: str) -> tuple[str, str]:
    """The normalised name of a claim and the scenario-dependent text cut from it.

    Parameters
    ----------
    claim : str
        A claim as named in a ``claims.csv``.

    Returns
    -------
    key, cut : str
        The name shared by every scenario, and the parts removed from
        ``claim`` (``"; "``-joined; ``""`` if none).

    Examples
    --------
    >>> claim_key("settling time of LQR with the smaller R (n = 2); ours: lqr_R_settling (R = 1e-10)")
    ('settling time of LQR with the smaller R (n = 2)', 'ours: lqr_R_settling (R = 1e-10)')
    >>> claim_key("e(s) of the uncertain model (paper) bounds the truncation error V -> y (n = 2)")
    ('e(s) of the uncertain model bounds the truncation error V -> y (n = 2)', 'paper')
    """
    key, cut = str(claim), []
    for pattern, repl in _NORMALISE:
        m = pattern.search(key)
        if m:
            cut.append(m.group("v"))
            key = pattern.sub(repl, key, count=1)
    return key, "; ".join(cut)


def is_paper_finding(key: str) -> bool:
    """Whether a normalised claim name states a finding of the paper (:data:`PAPER_FINDINGS`).

    Examples
    --------
    >>> is_paper_finding("robust controller stabilises the full model (n = 2)")
    True
    >>> is_paper_finding("every design keeps the actuator field within piezo.max_field (n = 2)")
    False
    """
    return str(key).startswith(PAPER_FINDINGS)


def verdict(holds: Any) -> bool | str:
    """``True``/``False`` from a CSV cell or a bool; ``""`` for no verdict.

    Examples
    --------
    >>> verdict("True"), verdict(False), verdict("")
    (True, False, '')
    """
    if isinstance(holds, bool):
        return holds
    text = "" if holds is None else str(holds).strip()
    if text in ("True", "False"):
        return text == "True"
    if text:
        raise ValueError(f"holds must be True, False or empty, got {holds!r}")
    return ""


def _reported(row: Mapping[str, Any]) -> bool:
    return str(row.get("threshold", "")).startswith("(reported")


def _no_verdict_reason(key: str, row: Mapping[str, Any]) -> str:
    if "smaller n" in key:
        return "a trend over n, and this scenario has fewer than two n values"
    if "untestable" in str(row.get("metric", "")):
        return "a weight of the LQR comparison was not matched"
    return "this scenario's claims table gives no verdict"


def _missing_reason(key: str, cases: set[str], infeasible: str) -> str:
    if infeasible:
        return infeasible
    m = _CASE.search(key)
    if m and m.group("n") not in cases:
        return f"this scenario has no case n = {m.group('n')}"
    return "this scenario's claims table has no such claim"


def infeasible_reason(rows: Sequence[Mapping[str, Any]]) -> str:
    """Why a scenario has no controller: its claim "<kind> controller certified ..." that
    does not hold (proven: no controller exists) or is not evaluated (undecided).

    Returns ``""`` if every design of the scenario was certified (or it states no such claim).

    Examples
    --------
    >>> infeasible_reason([{"claim": "robust controller certified (LMI search) (n = 2)", "holds": "False",
    ...                     "metric": "no controller exists (proof): Parrott's bound 1.38"}])
    "robust synthesis infeasible (n = 2): no controller exists (proof): Parrott's bound 1.38"
    >>> infeasible_reason([{"claim": "robust controller certified (LMI search), n = 3", "holds": "",
    ...                     "metric": "not evaluated: solver failure (no proof either way): ..."}])
    'robust synthesis without a controller (n = 3): solver failure (no proof either way): ...'
    """
    for r in rows:
        claim = str(r.get("claim", ""))
        kind = next((k for k in CERTIFIED if claim.startswith(f"{k} controller certified")), None)
        holds = verdict(r.get("holds"))
        if kind is None or holds is True:
            continue
        why = str(r.get("metric", "")).strip()
        if holds == "":
            if not why.startswith("not evaluated"):
                continue
            why = why[len("not evaluated"):].lstrip(": ")
        m = _CASE.search(claim) or _RECORD_CASE.search(claim)
        case = f" (n = {m.group('n')})" if m else ""
        why = why if len(why) <= _WHY_MAX else why[: _WHY_MAX - 3] + "..."
        what = "infeasible" if holds is False else "without a controller"
        return f"{kind} synthesis {what}{case}" + (f": {why}" if why else "")
    return ""


def _index_claims(scenario: str, rows: Sequence[Mapping[str, Any]]) -> dict[str, dict]:
    out: dict[str, dict] = {}
    for r in rows:
        key, cut = claim_key(r["claim"])
        if key in out:
            raise ValueError(f"scenario {scenario}: two claims normalise to {key!r}")
        out[key] = {**r, "cut": cut}
    return out


def _row(scenario: str, overrides: str, key: str, r: Mapping | None, proto: Mapping, cases: set[str],
         infeasible: str) -> dict:
    base = {"scenario": scenario, "overrides": overrides, "claim": key,
            "paper_section": (r or proto).get("paper_section", "")}
    if r is None:
        return {**base, "metric": f"not evaluated: {_missing_reason(key, cases, infeasible)}", "value": "",
                "threshold": proto.get("threshold", ""), "holds": ""}
    metric = str(r.get("metric", ""))
    if r["cut"]:
        metric = f"{metric} [in this scenario: {r['cut']}]"
    holds = verdict(r.get("holds"))
    if holds == "" and not _reported(r) and not metric.startswith("not evaluated: "):  # else it says why
        metric = f"not evaluated: {_no_verdict_reason(key, r)}; {metric}"
    return {**base, "metric": metric, "value": r.get("value", ""), "threshold": r.get("threshold", ""),
            "holds": holds}


def assumption_map(claims: Mapping[str, Sequence[Mapping[str, Any]]],
                   overrides: Mapping[str, Mapping[str, Any]]) -> Table:
    """Every claim of every scenario's claims table, aligned by claim (the assumption map).

    Parameters
    ----------
    claims : mapping of str to sequence of mapping
        Scenario name -> the rows of its ``tables/claims.csv`` (columns
        ``claim, paper_section, metric, value, threshold, holds``; ``holds``
        ``True``/``False``/empty, as read from the CSV or as bools). The paper
        case is the scenario :data:`PAPER_SCENARIO`.
    overrides : mapping of str to mapping
        Scenario name -> its dotted overrides (``{}`` for the paper case), as
        :func:`piezofgm.studies.scenarios.expand_scenarios` gives them.

    Returns
    -------
    Table
        Columns :data:`ASSUMPTIONS_COLUMNS`: per scenario (the paper case
        first, then in the order of ``claims``) one row per claim of the
        union (in the order first seen), ``overrides`` as a JSON object,
        ``holds`` a bool or ``""`` (not evaluated: the metric says why, or a
        reported value).

    Raises
    ------
    ValueError
        If a scenario has no overrides entry, or two of its claims share a
        normalised name.

    Examples
    --------
    >>> paper = [{"claim": "A (n = 2)", "paper_section": "6", "metric": "m", "value": 1.0, "threshold": "< 2",
    ...           "holds": "True"}, {"claim": "A (n = 5)", "paper_section": "6", "metric": "m", "value": 3.0,
    ...           "threshold": "< 2", "holds": "False"}]
    >>> t = assumption_map({"paper": paper, "s": paper[:1]}, {"paper": {}, "s": {"damping.ratio": 0.01}})
    >>> [(r["scenario"], r["claim"], r["holds"]) for r in t.rows]
    [('paper', 'A (n = 2)', True), ('paper', 'A (n = 5)', False), ('s', 'A (n = 2)', True), ('s', 'A (n = 5)', '')]
    >>> t.rows[-1]["metric"], t.rows[-1]["overrides"]
    ('not evaluated: this scenario has no case n = 5', '{"damping.ratio": 0.01}')
    """
    missing = [s for s in claims if s not in overrides]
    if missing:
        raise ValueError(f"scenarios without overrides: {missing}")
    order = sorted(claims, key=lambda s: s != PAPER_SCENARIO)
    indexed = {s: _index_claims(s, claims[s]) for s in order}
    keys: dict[str, Mapping] = {}
    for s in order:
        for k, r in indexed[s].items():
            keys.setdefault(k, r)
    rows = []
    for s in order:
        ov = json.dumps(dict(overrides[s]), sort_keys=True)
        cases = {m.group("n") for k in indexed[s] for m in [_CASE.search(k)] if m}
        why = infeasible_reason(claims[s])
        rows += [_row(s, ov, k, indexed[s].get(k), proto, cases, why) for k, proto in keys.items()]
    return Table(rows, ASSUMPTIONS_COLUMNS, "The paper's claims evaluated in every scenario (assumption map)")


def _undecided(metric: Any) -> bool:
    """Whether a metric is that of a design whose synthesis ended undecided (no controller, no proof)."""
    text = str(metric)
    return text.startswith("not evaluated: ") and any(t in text for t in OUTCOME_TEXT.values())


def _scoring(table: Table) -> tuple[dict[str, dict[str, Any]], dict[str, str], dict[str, bool], list[str]]:
    """The verdicts by scenario and claim, the overrides, which scenarios are certified, and the scored claims."""
    by_s: dict[str, dict[str, Any]] = {}
    ovs: dict[str, str] = {}
    without: set[str] = set()  # scenarios with a design that has no controller (proven or undecided)
    cert = tuple(f"{k} controller certified" for k in CERTIFIED)
    for r in table.rows:
        h = by_s.setdefault(r["scenario"], {})[r["claim"]] = verdict(r["holds"])
        ovs[r["scenario"]] = r["overrides"]
        if str(r["claim"]).startswith(cert) and (h is False or (h == "" and _undecided(r.get("metric", "")))):
            without.add(r["scenario"])
    if not by_s:
        raise ValueError("the assumption map has no scenario")
    certified = {s: s not in without for s in by_s}
    pool = [v for s, v in by_s.items() if certified[s]] or list(by_s.values())
    claims = set.intersection(*(set(v) for v in pool))
    scored = sorted(c for c in claims if is_paper_finding(c) and all(v[c] != "" for v in pool))
    return by_s, ovs, certified, scored


def scored_findings(table: Table) -> list[str]:
    """The claims :func:`best_scenario` scores: the paper findings with a verdict in every scenario with
    certified controllers (in every scenario if none is certified), sorted.

    Examples
    --------
    >>> rows = [{"scenario": s, "overrides": "{}", "claim": c, "holds": h} for s, c, h in
    ...         (("paper", "robust controller stabilises the full model (n = 2)", True),
    ...          ("paper", "robust controller stabilises the full model (n = 5)", False),
    ...          ("s", "robust controller stabilises the full model (n = 2)", False),
    ...          ("s", "robust controller stabilises the full model (n = 5)", ""))]
    >>> scored_findings(Table(rows, (), ""))
    ['robust controller stabilises the full model (n = 2)']
    """
    return _scoring(table)[3]


def best_scenario(table: Table) -> Table:
    """The scenarios ranked by the paper findings that hold in them; the first is the best.

    Parameters
    ----------
    table : Table
        :func:`assumption_map` (its rows; ``holds`` bools or ``""``).

    Returns
    -------
    Table
        Columns :data:`RANKING_COLUMNS`, one row per scenario, best first:
        ``certified`` (no design claim "... controller certified" fails or
        is undecided: a synthesis without a controller and without proof),
        ``findings_holding`` of the ``findings_scored`` paper findings
        (:data:`PAPER_FINDINGS`) that have a verdict in every certified
        scenario; uncertified scenarios last, ties to the fewest overrides,
        then the name; ``best`` is True on the first row; ``criterion``
        states the rule.

    Raises
    ------
    ValueError
        If the map has no scenario.

    Examples
    --------
    >>> rows = [{"scenario": s, "overrides": o, "claim": "robust controller stabilises the full model (n = 2)",
    ...          "holds": h} for s, o, h in (("paper", "{}", False), ("b", '{"x": 1}', True), ("a", '{"x": 2}', True))]
    >>> [(r["scenario"], r["findings_holding"]) for r in best_scenario(Table(rows, (), "")).rows]
    [('a', 1), ('b', 1), ('paper', 0)]
    """
    by_s, ovs, certified, scored = _scoring(table)
    score = {s: sum(v.get(c) is True for c in scored) for s, v in by_s.items()}
    order = sorted(by_s, key=lambda s: (not certified[s], -score[s], len(json.loads(ovs[s])),
                                        s != PAPER_SCENARIO, s))
    criterion = (f"most of the {len(scored)} paper findings with a verdict in every scenario with certified "
                 "controllers hold; ties: fewest overrides, the paper case, then the name; scenarios without a "
                 "certified controller last")
    rows = [{"rank": i + 1, "scenario": s, "overrides": ovs[s], "certified": certified[s],
             "findings_holding": score[s], "findings_scored": len(scored), "best": i == 0, "criterion": criterion}
            for i, s in enumerate(order)]
    return Table(rows, RANKING_COLUMNS, f"Scenarios ranked by the paper findings that hold; best: {order[0]} "
                 f"({score[order[0]]} of {len(scored)})")


def assumptions(claims: Mapping[str, Sequence[Mapping[str, Any]]],
                overrides: Mapping[str, Mapping[str, Any]]) -> tuple[Table, Table]:
    """The assumption map and the ranking of its scenarios.

    Parameters
    ----------
    claims, overrides : mapping
        As :func:`assumption_map`.

    Returns
    -------
    map, ranking : Table
        :func:`assumption_map` (its title names the best scenario) and
        :func:`best_scenario`.

    Examples
    --------
    >>> rows = [{"claim": "robust controller stabilises the full model (n = 2)", "holds": "True"}]
    >>> m, rank = assumptions({"paper": rows}, {"paper": {}})
    >>> rank.rows[0]["scenario"], m.title.endswith("best scenario: paper (1 of 1 paper findings hold)")
    ('paper', True)
    """
    table = assumption_map(claims, overrides)
    ranking = best_scenario(table)
    top = ranking.rows[0]
    title = (f"{table.title}; best scenario: {top['scenario']} ({top['findings_holding']} of "
             f"{top['findings_scored']} paper findings hold)")
    return Table(table.rows, table.columns, title), ranking


# Shorter wording of the map's row labels (the table keeps the full names).
_SHORT = (("controller", "ctrl"), ("the full model", "full model"), ("the truncation error", "trunc. error"),
          ("initial control voltage", "initial voltage"), ("at every frequency", "everywhere"),
          ("e(s) of the uncertain model", "uncertain-model e(s)"), ("of the full model", "(full)"))
_LABEL_MAX = 72


def short_label(claim: str, section: str) -> str:
    """A row label of the map: the claim, shortened, with its paper section.

    Examples
    --------
    >>> short_label("robust controller stabilises the full model (n = 2)", "6.3, Figs. 8-9")
    'robust ctrl stabilises full model (n = 2) [6.3, Figs. 8-9]'
    """
    text = str(claim)
    for long, short in _SHORT:
        text = text.replace(long, short)
    if len(text) > _LABEL_MAX:
        text = text[: _LABEL_MAX - 3] + "..."
    return f"{text} [{section}]" if section else text


def map_status(table: Table) -> tuple[np.ndarray, list[str], list[str], list[str]]:
    """The map as a matrix of verdicts: claims with a verdict somewhere against the scenarios.

    Rows are the claims with a verdict in at least one scenario; if the map
    has scenarios besides the paper case, only the claims with a verdict in
    at least one of them (the paper case's other cases stay in the table).

    Returns
    -------
    status : ndarray, shape (n_claims, n_scenarios)
        1 holds, 0 does not hold, NaN not evaluated.
    claims : list of str
        The normalised claim names of the rows.
    labels : list of str
        Their :func:`short_label`.
    scenarios : list of str
        The columns, in the table's order.

    Examples
    --------
    >>> rows = [{"scenario": s, "claim": c, "paper_section": "6", "holds": h}
    ...         for s, c, h in (("paper", "a", True), ("paper", "b", False), ("s", "a", ""), ("s", "b", True))]
    >>> status, claims, labels, scen = map_status(Table(rows, (), ""))
    >>> status.tolist(), claims, scen
    ([[0.0, 1.0]], ['b'], ['paper', 's'])
    """
    scenarios = list(dict.fromkeys(r["scenario"] for r in table.rows))
    claims = list(dict.fromkeys(r["claim"] for r in table.rows))
    cell = {(r["scenario"], r["claim"]): verdict(r["holds"]) for r in table.rows}
    section = {r["claim"]: r.get("paper_section", "") for r in table.rows}
    others = [s for s in scenarios if s != PAPER_SCENARIO] or scenarios
    claims = [c for c in claims if any(cell.get((s, c), "") != "" for s in others)]
    status = np.array([[np.nan if cell.get((s, c), "") == "" else float(cell[(s, c)]) for s in scenarios]
                       for c in claims], dtype=float).reshape(len(claims), len(scenarios))
    return status, claims, [short_label(c, section[c]) for c in claims], scenarios


def assumption_figure(table: Table, ranking: Table, *, style: str = "default") -> Figure:
    """The map of claims against scenarios (:func:`map_status`), the best scenario in bold.

    Parameters
    ----------
    table, ranking : Table
        :func:`assumptions` (rows read back from their CSVs will do).
    style : str
        Matplotlib style.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> rows = [{"claim": "robust controller stabilises the full model (n = 2)", "holds": "True"}]
    >>> m, rank = assumptions({"paper": rows}, {"paper": {}})
    >>> len(assumption_figure(m, rank).axes[0].get_yticklabels())
    1
    """
    from piezofgm.plotting import apply_style
    from piezofgm.plotting.assumptions import plot_assumption_map

    apply_style(style)
    status, _, labels, scenarios = map_status(table)
    best = best_row(ranking.rows)
    title = (f"The paper's claims in every scenario (rows: claims with a verdict in a scenario); best scenario "
             f"(bold): {best['scenario']}, {best['findings_holding']} of {best['findings_scored']} paper findings")
    return plot_assumption_map(status, labels, scenarios, title=title, highlight=str(best["scenario"]))


def best_row(ranking: Sequence[Mapping[str, Any]]) -> Mapping[str, Any]:
    """The row of the best scenario in :func:`best_scenario`'s rows (bools or CSV text).

    Examples
    --------
    >>> best_row([{"scenario": "a", "best": "False"}, {"scenario": "b", "best": "True"}])["scenario"]
    'b'
    """
    best = [r for r in ranking if str(r["best"]) == "True"]
    if len(best) != 1:
        raise ValueError(f"the ranking must mark one best scenario, marks {len(best)}")
    return best[0]


def assumption_caption_values(table: Table, ranking: Table) -> dict[str, Any]:
    """The values the captions of the map (table and figure) quote, from the map itself.

    Examples
    --------
    >>> rows = [{"claim": "robust controller stabilises the full model (n = 2)", "holds": "True"}]
    >>> v = assumption_caption_values(*assumptions({"paper": rows}, {"paper": {}}))
    >>> v["best"], v["scenarios"], v["holding"]
    ('paper', 1, '1 of 1')
    """
    status, claims, _, scenarios = map_status(table)
    best = best_row(ranking.rows)
    evaluated = {r["scenario"]: sum(verdict(x["holds"]) != "" for x in table.rows if x["scenario"] == r["scenario"])
                 for r in ranking.rows}
    return {"scenarios": len(scenarios), "scenario_names": ", ".join(scenarios),
            "claims": len(dict.fromkeys(r["claim"] for r in table.rows)), "map_rows": len(claims),
            "best": best["scenario"], "best_overrides": best["overrides"],
            "holding": f"{best['findings_holding']} of {best['findings_scored']}", "criterion": best["criterion"],
            "scores": "; ".join(f"{r['scenario']}: {r['findings_holding']}" for r in ranking.rows),
            "evaluated": "; ".join(f"{s}: {k}" for s, k in evaluated.items()),
            "cells_holding": int(np.nansum(status)), "cells_failing": int(np.sum(status == 0))}


def best_values(ranking: Sequence[Mapping[str, Any]]) -> dict[str, str]:
    """The best scenario's name, overrides, score and the criterion, for a caption.

    Examples
    --------
    >>> best_values([{"scenario": "s", "overrides": "{}", "findings_holding": 3, "findings_scored": 4,
    ...               "best": True, "criterion": "c"}])["best_holding"]
    '3 of 4'
    """
    top = best_row(ranking)
    return {"best_scenario": str(top["scenario"]), "best_overrides": str(top["overrides"]),
            "best_holding": f"{top['findings_holding']} of {top['findings_scored']}",
            "best_criterion": str(top["criterion"])}


def best_figure(figure: str, dataset, ranking: Sequence[Mapping[str, Any]], *,
                style: str = "default") -> tuple[Figure, dict[str, Any]]:
    """Fig. 5, 6 or 9 drawn for the best scenario (:func:`piezofgm.studies.figures_control.control_figure`).

    Parameters
    ----------
    figure : {"fig05", "fig06", "fig09"}
        The figure.
    dataset : xarray.Dataset
        The best scenario's thickness (Fig. 5) or closedloop artifact (Figs. 6, 9).
    ranking : sequence of mapping
        :func:`best_scenario`'s rows (or read back from its CSV).
    style : str
        Matplotlib style.

    Returns
    -------
    fig : matplotlib.figure.Figure
        The figure, its title naming the scenario and its score.
    best : dict
        ``best_scenario``, ``best_overrides``, ``best_holding`` (``"k of N"``)
        and ``best_criterion``, for the caption.
    """
    if figure not in ("fig05", "fig06", "fig09"):
        raise ValueError(f"figure must be fig05, fig06 or fig09, got {figure!r}")
    best = best_values(ranking)
    from piezofgm.studies.figures_control import control_figure

    fig = control_figure(figure, [dataset], n=float(dataset["n"]), style=style)
    head = fig.get_suptitle()
    fig.suptitle(f"{head}\nscenario {best['best_scenario']} (best: {best['best_holding']} paper findings hold)",
                 fontsize=9)
    return fig, best
