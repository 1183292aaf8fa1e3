# Stage `lqr` (one job per n of control.n_values): LQR on the reduced modal
# state (paper Eqs. 47-49) and LQG from the sensor voltage, evaluated on the
# full-order model like the H-infinity controllers (responses, Monte Carlo, margins).


rule lqr:
    input:
        modal=f"{RESULTS}/modal/modal_n{{n}}.nc",
        robust=f"{RESULTS}/synthesis/robust_n{{n}}.nc",
        reduction=f"{RESULTS}/reduction/reduction_n{{n}}.nc",
    output:
        f"{RESULTS}/lqr/lqr_n{{n}}.nc",
    log:
        f"{RESULTS}/logs/lqr/n{{n}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/lqr/n{{n}}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        lqr=config["lqr"],
        montecarlo=config["montecarlo"],
        simulation={
            k: config["simulation"][k]
            for k in ("t_end", "dt", "w_min", "w_max", "settling_band")
        },
        reduction={
            "modes": config["reduction"]["modes"],
            "uncertainty": config["reduction"]["uncertainty"],
        },
        impulse=config["loads"]["impulse"],
        physics=_PHYSICS,
        code=code_digest(
            "lqr",
            "margins",
            "montecarlo",
            "simulation",
            "metrics",
            "lft",
            "modal",
            "fe",
            "materials",
            "piezo",
            "statespace",
        ),
    script:
        "../scripts/lqr.py"


FINAL_TARGETS.extend(
    f"{RESULTS}/lqr/lqr_n{nstr(n)}.nc" for n in config["control"]["n_values"]
)
