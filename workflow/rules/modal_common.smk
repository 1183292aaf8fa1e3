# Helper functions of the stage rules (the modal stages, materials, modal,
# sweep, table1 and Figs. 1-4, and the per-scope params and inputs of the
# control stages), kept apart from the rules. Included by materials.smk, the first of
# those rule files, so that every later rule file can call them (for instance
# modal_n_values(), the n values with a modal artifact).


def sweep_n_values():
    """n grid of the Fig. 2 sweep: n = 0 plus sweep.points log-spaced values."""
    import numpy as np

    s = config["sweep"]
    grid = np.geomspace(float(s["n_min"]), float(s["n_max"]), int(s["points"]))
    return [0.0] + [float(v) for v in grid]


def materials_n_values():
    """Union (by file-name text) of modal.n_values, table1.n_values and the sweep grid."""
    seen = {}
    for n in (
        list(config["modal"]["n_values"])
        + list(config["table1"]["n_values"])
        + sweep_n_values()
    ):
        seen.setdefault(nstr(n), float(n))
    return sorted(seen.values())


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


def modal_artifact(n, scope=RESULTS):
    """Path of the modal artifact of n."""
    return f"{scope}/modal/modal_n{nstr(n)}.nc"


def modal_fig_outputs(fig):
    out = []
    for ext in config["figures"]["formats"]:
        path = f"{RESULTS}/figures/{fig}.{ext}"
        out.append(
            captioned_item(path, fig, "Modal analysis") if ext == "png" else path
        )
    return out


def modal_fig_targets(fig):
    return [f"{RESULTS}/figures/{fig}.{ext}" for ext in config["figures"]["formats"]]


def beam_params(cfg=config):
    """The beam section without the keys the configured theory ignores
    (shear_correction is used by fsdt only, rotary_inertia by ebt only)."""
    beam = dict(cfg["beam"])
    if beam["theory"] != "fsdt":
        beam.pop("shear_correction")
    if beam["theory"] != "ebt":
        beam.pop("rotary_inertia")
    return beam


def piezo_params(cfg=config, frequencies_only=False):
    """The piezo section; for frequencies alone, without the electrical constants
    (they change the frequencies only through the optional sensor stiffening)."""
    piezo = dict(cfg["piezo"])
    piezo.pop("max_field")  # a reporting limit of the control claims, not physics
    if frequencies_only:
        piezo.pop("sensor_permittivity")
        if not piezo["sensor_stiffening"]:
            piezo.pop("e31")
            piezo.pop("eps33")
    return piezo


def damping_params(cfg=config):
    """The damping keys of the configured method."""
    from piezofgm.config import DAMPING_KEYS

    d = cfg["damping"]
    return {"method": d["method"], **{k: d[k] for k in DAMPING_KEYS[d["method"]]}}


def error_bound_params(cfg=config):
    """reduction.error_bound without the keys its kind ignores (paper: no fit margin)."""
    eb = dict(cfg["reduction"]["error_bound"])
    if eb["kind"] == "paper":
        eb.pop("margin")
    return eb


def modal_params(cfg=config):
    """The values of config a modal job uses (and nothing else, so that only their
    edits rerun it): the beam, the piezo layers, the damping, the load/output
    positions and the number of shape samples."""
    return dict(
        beam=beam_params(cfg),
        piezo=piezo_params(cfg),
        damping=damping_params(cfg),
        loads={k: cfg["loads"][k] for k in ("disturbance_position", "output_position")},
        modal={"shape_points": cfg["modal"]["shape_points"]},
    )


def thickness_synthesis_params(cfg):
    """The nominal design options of the thickness stage."""
    keys = ("effort_weight", "noise_weight", "backoff", "tolerance")
    return {"modes": cfg["reduction"]["modes"], **{k: cfg["control"][k] for k in keys}}


def thickness_response_params(cfg):
    """The response options of the thickness stage (its impulse is loads.impulse)."""
    keys = ("t_end", "dt", "w_min", "w_max", "w_points", "settling_band")
    return {
        **{k: cfg["simulation"][k] for k in keys},
        "impulse": cfg["loads"]["impulse"],
    }


def impulse_param(cfg):
    """The impulse param of a stage simulating the impulse: loads.impulse, or None
    with loads.impulse_match (the lqr stage computes the impulse, the closedloop
    and montecarlo stages read it from the lqr artifact)."""
    return cfg["loads"]["impulse"] if cfg["loads"]["impulse_match"] is None else None


def impulse_input(wildcards):
    """The lqr artifact a stage reads its impulse from, if loads.impulse_match is set."""
    if scope_config(wildcards)["loads"]["impulse_match"] is None:
        return []
    return [f"{wildcards.scope}/lqr/lqr_n{wildcards.n}.nc"]


