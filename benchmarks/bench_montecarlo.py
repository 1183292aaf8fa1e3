"""Benchmark of the batched Monte Carlo evaluation against python-control.

The paper case (default configuration) at one n: the full-order modal model
(every flexural mode of the FE model), the reduced modes perturbed in the
designed box (modal level), closed with an output-feedback controller, and the
evaluation the montecarlo stage makes of a controller whose envelope Fig. 8
draws: the stability of every sample (its closed-loop eigenvalues) and the
min/max envelope over the stable samples of the tip-deflection impulse
response on the configured time grid.

Timed:

* ``batched``: :func:`piezofgm.robustness.montecarlo.evaluate_closed_loops`
  on all samples (everything above) and, separately, its simulation part
  (:func:`piezofgm.robustness.montecarlo.impulse_envelope`) and its stability
  part alone (what the stage does for a controller no figure draws);
* ``reference``: the same samples one by one through ``control.forced_response``
  (initial state ``B f_impulse``, zero input: the same exact discretisation,
  python-control's loop over time steps) of the tip deflection, plus
  ``np.linalg.eigvals`` and the running min/max; timed on ``--reference``
  samples and scaled to all samples.

The envelopes of both on the reference samples are compared (max difference
relative to the peak).

The controller is an LQG design on the reduced model (no pipeline artifact
needed) or, with ``--controller FILE``, the ``K`` of a synthesis artifact.

Usage::

    python benchmarks/bench_montecarlo.py [--n 2] [--samples 1000] [--reference 50] [--controller FILE] [--tag _robust]

Writes benchmarks/out/montecarlo.md and .json (``--tag`` names them).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import control
import numpy as np

from piezofgm.synthesis import lqr
from piezofgm.robustness import montecarlo as mc
from piezofgm.config import default_config
from piezofgm.beam.modal import modal_analysis

OUT = Path(__file__).resolve().parent / "out"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=float, default=2.0)
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--reference", type=int, default=50, help="samples run through control.forced_response")
    ap.add_argument("--controller", default=None, help="synthesis artifact with K (default: an LQG design)")
    ap.add_argument("--repeat", type=int, default=3, help="batched timing: best of this many runs")
    ap.add_argument("--tag", default="", help="suffix of the output files (e.g. _robust)")
    args = ap.parse_args()

    cfg = default_config()
    modal = modal_analysis(cfg, args.n)
    base = modal.data()
    r = int(cfg["reduction"]["modes"])
    red = modal.truncate(r).data()
    if args.controller:
        import xarray as xr

        from piezofgm.models.statespace import statespace_from_dataset

        with xr.open_dataset(args.controller) as ds:
            K = statespace_from_dataset(ds.load(), "K")
        kname = f"K of {Path(args.controller).name}"
    else:
        k, _ = lqr.modal_lqr(red.omega, red.zeta, red.b_actuator, 1e-10)
        K, _ = lqr.modal_lqg(red.omega, red.zeta, red.b_actuator, red.b_force, red.c_sensor, k,
                             process_noise=1.0, sensor_noise=1e-6)
        kname = "LQG (R = 1e-10) on the reduced model"
    sim = cfg["simulation"]
    dt = float(sim["dt"])
    t = np.arange(int(round(float(sim["t_end"]) / dt)) + 1) * dt
    impulse = float(cfg["loads"]["impulse"])
    unc = cfg["reduction"]["uncertainty"]
    rng = np.random.default_rng(int(cfg["montecarlo"]["seed"]))
    d_omega, d_zeta = mc.sample_modal_deltas(rng, args.samples, r)
    pert = mc.perturb_modes(base, d_omega, d_zeta, float(unc["frequency"]), float(unc["damping"]))
    A, B, C = mc.close_loops(pert, K)
    S, nx = A.shape[0], A.shape[1]

    Cy = C[:, :1]
    best_full, best_sim, best_stab = np.inf, np.inf, np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        res = mc.evaluate_closed_loops(A, B, Cy, t, impulse=impulse)
        best_full = min(best_full, time.perf_counter() - t0)
        t0 = time.perf_counter()
        mc.impulse_envelope(A[res.stable], B[res.stable], Cy[res.stable], t, impulse=impulse)
        best_sim = min(best_sim, time.perf_counter() - t0)
        t0 = time.perf_counter()
        mc.evaluate_closed_loops(A, B, Cy)
        best_stab = min(best_stab, time.perf_counter() - t0)

    m = min(args.reference, S)
    lo, hi = np.full(t.size, np.inf), np.full(t.size, -np.inf)
    t0 = time.perf_counter()
    for s in range(m):
        stable = np.linalg.eigvals(A[s]).real.max() < 0
        out = control.forced_response(control.ss(A[s], B[s][:, None], Cy[s], np.zeros((1, 1))), T=t,
                                      X0=impulse * B[s]).outputs
        if stable:
            lo, hi = np.minimum(lo, out), np.maximum(hi, out)
    t_fr_each = (time.perf_counter() - t0) / m
    t_ref = t_fr_each * S
    env = mc.evaluate_closed_loops(A[:m], B[:m], Cy[:m], t, impulse=impulse).envelope[0]
    err = float(max(np.abs(env[0] - lo).max(), np.abs(env[1] - hi).max()) / np.abs(env).max())
    summary = {
        "n": args.n, "samples": S, "closed_loop_states": nx, "time_points": int(t.size), "controller": kname,
        "batched_full_s": best_full, "batched_simulation_s": best_sim, "batched_stability_only_s": best_stab,
        "forced_response_per_sample_s": t_fr_each, "forced_response_all_samples_s": t_ref,
        "speedup_full": t_ref / best_full, "speedup_simulation": t_ref / best_sim,
        "max_rel_difference": err, "stable_fraction": float(res.stable.mean()),
        "cpu_count": os.cpu_count(), "load_average_1min": os.getloadavg()[0], "python": platform.python_version(),
        "numpy": np.__version__, "control": control.__version__,
        "openblas_threads": os.environ.get("OPENBLAS_NUM_THREADS", "(not set)"),
    }
    OUT.mkdir(exist_ok=True)
    tag = f"montecarlo{args.tag}"
    (OUT / f"{tag}.json").write_text(json.dumps(summary, indent=2) + "\n")
    lines = [
        "# Monte Carlo benchmark", "",
        f"n = {args.n:g}; {S} modal-level samples; closed loop of {nx} states; {t.size} time points; "
        f"controller: {kname}; {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}.", "",
        "| | time (s) | speed-up vs forced_response |", "|---|---|---|",
        f"| batched evaluation (stability of every sample, min/max envelope of y over the stable ones) | "
        f"{best_full:.3f} | {t_ref / best_full:.1f}x |",
        f"| batched simulation only (envelope) | {best_sim:.3f} | {t_ref / best_sim:.1f}x |",
        f"| batched stability only (a controller no figure draws) | {best_stab:.3f} | {t_ref / best_stab:.1f}x |",
        f"| control.forced_response + eigvals one by one ({m} timed, scaled to {S}) | {t_ref:.2f} | 1x |", "",
        f"Max difference of the envelopes on the {m} reference samples, relative to the peak: {err:.2e}.",
    ]
    (OUT / f"{tag}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
