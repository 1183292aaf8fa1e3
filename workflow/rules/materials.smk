# Stage `materials`: through-thickness profiles E(z), rho(z) and the section
# constants of the power-law FGM (host alone and with the piezo layers) for every
# n the pipeline uses: modal.n_values, table1.n_values and the Fig. 2 sweep grid.


def sweep_n_values():
    """n grid of the Fig. 2 sweep: n = 0 plus sweep.points log-spaced values."""
    import numpy as np

    s = config["sweep"]
    grid = np.geomspace(float(s["n_min"]), float(s["n_max"]), int(s["points"]))
    return [0.0] + [float(v) for v in grid]


def materials_n_values():
    """Union (by file-name text) of modal.n_values, table1.n_values and the sweep grid."""
    seen = {}
    for n in list(config["modal"]["n_values"]) + list(config["table1"]["n_values"]) + sweep_n_values():
        seen.setdefault(nstr(n), float(n))
    return sorted(seen.values())


rule materials:
    output:
        f"{RESULTS}/materials/materials.nc",
    params:
        n_values=materials_n_values(),
        thickness=config["beam"]["thickness"],
        width=config["beam"]["width"],
        modulus=config["beam"]["modulus"],
        top=config["beam"]["top"],
        bottom=config["beam"]["bottom"],
        piezo={k: config["piezo"][k] for k in ("thickness", "E", "nu", "rho")},
        z_points=201,
        code=code_digest("materials", "piezo"),
    log:
        f"{RESULTS}/logs/materials/materials.log",
    benchmark:
        f"{RESULTS}/benchmarks/materials/materials.tsv"
    conda:
        "../envs/piezofgm.yaml"
    script:
        "../scripts/materials.py"


FINAL_TARGETS.append(f"{RESULTS}/materials/materials.nc")