def lqr_keys(cfg):
    """The lqr keys a design job uses: the weights R only when they are given, the
    common settling-time target only when the weights are matched."""
    lqr = cfg["lqr"]
    keys = ["selection", "Q", "q_scale", "observer"] + (
        ["R"] if lqr["selection"] == "given" else ["common_settling_time"]
    )
    return {k: lqr[k] for k in keys}


def physics_params(cfg):
    """The config sections a finite-element solve of a material sample uses: the
    piezo section without piezo.max_field (a limit of the claims only), the
    damping keys of the configured method, the load and output positions."""
    loads = {k: cfg["loads"][k] for k in ("disturbance_position", "output_position")}
    return {
        "beam": cfg["beam"],
        "piezo": piezo_params(cfg),
        "damping": damping_params(cfg),
        "loads": loads,
    }


def tables_outputs(scope, flagged):
    def item(path, caption):
        return captioned_item(path, caption, "Tables") if flagged else path

    return dict(
        comparison_csv=item(
            f"{scope}/tables/control_comparison.csv", "control_comparison"
        ),
        comparison_md=f"{scope}/tables/control_comparison.md",
        comparison_caption=f"{scope}/captions/control_comparison.rst",
        claims_csv=item(f"{scope}/tables/claims.csv", "claims"),
        claims_md=f"{scope}/tables/claims.md",
        claims_caption=f"{scope}/captions/claims.rst",
    )


_FEASIBLE = {}


def record_feasible(path):
    """Whether the synthesis record at ``path`` holds a controller; each version of
    the file (its modification time and size) is read once per Snakemake run,
    since the input functions that ask are called at every update of the DAG."""
    from piezofgm.studies.synthesis_records import is_feasible

    st = Path(path).stat()
    key = (str(path), st.st_mtime_ns, st.st_size)
    if key not in _FEASIBLE:
        _FEASIBLE[key] = is_feasible(path)  # reads the one variable asked for
    return _FEASIBLE[key]


def scope_feasible(scope):
    """Whether every design of a scope (its directory, or a job's wildcards) has a
    verified controller (the synthesis checkpoint's records; with
    control.on_infeasible: record one may have none)."""
    scope = getattr(scope, "scope", scope)
    for n in scope_n(scope):
        for kind in ("nominal", "robust"):
            path = Path(f"{scope}/synthesis/{kind}_n{n}.nc")
            if not path.exists() and workflow.remote_exec:
                # a job run on its own (cluster, sandbox) holds the records only
                # where the main process declared them (synthesis_records); the
                # checkpoint would rebuild the scope's designs inside the job
                continue
            if (
                not path.exists()
            ):  # wait for the checkpoint (the DAG is re-evaluated then)
                path = checkpoints.synthesis.get(scope=scope, kind=kind, n=n).output[0]
            # an existing record is read as it is, so that a dry run after an edit shows
            # every job downstream; the jobs that ask (tables, stability_boundary) depend
            # on the records, so that a rerun of the checkpoint plans them again
            if not record_feasible(path):
                return False
    return True


def tables_input(stage):
    """The artifacts of one stage for every n of the scope. A scope in which a
    design has no controller reads the synthesis records and the claims of the
    closed loops (those of the designs that have one: the closedloop stage
    leaves the others out), unless its impulse comes from the lqr stage, which
    needs every robust controller; none of the other stages."""

    def files(wc):
        if stage == "control_claims":
            matched = scope_config(wc)["loads"]["impulse_match"] is not None
            if matched and not scope_feasible(wc):
                return []
            return [f"{wc.scope}/claims/control_claims.csv"]
        if not scope_feasible(wc):
            return []
        if (
            stage == "margins_check"
        ):  # not read: the samples' check is part of a scope's results
            return [f"{wc.scope}/margins/check_n{n}.nc" for n in scope_n(wc.scope)]
        return [f"{wc.scope}/{stage}/{stage}_n{n}.nc" for n in scope_n(wc.scope)]

    return files


def scope_records(scope):
    """The synthesis artifacts (controllers or records) of every design of a scope."""
    return [
        f"{scope}/synthesis/{kind}_n{n}.nc"
        for n in scope_n(scope)
        for kind in ("nominal", "robust")
    ]


def synthesis_records(wc):
    """The synthesis artifacts of a scope, an input of its tables whether or not its
    designs have controllers: a job that depends on the synthesis checkpoint is
    planned again when the checkpoint rewrites an artifact, so that an edit which
    makes a design infeasible (or the reverse) takes effect in the same run. A
    scope without controllers has its tables made from these alone."""
    scope_feasible(wc)  # waits for the checkpoint where an artifact is missing
    return scope_records(wc.scope)
