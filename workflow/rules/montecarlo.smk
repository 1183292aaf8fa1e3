# Stage `montecarlo` (one job per n of control.n_values): modal-level samples in
# the designed uncertainty box and material-level samples (FE re-run per sample),
# closed with the nominal, robust and LQR/LQG controllers; the robust
# stability margins (structured singular value) of the same controllers, which
# do not read the Monte Carlo; and `margins_check`, the samples checked against
# the margins.


rule montecarlo:
    input:
        modal="{scope}/modal/modal_n{n}.nc",
        nominal="{scope}/synthesis/nominal_n{n}.nc",
        robust="{scope}/synthesis/robust_n{n}.nc",
        lqr="{scope}/lqr/lqr_n{n}.nc",
    output:
        "{scope}/montecarlo/montecarlo_n{n}.nc",
    log:
        "{scope}/logs/montecarlo/n{n}.log",
    benchmark:
        "{scope}/benchmarks/montecarlo/n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        montecarlo=scoped(
            lambda c: {k: v for k, v in c["montecarlo"].items() if k != "margin"}
        ),
        simulation=scoped(lambda c: {k: c["simulation"][k] for k in ("t_end", "dt")}),
        reduction=scoped(
            lambda c: {
                "modes": c["reduction"]["modes"],
                "uncertainty": c["reduction"]["uncertainty"],
            }
        ),
        impulse=scoped(impulse_param),
        impulse_match=scoped(lambda c: c["loads"]["impulse_match"]),
        physics=scoped(physics_params),
        config_paths=config_paths(
            montecarlo="montecarlo",
            simulation="simulation",
            reduction="reduction",
            impulse="loads.impulse",
            impulse_match="loads.impulse_match",
            physics="",
        ),
        code=code_digest("montecarlo.py"),
    script:
        "../scripts/montecarlo.py"


rule margins:
    input:
        reduction="{scope}/reduction/reduction_n{n}.nc",
        modal="{scope}/modal/modal_n{n}.nc",
        nominal="{scope}/synthesis/nominal_n{n}.nc",
        robust="{scope}/synthesis/robust_n{n}.nc",
        lqr="{scope}/lqr/lqr_n{n}.nc",
    output:
        "{scope}/margins/margins_n{n}.nc",
    log:
        "{scope}/logs/margins/n{n}.log",
    benchmark:
        "{scope}/benchmarks/margins/n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        margin=scoped(lambda c: c["montecarlo"]["margin"]),
        seed=scoped(lambda c: c["montecarlo"]["seed"]),
        modes=scoped(lambda c: c["reduction"]["modes"]),
        w_min=scoped(lambda c: c["simulation"]["w_min"]),
        w_max=scoped(lambda c: c["simulation"]["w_max"]),
        config_paths=config_paths(
            margin="montecarlo.margin",
            seed="montecarlo.seed",
            modes="reduction.modes",
            w_min="simulation.w_min",
            w_max="simulation.w_max",
        ),
        code=code_digest("margins.py"),
    script:
        "../scripts/margins.py"


rule margins_check:
    input:
        margins="{scope}/margins/margins_n{n}.nc",
        montecarlo="{scope}/montecarlo/montecarlo_n{n}.nc",
    output:
        "{scope}/margins/check_n{n}.nc",
    log:
        "{scope}/logs/margins_check/n{n}.log",
    benchmark:
        "{scope}/benchmarks/margins_check/n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        code=code_digest("margins_check.py"),
    script:
        "../scripts/margins_check.py"


FINAL_TARGETS.extend(
    f"{RESULTS}/{stage}/{stage}_n{n}.nc"
    for n in scope_n(RESULTS)
    for stage in ("montecarlo", "margins")
)
FINAL_TARGETS.extend(f"{RESULTS}/margins/check_n{n}.nc" for n in scope_n(RESULTS))
