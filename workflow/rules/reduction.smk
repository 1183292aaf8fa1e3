# Stage `reduction` (one job per n of control.n_values and scope): full-order and
# reduced modal models, the uncertain LFT model and the truncation weight e(s)
# of reduction.error_bound.kind (fitted, paper, static_corrected).


rule reduction:
    input:
        modal="{scope}/modal/modal_n{n}.nc",
    output:
        "{scope}/reduction/reduction_n{n}.nc",
    log:
        "{scope}/logs/reduction/n{n}.log",
    benchmark:
        "{scope}/benchmarks/reduction/n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        modes=scoped(lambda c: c["reduction"]["modes"]),
        uncertainty=scoped(lambda c: c["reduction"]["uncertainty"]),
        error_bound=scoped(error_bound_params),
        config_paths=config_paths(
            modes="reduction.modes",
            uncertainty="reduction.uncertainty",
            error_bound="reduction.error_bound",
        ),
        code=code_digest("reduction.py"),
    script:
        "../scripts/reduction.py"


FINAL_TARGETS.extend(f"{RESULTS}/reduction/reduction_n{n}.nc" for n in scope_n(RESULTS))
