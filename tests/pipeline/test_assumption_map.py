"""The assumption map's stable/unstable verdicts against a direct eigenvalue check (issue 11, item 7).

For every scenario of the tiny configuration (the paper case included) and
every case n it computes, the closed loop of the full modal model and each
H-infinity controller is assembled here from the artifacts' matrices with
numpy (not with the library's loop-closing code) and its eigenvalues decide
stability; the map's verdicts of "robust controller stabilises the full
model" and "nominal controller destabilises the full model" must agree. The
stability boundary of each scope is checked the same way: the loop is stable
just above the critical ratio and unstable at the bracket's lower end.
"""

from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest
import xarray as xr

from conftest import read_config

from piezofgm.studies.synthesis_records import is_feasible

pytestmark = pytest.mark.pipeline

STABILISES = "robust controller stabilises the full model (n = {n})"
DESTABILISES = "nominal controller destabilises the full model (n = {n})"


def _modal_matrices(modal: xr.Dataset, zeta=None):
    """Full modal model: A, the actuator column B_V and the sensor row C_s (paper Eqs. 23-24), by hand."""
    w = modal["omega"].values.astype(float)
    z = modal["damping_ratio"].values.astype(float) if zeta is None else np.asarray(zeta, float)
    m = w.size
    A = np.zeros((2 * m, 2 * m))
    BV = np.zeros((2 * m, 1))
    Cs = np.zeros((1, 2 * m))
    for i in range(m):
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i] = -w[i] ** 2
        A[2 * i + 1, 2 * i + 1] = -2.0 * z[i] * w[i]
        BV[2 * i + 1, 0] = modal["b_actuator"].values[i]
        Cs[0, 2 * i] = modal["c_sensor"].values[i]
    return A, BV, Cs


def _controller(ds: xr.Dataset, name: str):
    """The stored controller's matrices (signals by the coordinates: input v_s, output V)."""
    return tuple(np.atleast_2d(ds[f"{name}_{k}"].values.astype(float)) for k in "ABCD")


def _abscissa(modal: xr.Dataset, ctrl, zeta=None) -> float:
    """Largest real part of the eigenvalues of the loop V = K v_s (positive feedback), assembled by hand."""
    A, BV, Cs = _modal_matrices(modal, zeta)
    Ak, Bk, Ck, Dk = ctrl
    nk = Ak.shape[0] if Ak.size else 0
    top = np.hstack([A + BV @ Dk @ Cs, BV @ Ck]) if nk else A + BV @ Dk @ Cs
    if nk:
        Acl = np.vstack([top, np.hstack([Bk @ Cs, Ak])])
    else:
        Acl = top
    return float(np.max(np.linalg.eigvals(Acl).real))


