# Stage `modal`: the finite-element modal database, one artifact per n (with and
# without the piezo layers: frequencies, mode shapes, influence coefficients,
# Rayleigh damping), and the Fig. 2 sweep of the first three frequencies over n.


def modal_n_values():
    """Every n with a modal artifact: union (by file-name text) of modal.n_values,
    table1.n_values, control.n_values, figures.fig3_n and figures.fig4_n."""
    values = (
        list(config["modal"]["n_values"])
        + list(config["table1"]["n_values"])
        + list(config["control"]["n_values"])
        + [config["figures"]["fig3_n"]]
        + list(config["figures"]["fig4_n"])
    )
    seen = {}
    for n in values:
        seen.setdefault(nstr(n), float(n))
    return sorted(seen.values())


def modal_artifact(n):
    """Path of the modal artifact of n."""
    return f"{RESULTS}/modal/modal_n{nstr(n)}.nc"


# The values of config a modal job uses (and nothing else, so that only their
# edits rerun it): the beam, the piezo layers, the damping, the load/output
# positions and the number of shape samples.
_MODAL_PARAMS = dict(
    beam=config["beam"],
    piezo=config["piezo"],
    damping=config["damping"],
    loads={k: config["loads"][k] for k in ("disturbance_position", "output_position")},
    modal={"shape_points": config["modal"]["shape_points"]},
)


rule modal:
    output:
        f"{RESULTS}/modal/modal_n{{n}}.nc",
    params:
        **_MODAL_PARAMS,
        code=code_digest("config", "materials", "fe", "piezo", "modal"),
    log:
        f"{RESULTS}/logs/modal/n{{n}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/modal/n{{n}}.tsv"
    conda:
        "../envs/piezofgm.yaml"
    script:
        "../scripts/modal.py"


rule sweep:
    output:
        f"{RESULTS}/modal/sweep.nc",
    params:
        n_values=sweep_n_values(),
        modes=3,
        beam=config["beam"],
        piezo=config["piezo"],
        code=code_digest("config", "materials", "fe", "piezo", "modal"),
    log:
        f"{RESULTS}/logs/sweep/sweep.log",
    benchmark:
        f"{RESULTS}/benchmarks/sweep/sweep.tsv"
    conda:
        "../envs/piezofgm.yaml"
    script:
        "../scripts/sweep.py"


FINAL_TARGETS.extend(modal_artifact(n) for n in modal_n_values())
FINAL_TARGETS.append(f"{RESULTS}/modal/sweep.nc")
