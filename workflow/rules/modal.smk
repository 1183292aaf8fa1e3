# Stage `modal`: the finite-element modal database, one artifact per n (with and
# without the piezo layers: frequencies, mode shapes, influence coefficients,
# Rayleigh damping), and the Fig. 2 sweep of the first three frequencies over n.
# modal_n_values() (every n with a modal artifact of the paper case),
# modal_artifact(n) and modal_params(cfg) are defined in modal_common.smk. A
# scenario has the modal artifacts of its control.n_values only.


rule modal:
    output:
        "{scope}/modal/modal_n{n}.nc",
    log:
        "{scope}/logs/modal/n{n}.log",
    benchmark:
        "{scope}/benchmarks/modal/n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        # the values of config a modal job uses (and nothing else, so that only
        # their edits rerun it): modal_params in modal_common.smk
        beam=scoped(lambda c: modal_params(c)["beam"]),
        piezo=scoped(lambda c: modal_params(c)["piezo"]),
        damping=scoped(lambda c: modal_params(c)["damping"]),
        loads=scoped(lambda c: modal_params(c)["loads"]),
        modal=scoped(lambda c: modal_params(c)["modal"]),
        config_paths=config_paths(
            beam="beam",
            piezo="piezo",
            damping="damping",
            loads="loads",
            modal="modal",
        ),
        code=code_digest("modal.py"),
    script:
        "../scripts/modal.py"


rule sweep:
    output:
        f"{RESULTS}/modal/sweep.nc",
    log:
        f"{RESULTS}/logs/sweep/sweep.log",
    benchmark:
        f"{RESULTS}/benchmarks/sweep/sweep.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        n_values=sweep_n_values(),
        modes=3,
        beam=beam_params(),
        piezo=piezo_params(frequencies_only=True),
        config_paths=config_paths(
            beam="beam",
            piezo="piezo",
        ),
        code=code_digest("sweep.py"),
    script:
        "../scripts/sweep.py"


FINAL_TARGETS.extend(modal_artifact(n) for n in modal_n_values())
FINAL_TARGETS.append(f"{RESULTS}/modal/sweep.nc")
