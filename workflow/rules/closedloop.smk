# Stage `closedloop` (one job per n of control.n_values and scope): impulse and
# frequency responses of the reduced and full models, open loop and with the
# nominal and robust controllers (a design whose synthesis record holds no
# controller has NaN responses); and the claims fragment of the control stages,
# which leaves out the claims of a design without controller.
# With loads.impulse_match the impulse is read from the scope's lqr artifact
# (impulse_input, impulse_param in modal_common.smk).


rule closedloop:
    input:
        modal="{scope}/modal/modal_n{n}.nc",
        nominal="{scope}/synthesis/nominal_n{n}.nc",
        robust="{scope}/synthesis/robust_n{n}.nc",
        lqr=impulse_input,
    output:
        "{scope}/closedloop/closedloop_n{n}.nc",
    log:
        "{scope}/logs/closedloop/n{n}.log",
    benchmark:
        "{scope}/benchmarks/closedloop/n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        t_end=scoped(lambda c: c["simulation"]["t_end"]),
        dt=scoped(lambda c: c["simulation"]["dt"]),
        w_min=scoped(lambda c: c["simulation"]["w_min"]),
        w_max=scoped(lambda c: c["simulation"]["w_max"]),
        w_points=scoped(lambda c: c["simulation"]["w_points"]),
        settling_band=scoped(lambda c: c["simulation"]["settling_band"]),
        impulse=scoped(impulse_param),
        impulse_match=scoped(lambda c: c["loads"]["impulse_match"]),
        modes=scoped(lambda c: c["reduction"]["modes"]),
        config_paths=config_paths(
            t_end="simulation.t_end",
            dt="simulation.dt",
            w_min="simulation.w_min",
            w_max="simulation.w_max",
            w_points="simulation.w_points",
            settling_band="simulation.settling_band",
            impulse="loads.impulse",
            impulse_match="loads.impulse_match",
            modes="reduction.modes",
        ),
        code=code_digest("closedloop.py"),
    script:
        "../scripts/closedloop.py"


# Stage `thickness` (Fig. 5, paper Sec. 6.2): the nominal controller designed
# again for each piezo-layer thickness of figures.fig5_thickness at
# n = control.n_reference, and its reduced-model responses. The paper case's
# is a final target; a scenario's is built only when asked for (the Fig. 5 of
# the best scenario, workflow/rules/assumptions.smk).
rule thickness:
    output:
        "{scope}/thickness/thickness_n{n}.nc",
    log:
        "{scope}/logs/thickness/thickness_n{n}.log",
    benchmark:
        "{scope}/benchmarks/thickness/thickness_n{n}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        physics=scoped(modal_params),
        thicknesses=scoped(lambda c: c["figures"]["fig5_thickness"]),
        n=scoped(lambda c: c["control"]["n_reference"]),
        synthesis=scoped(thickness_synthesis_params),
        responses=scoped(thickness_response_params),
        config_paths=config_paths(
            physics="",
            thicknesses="figures.fig5_thickness",
            n="control.n_reference",
        ),
        code=code_digest("thickness.py"),
    script:
        "../scripts/thickness.py"


rule control_claims:
    input:
        closedloop=lambda wc: expand(
            "{scope}/closedloop/closedloop_n{n}.nc",
            scope=wc.scope,
            n=scope_n(wc.scope),
        ),
        reduction=lambda wc: expand(
            "{scope}/reduction/reduction_n{n}.nc", scope=wc.scope, n=scope_n(wc.scope)
        ),
    output:
        "{scope}/claims/control_claims.csv",
    log:
        "{scope}/logs/control_claims/control_claims.log",
    benchmark:
        "{scope}/benchmarks/control_claims/control_claims.tsv"
    conda:
        "../envs/piezofgm.yaml"
    params:
        thickness=scoped(lambda c: c["piezo"]["thickness"]),
        max_field=scoped(lambda c: c["piezo"]["max_field"]),
        config_paths=config_paths(
            thickness="piezo.thickness",
            max_field="piezo.max_field",
        ),
        code=code_digest("control_claims.py"),
    script:
        "../scripts/control_claims.py"


FINAL_TARGETS.extend(
    f"{RESULTS}/closedloop/closedloop_n{n}.nc" for n in scope_n(RESULTS)
)
FINAL_TARGETS.append(f"{RESULTS}/claims/control_claims.csv")
