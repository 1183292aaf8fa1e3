# Stage `lqr` (one job per n of control.n_values and scope): LQR on the reduced
# modal state (paper Eqs. 47-49) and LQG from the sensor voltage, with their
# nominal impulse responses on the full-order model. Their Monte Carlo
# robustness and margins are computed by the montecarlo and margins stages.
# With loads.impulse_match the stage computes the impulse (and records it).


rule lqr:
    input:
        modal="{scope}/modal/modal_n{n}.nc",
        robust="{scope}/synthesis/robust_n{n}.nc",
    output:
        "{scope}/lqr/lqr_n{n}.nc",
    log:
        "{scope}/logs/lqr/n{n}.log",
    benchmark:
        "{scope}/benchmarks/lqr/n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        lqr=scoped(lqr_keys),
        simulation=scoped(
            lambda c: {k: c["simulation"][k] for k in ("t_end", "dt", "settling_band")}
        ),
        modes=scoped(lambda c: c["reduction"]["modes"]),
        impulse=scoped(impulse_param),
        impulse_match=scoped(lambda c: c["loads"]["impulse_match"]),
        config_paths=config_paths(
            lqr="lqr",
            simulation="simulation",
            modes="reduction.modes",
            impulse="loads.impulse",
            impulse_match="loads.impulse_match",
        ),
        code=code_digest("lqr.py"),
    script:
        "../scripts/lqr.py"


FINAL_TARGETS.extend(f"{RESULTS}/lqr/lqr_n{n}.nc" for n in scope_n(RESULTS))
