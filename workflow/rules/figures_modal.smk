# Figures of the modal stages: 1 (beam configuration), 2 (frequencies against n),
# 3 (first two mode shapes, with/without piezo) and 4 (uncontrolled impulse and
# frequency responses for figures.fig4_n).


def _modal_fig_outputs(fig):
    out = []
    for ext in config["figures"]["formats"]:
        path = f"{RESULTS}/figures/{fig}.{ext}"
        out.append(report_item(path, fig, "Modal analysis") if ext == "png" else path)
    return out


def _modal_fig_targets(fig):
    return [f"{RESULTS}/figures/{fig}.{ext}" for ext in config["figures"]["formats"]]


_FIG_STYLE = dict(dpi=config["figures"]["dpi"], style=config["figures"]["style"])


rule figure_fig01:
    output:
        _modal_fig_outputs("fig01"),
    params:
        figure="fig01",
        length=config["beam"]["length"],
        width=config["beam"]["width"],
        thickness=config["beam"]["thickness"],
        boundary=config["beam"]["boundary"],
        piezo_thickness=config["piezo"]["thickness"] if config["piezo"]["enabled"] else 0.0,
        disturbance_position=config["loads"]["disturbance_position"],
        output_position=config["loads"]["output_position"],
        **_FIG_STYLE,
        code=code_digest("plotting"),
    log:
        f"{RESULTS}/logs/figures/fig01.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig01.tsv"
    conda:
        "../envs/piezofgm.yaml"
    script:
        "../scripts/figures_modal.py"


rule figure_fig02:
    input:
        f"{RESULTS}/modal/sweep.nc",
    output:
        _modal_fig_outputs("fig02"),
    params:
        figure="fig02",
        n_table=config["table1"]["n_values"],
        **_FIG_STYLE,
        code=code_digest("plotting"),
    log:
        f"{RESULTS}/logs/figures/fig02.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig02.tsv"
    conda:
        "../envs/piezofgm.yaml"
    script:
        "../scripts/figures_modal.py"


rule figure_fig03:
    input:
        modal_artifact(config["figures"]["fig3_n"]),
    output:
        _modal_fig_outputs("fig03"),
    params:
        figure="fig03",
        n=config["figures"]["fig3_n"],
        modes=2,
        **_FIG_STYLE,
        code=code_digest("plotting", "modal"),
    log:
        f"{RESULTS}/logs/figures/fig03.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig03.tsv"
    conda:
        "../envs/piezofgm.yaml"
    script:
        "../scripts/figures_modal.py"


rule figure_fig04:
    input:
        [modal_artifact(n) for n in config["figures"]["fig4_n"]],
    output:
        _modal_fig_outputs("fig04"),
    params:
        figure="fig04",
        n_values=config["figures"]["fig4_n"],
        impulse=config["loads"]["impulse"],
        t_end=config["simulation"]["t_end"],
        dt=config["simulation"]["dt"],
        w_min=config["simulation"]["w_min"],
        w_max=config["simulation"]["w_max"],
        w_points=config["simulation"]["w_points"],
        **_FIG_STYLE,
        code=code_digest("plotting", "modal"),
    log:
        f"{RESULTS}/logs/figures/fig04.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/fig04.tsv"
    conda:
        "../envs/piezofgm.yaml"
    script:
        "../scripts/figures_modal.py"


for _fig in ("fig01", "fig02", "fig03", "fig04"):
    FINAL_TARGETS.extend(_modal_fig_targets(_fig))
