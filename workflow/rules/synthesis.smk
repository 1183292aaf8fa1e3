# Stage `synthesis` (one job per n of control.n_values and kind): LMI H-infinity
# controllers, written only after verification. nominal: reduced model;
# robust: uncertain reduced model + e(s), must stabilise the full-order model.


def _synthesis_input(wildcards):
    inp = {"modal": f"{RESULTS}/modal/modal_n{wildcards.n}.nc"}
    if wildcards.kind == "robust":
        inp["reduction"] = f"{RESULTS}/reduction/reduction_n{wildcards.n}.nc"
    return inp


def _robust_only(value):
    return lambda wildcards: value if wildcards.kind == "robust" else {}


rule synthesis:
    input:
        unpack(_synthesis_input),
    output:
        f"{RESULTS}/synthesis/{{kind}}_n{{n}}.nc",
    params:
        modes=config["reduction"]["modes"],
        effort_weight=config["control"]["effort_weight"],
        noise_weight=config["control"]["noise_weight"],
        backoff=config["control"]["backoff"],
        tolerance=config["control"]["tolerance"],
        robust=_robust_only(config["control"]["robust"]),
        uncertainty=_robust_only(config["reduction"]["uncertainty"]),
        code=code_digest("synthesis", "hinfnorm", "lft", "modal", "statespace"),
    log:
        f"{RESULTS}/logs/synthesis/{{kind}}_n{{n}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/synthesis/{{kind}}_n{{n}}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    script:
        "../scripts/synthesis.py"


FINAL_TARGETS.extend(
    f"{RESULTS}/synthesis/{kind}_n{nstr(n)}.nc"
    for n in config["control"]["n_values"]
    for kind in ("nominal", "robust")
)
