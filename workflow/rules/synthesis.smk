# Stage `synthesis` (one job per n of control.n_values, kind and scope): LMI
# H-infinity controllers, written only after verification. nominal: reduced
# model (modal artifact only); robust: uncertain reduced model + e(s)
# (reduction artifact), must stabilise the full-order model. The robust-only
# inputs and params are empty for kind = nominal, so that their edits do not
# rerun nominal designs. With control.on_infeasible: record a design without a
# verified controller writes a record (feasible = 0, the reason) instead; the
# rule is a checkpoint so that the tables of such a scope need only the records
# (scope_feasible in modal_common.smk).


checkpoint synthesis:
    input:
        modal="{scope}/modal/modal_n{n}.nc",
        reduction=lambda wc: (
            [f"{wc.scope}/reduction/reduction_n{wc.n}.nc"]
            if wc.kind == "robust"
            else []
        ),
    output:
        "{scope}/synthesis/{kind}_n{n}.nc",
    log:
        "{scope}/logs/synthesis/{kind}_n{n}.log",
    benchmark:
        "{scope}/benchmarks/synthesis/{kind}_n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        modes=scoped(lambda c: c["reduction"]["modes"]),
        effort_weight=scoped(lambda c: c["control"]["effort_weight"]),
        noise_weight=scoped(lambda c: c["control"]["noise_weight"]),
        backoff=scoped(lambda c: c["control"]["backoff"]),
        tolerance=scoped(lambda c: c["control"]["tolerance"]),
        on_infeasible=scoped(lambda c: c["control"]["on_infeasible"]),
        robust=lambda wc: (
            scope_config(wc)["control"]["robust"] if wc.kind == "robust" else {}
        ),
        uncertainty=lambda wc: (
            scope_config(wc)["reduction"]["uncertainty"] if wc.kind == "robust" else {}
        ),
        config_paths=config_paths(
            modes="reduction.modes",
            effort_weight="control.effort_weight",
            noise_weight="control.noise_weight",
            backoff="control.backoff",
            tolerance="control.tolerance",
            on_infeasible="control.on_infeasible",
            robust="control.robust",
            uncertainty="reduction.uncertainty",
        ),
        code=code_digest("synthesis.py"),
    script:
        "../scripts/synthesis.py"


FINAL_TARGETS.extend(
    f"{RESULTS}/synthesis/{kind}_n{n}.nc"
    for n in scope_n(RESULTS)
    for kind in ("nominal", "robust")
)