def _scopes(wd):
    cfg = read_config(wd)
    with open(wd / "results" / "tables" / "assumptions.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    return cfg, rows, {s: wd / ("results" if s == "paper" else f"results/scenarios/{s}") for s in scenarios}


@pytest.fixture(scope="module")
def map_run(tiny_run):
    assert (tiny_run / "results" / "tables" / "assumptions.csv").is_file()
    return tiny_run


def test_every_scenario_of_the_tiny_config_is_in_the_map(map_run):
    cfg, rows, scopes = _scopes(map_run)
    expected = {"paper", *cfg.get("scenarios", {})}
    assert expected <= set(scopes) and len(scopes) >= 3
    for s in scopes:
        ov = {r["overrides"] for r in rows if r["scenario"] == s}
        assert len(ov) == 1 and isinstance(json.loads(ov.pop()), dict)


def test_stability_verdicts_agree_with_a_direct_eigenvalue_check(map_run):
    _, rows, scopes = _scopes(map_run)
    cell = {(r["scenario"], r["claim"]): r for r in rows}
    checked = 0
    for s, scope in scopes.items():
        for path in sorted((scope / "synthesis").glob("robust_n*.nc")):
            n = path.stem.removeprefix("robust_n")
            modal = xr.load_dataset(scope / "modal" / f"modal_n{n}.nc")
            for kind, claim, unstable in (("robust", STABILISES, False), ("nominal", DESTABILISES, True)):
                design = xr.load_dataset(scope / "synthesis" / f"{kind}_n{n}.nc")
                row = cell[(s, claim.format(n=n))]
                if not is_feasible(design):     # no controller: nothing to check, nothing claimed
                    assert row["holds"] == "" and row["metric"].startswith("not evaluated: "), (s, n, kind)
                    continue
                absc = _abscissa(modal, _controller(design, "K"))
                assert abs(absc) > 1e-9, f"{s}, n = {n}: a {kind} loop on the stability boundary"
                assert row["holds"] == str((absc >= 0) == unstable), (s, n, kind, absc)
                checked += 1
    assert checked >= 4


def test_stability_boundary_agrees_with_a_direct_eigenvalue_check(map_run):
    cfg, _, scopes = _scopes(map_run)
    checked = 0
    for s, scope in scopes.items():
        if not all(is_feasible(p) for p in (scope / "synthesis").glob("*_n*.nc")):
            assert not (scope / "stability").exists(), s
            continue
        (path,) = (scope / "stability").glob("stability_n*.nc")
        checked += 1
        n = path.stem.removeprefix("stability_n")
        st = xr.load_dataset(path)
        modal = xr.load_dataset(scope / "modal" / f"modal_n{n}.nc")
        kept = int(st["kept_modes"])
        zeta = modal["damping_ratio"].values.astype(float)
        designs = {"nominal": xr.load_dataset(scope / "synthesis" / f"nominal_n{n}.nc"),
                   "robust": xr.load_dataset(scope / "synthesis" / f"robust_n{n}.nc")}
        lqr = xr.load_dataset(scope / "lqr" / f"lqr_n{n}.nc")
        for c in st["controller"].values:
            c = str(c)
            ctrl = _controller(designs[c], "K") if c in designs else _controller(lqr, f"Klqg_{c[4:]}")
            assert int(st["stable_at_design"].sel(controller=c)) == int(_abscissa(modal, ctrl) < 0), (s, c)

            def stable(ratio):
                z = zeta.copy()
                z[kept:] = ratio
                return _abscissa(modal, ctrl, z) < 0

            crit = float(st["critical_damping_ratio"].sel(controller=c))
            low, high = float(st["ratio_low"]), float(st["ratio_high"])
            assert int(st["stable_at_low"].sel(controller=c)) == int(stable(low)), (s, c)
            assert int(st["stable_at_high"].sel(controller=c)) == int(stable(high)), (s, c)
            if np.isfinite(crit) and crit > 0:
                assert stable(crit) and stable(min(1.01 * crit, high)), (s, c, crit)
                assert not stable(float(st["bracket_low"].sel(controller=c))), (s, c, crit)
    assert checked >= 2


def test_best_scenario_and_its_figures(map_run):
    with open(map_run / "results" / "tables" / "assumptions_ranking.csv", newline="") as fh:
        ranking = list(csv.DictReader(fh))
    best = [r["scenario"] for r in ranking if r["best"] == "True"]
    assert len(best) == 1 and best[0] == ranking[0]["scenario"]
    scores = [int(r["findings_holding"]) for r in ranking]
    assert scores == sorted(scores, reverse=True)
    for fig in ("fig05", "fig06", "fig09"):
        assert (map_run / "results" / "figures" / f"{fig}_best.png").is_file()
        assert best[0] in (map_run / "results" / "captions" / f"{fig}_best.rst").read_text()
    for fig in ("assumptions", "stability_boundary"):
        assert (map_run / "results" / "figures" / f"{fig}.png").is_file()
    # the findings name the best reading and every scenario of the map
    findings = (map_run / "results" / "tables" / "findings.md").read_text()
    assert f"`{best[0]}`: {ranking[0]['findings_holding']} of {ranking[0]['findings_scored']} scored" in findings
    assert {f"`{r['scenario']}`" for r in ranking} <= set(re.findall(r"`[^`]+`", findings))
