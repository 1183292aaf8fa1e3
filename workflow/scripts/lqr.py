"""Stage lqr: LQR (full modal state) and LQG (Kalman observer) designs for one n.

Each weight R gives a state feedback V = -K x_r on the reduced modal state
(paper Eqs. 47-49) applied to the full-order model as the paper does, and the
same gain on a Kalman estimate from the sensor voltage (LQG). With
``selection: matched`` the two weights are chosen on this n's full-order model:
R_settling gives the LQR the settling time of the robust controller, R_voltage
its peak voltage. Every controller is evaluated exactly as the H-infinity ones:
impulse response on the full model, Monte Carlo at both levels (same samples
as the montecarlo stage) and the structured-singular-value margin.
"""

import numpy as np
import xarray as xr

import pipeline_io
from piezofgm import lqr as lq
from piezofgm import margins as mg
from piezofgm import metrics
from piezofgm import montecarlo as mc
from piezofgm import simulation
from piezofgm.lft import uncertain_model_from_dataset
from piezofgm.modal import ModalResult
from piezofgm.statespace import modal_state_space, statespace_from_dataset, statespace_to_dataset


def _v(dims, data, units, long_name):
    return (dims, np.asarray(data), {"units": units, "long_name": long_name})


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    p = pipeline_io.params_dict(snakemake)
    n = float(snakemake.wildcards.n)
    case = f"stage lqr, n = {snakemake.wildcards.n}"
    sim, lp, mcp = p["simulation"], p["lqr"], p["montecarlo"]
    modes = int(p["reduction"]["modes"])
    unc_p = p["reduction"]["uncertainty"]
    with xr.open_dataset(snakemake.input.modal) as ds:
        modal = ModalResult.from_dataset(ds.load())
    with xr.open_dataset(snakemake.input.robust) as ds:
        K_rob = statespace_from_dataset(ds.load(), "K")
    with xr.open_dataset(snakemake.input.reduction) as ds:
        unc = uncertain_model_from_dataset(ds.load(), "M")
    base = mc.ModalArrays.from_modal(modal)
    red = mc.ModalArrays.from_modal(modal, modes)
    dt = float(sim["dt"])
    t = np.arange(int(round(float(sim["t_end"]) / dt)) + 1) * dt
    impulse, band = float(p["impulse"]), float(sim["settling_band"])
    w = np.geomspace(float(sim["w_min"]), float(sim["w_max"]), 200)

    def response(controller):
        A, B, C = mc.close_loops(base, controller)
        if simulation.spectral_abscissa_batch(A)[0] >= 0:
            return None
        return simulation.impulse_response_batch(A, B, C, t, magnitude=impulse)[0]

    def design(R):
        K, _ = lq.modal_lqr(red.omega, red.zeta, red.b_actuator, R, Q=lp["Q"], q_scale=float(lp["q_scale"]))
        return K

    y_rob = response(K_rob)
    if y_rob is None:
        raise RuntimeError(f"{case}: the robust controller does not stabilise the full-order model")
    ts_rob = float(metrics.settling_time(t, y_rob[0], band))
    pv_rob = float(metrics.peak(y_rob[1]))
    log.info("%s: robust controller on the full model: settling %.4g s, peak voltage %.4g V", case, ts_rob, pv_rob)

    weights, matched = {}, {}
    if lp["selection"] == "matched":
        def settle(R):
            y = response(design(R))
            return np.inf if y is None else float(metrics.settling_time(t, y[0], band))

        def volt(R):
            y = response(design(R))
            return np.inf if y is None else float(metrics.peak(y[1]))

        for label, fn, target in (("R_settling", settle, ts_rob), ("R_voltage", volt, pv_rob)):
            try:
                R, val = lq.select_weight(fn, target, bounds=(1e-20, 1e6), points=53)
                matched[label] = 1
            except ValueError as exc:
                grid = np.logspace(-20, 6, 53)
                vals = np.array([fn(r) for r in grid])
                R = float(grid[np.nanargmin(np.abs(vals - target))])
                val = fn(R)
                matched[label] = 0
                log.warning("%s: %s not matched (%s); closest R on the scan used", case, label, exc)
            weights[label] = R
            log.info("%s: %s = %.4g 1/V^2 (target %.4g, achieved %.4g)", case, label, R, target, val)
    else:
        for i, R in enumerate(lp["R"]):
            weights[f"R{i + 1}"] = float(R)
            matched[f"R{i + 1}"] = 0

    controllers = {}
    for label, R in weights.items():
        K = design(R)
        Kq, obs_poles = lq.modal_lqg(red.omega, red.zeta, red.b_actuator, red.b_force, red.c_sensor, K,
                                     process_noise=float(lp["observer"]["process_noise"]),
                                     sensor_noise=float(lp["observer"]["sensor_noise"]))
        if not np.all(obs_poles.real < 0):
            raise RuntimeError(f"{case}: Kalman observer for {label} is not stable")
        controllers[f"lqr_{label}"] = K
        controllers[f"lqg_{label}"] = Kq
    names = list(controllers)

    # nominal full-order responses and metrics
    resp_y = np.full((len(names) + 1, t.size), np.nan)
    resp_V = np.full((len(names) + 1, t.size), np.nan)
    resp_y[0], resp_V[0] = y_rob
    stable_full = [1]
    for i, c in enumerate(names):
        y = response(controllers[c])
        stable_full.append(int(y is not None))
        if y is None:
            log.warning("%s: %s does not stabilise the full-order model", case, c)
            continue
        resp_y[i + 1], resp_V[i + 1] = y
        log.info("%s: %s: settling %.4g s, peak |y| %.4g m, peak |V| %.4g V", case, c,
                 metrics.settling_time(t, y[0], band), metrics.peak(y[0]), metrics.peak(y[1]))

    # Monte Carlo at both levels (same seeds, hence the same samples, as the montecarlo stage)
    seq_modal, seq_material = np.random.SeedSequence(int(mcp["seed"])).spawn(2)
    ev = dict(t=t, impulse=impulse, band=band, w=w)
    frac = {"modal": [], "material": []}
    ci = {"modal": [], "material": []}
    d_omega, d_zeta = mc.sample_modal_deltas(np.random.default_rng(seq_modal), int(mcp["samples"]), modes)
    pert = mc.perturb_modes(base, d_omega, d_zeta, float(unc_p["frequency"]), float(unc_p["damping"]))
    mats = None
    if int(mcp["material_samples"]) > 0:
        spreads = {k: v for k, v in mcp["material"].items() if k != "distribution"}
        factors = mc.sample_material_factors(np.random.default_rng(seq_material), int(mcp["material_samples"]),
                                             spreads, mcp["material"]["distribution"])
        mats = mc.material_models(p["physics"], n, factors, n_modes=base.n_modes, damping=mcp["material_damping"])
    for c in names:
        for level, batch in (("modal", pert), ("material", mats)):
            if batch is None:
                frac[level].append(np.nan)
                ci[level].append((np.nan, np.nan))
                continue
            A, B, C = mc.close_loops(batch, controllers[c])
            res = mc.evaluate_closed_loops(A, B, C, **ev)
            k, tot = int(res.stable.sum()), res.stable.size
            frac[level].append(k / tot)
            ci[level].append(mc.clopper_pearson(k, tot, float(mcp["confidence"])))
            log.info("%s: %s, %s level: stable %d/%d", case, c, level, k, tot)

    # robust stability margins (real modal uncertainty of the reduced modes)
    Mr, q, blocks, _ = mg.real_blocks_model(unc)
    extra = modal_state_space(modal, list(range(modes, modal.n_modes))) if modal.n_modes > modes else None
    mp = mcp["margin"]
    wm = np.geomspace(float(sim["w_min"]), float(sim["w_max"]), int(mp["grid_points"]))
    k_max = 0.99 / max(float(unc_p["frequency"]), float(unc_p["damping"]))
    margin, destab = [], []
    for c in names:
        K = controllers[c]
        if isinstance(K, np.ndarray):
            cl = mg.uncertain_closed_loop(Mr, q, extra=extra, state_feedback=K)
        else:
            cl = mg.uncertain_closed_loop(Mr, q, K, extra=extra)
        if np.linalg.eigvals(np.asarray(cl.A)).real.max() >= 0:
            margin.append(0.0)
            destab.append(0.0)
            continue
        r = mg.robust_stability_margin(cl, blocks, wm, epsilon=float(mp["epsilon"]), search_k_max=k_max,
                                       search_samples=int(mp["search_samples"]),
                                       rng=np.random.default_rng(int(mcp["seed"])))
        if np.isfinite(r.destabilizing_scale) and r.destabilizing_scale < r.guaranteed_margin * (1 - 1e-6):
            raise RuntimeError(f"{case}, controller {c}: destabilising perturbation {r.destabilizing_scale:.4g} "
                               f"below the guaranteed margin {r.guaranteed_margin:.4g}")
        margin.append(r.guaranteed_margin)
        destab.append(r.destabilizing_scale)
        log.info("%s: %s: guaranteed margin %.4g, destabilising perturbation %.4g", case, c,
                 r.guaranteed_margin, r.destabilizing_scale)

    labels = list(weights)
    gains = np.vstack([controllers[f"lqr_{lb}"] for lb in labels])
    data = {
        "R": _v(("weight",), [weights[lb] for lb in labels], "1/V^2", "LQR input weight"),
        "matched": _v(("weight",), [matched[lb] for lb in labels], "1",
                      "weight found by matching the robust controller (1) or given (0)"),
        "gain": _v(("weight", "reduced_state"), gains, "V per state unit",
                   "LQR gain K of V = -K x_r on [eta_1, eta_1_dot, ...]"),
        "response_y": _v(("controller_all", "time"), resp_y, "m",
                         "tip deflection impulse response on the full-order model"),
        "response_V": _v(("controller_all", "time"), resp_V, "V",
                         "actuator voltage impulse response on the full-order model"),
        "stable_full": _v(("controller_all",), stable_full, "1", "stable on the full-order model (1/0)"),
        "settling_time": _v(("controller_all",), [metrics.settling_time(t, y, band) if np.all(np.isfinite(y))
                                                   else np.nan for y in resp_y], "s",
                            "settling time of the tip deflection (last exit of the band)"),
        "peak_y": _v(("controller_all",), [metrics.peak(y) for y in resp_y], "m", "peak |y|"),
        "rms_y": _v(("controller_all",), [metrics.rms(t, y) for y in resp_y], "m", "RMS of y over the horizon"),
        "peak_V": _v(("controller_all",), [metrics.peak(y) for y in resp_V], "V", "peak |V|"),
        "rms_V": _v(("controller_all",), [metrics.rms(t, y) for y in resp_V], "V", "RMS of V over the horizon"),
        "modal_stable_fraction": _v(("controller",), frac["modal"], "1", "modal-level Monte Carlo stable fraction"),
        "modal_stable_ci": _v(("controller", "bound"), ci["modal"], "1", "Clopper-Pearson interval (modal level)"),
        "material_stable_fraction": _v(("controller",), frac["material"], "1",
                                       "material-level Monte Carlo stable fraction"),
        "material_stable_ci": _v(("controller", "bound"), ci["material"], "1",
                                 "Clopper-Pearson interval (material level)"),
        "guaranteed_margin": _v(("controller",), margin, "1", "guaranteed robust stability margin 1 / max mu"),
        "destabilizing_scale": _v(("controller",), destab, "1",
                                  "smallest destabilising perturbation found (inf: none in the search range)"),
        "robust_settling_time": _v((), ts_rob, "s", "settling time of the robust controller (target of R_settling)"),
        "robust_peak_V": _v((), pv_rob, "V", "peak voltage of the robust controller (target of R_voltage)"),
        "n": _v((), n, "1", "volume-fraction index"),
    }
    coords = {
        "weight": ("weight", np.array(labels, dtype=str), {"units": "1", "long_name": "LQR weight label"}),
        "controller": ("controller", np.array(names, dtype=str), {"units": "1", "long_name": "LQR / LQG design"}),
        "controller_all": ("controller_all", np.array(["robust"] + names, dtype=str),
                           {"units": "1", "long_name": "controller (robust H-infinity first)"}),
        "time": ("time", t, {"units": "s", "long_name": "time after the impulse"}),
        "bound": ("bound", np.array(["low", "high"]), {"units": "1", "long_name": "interval bound"}),
        "reduced_state": ("reduced_state", np.arange(2 * modes), {"units": "1", "long_name": "reduced modal state"}),
    }
    ds = xr.Dataset(data, coords=coords)
    for lb in labels:
        ds = xr.merge([ds, statespace_to_dataset(controllers[f"lqg_{lb}"], f"Klqg_{lb}")], combine_attrs="override")
    pipeline_io.write_netcdf(ds, snakemake.output[0], config=p, title=f"LQR and LQG comparison, n = {n:g}",
                             source="lqr")


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
