# The assumption study (issue 11): the stability boundary of each scope's
# controllers in the damping of the higher modes, the assumption map (the
# claims of every scenario), and Figs. 5, 6, 9 of the best scenario of the map.


include: "assumptions_common.smk"


# Stage `stability` (one job per scope, at its control.n_reference): the damping
# ratio of the modes above reduction.modes below which each controller (nominal,
# robust, LQG) loses stability on the full model (piezofgm.studies.stability).
rule stability:
    input:
        modal="{scope}/modal/modal_n{n}.nc",
        nominal="{scope}/synthesis/nominal_n{n}.nc",
        robust="{scope}/synthesis/robust_n{n}.nc",
        lqr="{scope}/lqr/lqr_n{n}.nc",
    output:
        "{scope}/stability/stability_n{n}.nc",
    log:
        "{scope}/logs/stability/n{n}.log",
    benchmark:
        "{scope}/benchmarks/stability/n{n}.tsv"
    conda:
        CONDA_ENV
    params:
        modes=scoped(lambda c: c["reduction"]["modes"]),
        effort_weight=scoped(lambda c: c["control"]["effort_weight"]),
        config_paths=config_paths(
            modes="reduction.modes", effort_weight="control.effort_weight"
        ),
        code=code_digest("stability.py"),
    script:
        "../scripts/stability.py"


rule stability_boundary:
    input:
        stability=lambda wildcards: [
            stability_artifact(s) for s in MAP_SCENARIOS if map_feasible(s)
        ],
        synthesis=map_records,
    output:
        figures=captioned_figure("stability_boundary", "Assumptions"),
        caption=caption_file("stability_boundary"),
    log:
        f"{RESULTS}/logs/figures/stability_boundary.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/stability_boundary.tsv"
    conda:
        CONDA_ENV
    params:
        scopes={s: scope_of(s) for s in MAP_SCENARIOS},
        effort_weights={
            s: SCOPE_CONFIGS[scope_of(s)]["control"]["effort_weight"]
            for s in MAP_SCENARIOS
        },
        overrides=MAP_OVERRIDES,
        dpi=config["figures"]["dpi"],
        style=config["figures"]["style"],
        caption_template=caption_template("stability_boundary"),
        code=code_digest("stability_boundary.py"),
    script:
        "../scripts/stability_boundary.py"


# The assumption map and the ranking of the scenarios; a checkpoint, so that
# only the best scenario's Fig. 5 stage (thickness) is built for the figures below.
checkpoint assumptions:
    input:
        claims=[claims_of(s) for s in MAP_SCENARIOS],
    output:
        csv=captioned_item(f"{RESULTS}/tables/assumptions.csv", "assumptions", "Tables"),
        md=f"{RESULTS}/tables/assumptions.md",
        ranking=f"{RESULTS}/tables/assumptions_ranking.csv",
        ranking_md=f"{RESULTS}/tables/assumptions_ranking.md",
        caption=caption_file("assumptions"),
        figures=captioned_figure("assumptions", "Assumptions", "assumptions_map"),
        figure_caption=caption_file("assumptions_map"),
    log:
        f"{RESULTS}/logs/assumptions/assumptions.log",
    benchmark:
        f"{RESULTS}/benchmarks/assumptions/assumptions.tsv"
    conda:
        CONDA_ENV
    params:
        scenarios=MAP_SCENARIOS,
        overrides=MAP_OVERRIDES,
        dpi=config["figures"]["dpi"],
        style=config["figures"]["style"],
        caption_templates=lambda wildcards: {
            item: caption_template(item)(wildcards)
            for item in ("assumptions", "assumptions_map")
        },
        code=code_digest("assumptions.py"),
    script:
        "../scripts/assumptions.py"


for _fig in ("fig05", "fig06", "fig09"):

    rule:
        name:
            f"figure_{_fig}_best"
        input:
            unpack(best_figure_input(_fig)),
        output:
            figures=captioned_figure(f"{_fig}_best", "Assumptions"),
            caption=caption_file(f"{_fig}_best"),
        log:
            f"{RESULTS}/logs/figures/{_fig}_best.log",
        benchmark:
            f"{RESULTS}/benchmarks/figures/{_fig}_best.tsv"
        conda:
            CONDA_ENV
        params:
            figure=_fig,
            dpi=config["figures"]["dpi"],
            style=config["figures"]["style"],
            caption_template=joined_templates("figure_best", _fig),
            code=code_digest("figures_best.py"),
        script:
            "../scripts/figures_best.py"

    STUDY_TARGETS.extend(figure_files(f"{_fig}_best"))


STUDY_TARGETS.extend(figure_files("stability_boundary") + figure_files("assumptions"))
STUDY_TARGETS.extend(
    f"{RESULTS}/tables/{name}"
    for name in (
        "assumptions.csv",
        "assumptions.md",
        "assumptions_ranking.csv",
        "assumptions_ranking.md",
    )
)
