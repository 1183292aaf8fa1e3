"""Benchmark of the guaranteed stability margins (stage ``margins``) of every n.

Runs :func:`piezofgm.studies.margins.stability_margins` in-process on the
artifacts of a finished run (``modal``, ``reduction``, ``synthesis``, ``lqr``)
for each n, with the params stored in that run's margins artifacts, and
reports the CPU and wall time per n and the guaranteed margins next to the
ones of the run (``rel``: new / run - 1), the ratio of the destabilising
scale to the margin and the D-G LMIs by solver status. Process start-up and
imports are not in the per-n times; they are measured apart: the wall time of a fresh
interpreter importing what the stage's script imports (best of three), and
whether that pulls in cvxpy (the margins' LMIs are Clarabel cone programs
built directly) or python-control.

BLAS runs single-threaded, as in a pipeline job (the Snakefile sets it): its
threads would only spin on the stage's small matrices, which counts as CPU time.

Usage::

    python benchmarks/bench_margins.py RESULTS_DIR [--n 2,3,5,50,300]

Writes benchmarks/out/margins.md and .json.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from piezofgm.beam.modal import ModalResult  # noqa: E402
from piezofgm.io.names import CONTROLLER_KINDS, Synthesis  # noqa: E402
from piezofgm.models.statespace import statespace_from_dataset  # noqa: E402
from piezofgm.studies.margins import stability_margins  # noqa: E402
from piezofgm.synthesis.lqr import controllers_from_dataset  # noqa: E402

OUT = Path(__file__).resolve().parent / "out"

#: What workflow/scripts/margins.py imports (besides pipeline_io).
_JOB_IMPORTS = """
import sys, time
t = time.perf_counter()
import xarray
from piezofgm.beam.modal import ModalResult
from piezofgm.io import artifacts
from piezofgm.io.names import CONTROLLER_KINDS, Synthesis
from piezofgm.models.statespace import statespace_from_dataset
from piezofgm.studies.margins import stability_margins
from piezofgm.synthesis.lqr import controllers_from_dataset
print(time.perf_counter() - t, 'cvxpy' in sys.modules, 'control' in sys.modules)
"""


def _startup(repeats: int = 3) -> dict:
    """Import time of the margins job in a fresh interpreter (best of ``repeats``)."""
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", _JOB_IMPORTS], check=True, capture_output=True, text=True)
        total = time.perf_counter() - t0
        imports, cvxpy, control = out.stdout.split()
        runs.append((total, float(imports), cvxpy == "True", control == "True"))
    best = min(runs)
    return {"process_s": best[0], "imports_s": best[1], "imports_cvxpy": best[2], "imports_control": best[3]}


def _inputs(results: Path, n: str):
    ref = xr.load_dataset(results / "margins" / f"margins_n{n}.nc")
    modal = ModalResult.from_dataset(xr.load_dataset(results / "modal" / f"modal_n{n}.nc"))
    ctrl = {k: statespace_from_dataset(xr.load_dataset(results / "synthesis" / f"{k}_n{n}.nc"), Synthesis.CONTROLLER)
            for k in CONTROLLER_KINDS}
    ctrl.update(controllers_from_dataset(xr.load_dataset(results / "lqr" / f"lqr_n{n}.nc")))
    red = xr.load_dataset(results / "reduction" / f"reduction_n{n}.nc")
    params = {k: v for k, v in json.loads(ref.attrs["config"]).items() if k != "config_paths"}
    return ref, modal, ctrl, red, params


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results", type=Path, help="results/ directory of a finished run")
    ap.add_argument("--n", default="2,3,5,50,300", help="n values (as in the artifact names)")
    args = ap.parse_args()
    rows, total_cpu, total_wall = [], 0.0, 0.0
    for n in args.n.split(","):
        ref, modal, ctrl, red, params = _inputs(args.results, n)
        c0, w0 = time.process_time(), time.perf_counter()
        ds = stability_margins(modal, red, ctrl, params)
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        total_cpu, total_wall = total_cpu + cpu, total_wall + wall
        old = ref["guaranteed_margin"].sel(controller=ds["controller"]).values
        new = ds["guaranteed_margin"].values
        rows.append({"n": n, "cpu_s": cpu, "wall_s": wall, "controllers": [str(c) for c in ds["controller"].values],
                     "margin_run": old.tolist(), "margin_now": new.tolist(),
                     "destabilizing_scale": ds["destabilizing_scale"].values.tolist(),
                     "margin_gap": ds["margin_gap"].values.tolist(),
                     "dg_lmi_solves": dict(zip(ds["lmi_status"].values.tolist(),
                                               ds["dg_lmi_solves"].sum("controller").values.tolist()))})
    start = _startup()
    summary = {"total_cpu_s": total_cpu, "total_wall_s": total_wall, "cpu_count": os.cpu_count(),
               "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
               "load_average_1min": os.getloadavg()[0], "startup": start, "rows": rows}
    OUT.mkdir(exist_ok=True)
    (OUT / "margins.json").write_text(json.dumps(summary, indent=2) + "\n")
    lines = ["# Margins benchmark", "",
             f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; in-process, imports excluded; "
             f"BLAS threads: {os.environ.get('OPENBLAS_NUM_THREADS')}.", "",
             "| n | CPU (s) | wall (s) | D-G LMIs by status | controller: margin now (run, rel; destabilising / margin) |",
             "|---|---|---|---|---|"]
    for r in rows:
        cells = "; ".join(f"{c}: {m:.3f} ({o:.3f}, {m / o - 1:+.2%}; {g:.5f})"
                          for c, m, o, g in zip(r["controllers"], r["margin_now"], r["margin_run"], r["margin_gap"]))
        st = ", ".join(f"{k} {v}" for k, v in r["dg_lmi_solves"].items())
        lines.append(f"| {r['n']} | {r['cpu_s']:.2f} | {r['wall_s']:.2f} | {st} | {cells} |")
    lines += ["", f"Total: {total_cpu:.2f} s CPU, {total_wall:.2f} s wall.", "",
              f"Job start-up (fresh interpreter, the script's imports; best of 3): {start['process_s']:.2f} s "
              f"(imports {start['imports_s']:.2f} s; cvxpy imported: {start['imports_cvxpy']}, "
              f"python-control imported: {start['imports_control']})."]
    (OUT / "margins.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if not np.all([np.all(np.isfinite(r["margin_now"])) for r in rows]):
        raise SystemExit("a margin is not finite")


if __name__ == "__main__":
    main()
