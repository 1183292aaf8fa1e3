"""One function per pipeline stage: typed inputs in, an xarray Dataset (or a typed result) out.

The workflow scripts only read a stage's inputs, call its function here and
write what it returns (:mod:`piezofgm.io.artifacts`); the functions know
nothing of Snakemake or of file paths, so a library user runs a stage, or
tests it, directly. The names of the variables that pass between stages are
in :mod:`piezofgm.io.names`.

Modules
-------
materials           E(z), rho(z) profiles and section constants
modal               the FE modal database of one n, and the sweep of frequencies over n
table1              the paper's Table 1 next to the computed frequencies
reduction           full and reduced models, the uncertain LFT model, the truncation weight e(s)
synthesis           nominal and robust H-infinity controllers with their acceptance checks
synthesis_records   whether a synthesis artifact holds a controller, and the record of one without
closedloop          open- and closed-loop impulse and frequency responses
thickness           Fig. 5: the nominal controller designed for several piezo-layer thicknesses
lqr                 LQR/LQG designs matched to the robust controller
montecarlo          Monte Carlo robustness of the closed loops
margins             structured-singular-value stability margins
margins_check       the Monte Carlo samples checked against the guaranteed margins
claims              the claims fragment of the control stages
tables              the controller comparison and the claims table
figures_modal       Figs. 1-4 (beam, frequencies, mode shapes, uncontrolled responses)
figures_control     Figs. 5-7 and 9 (controllers on the reduced/full model, truncation bound)
figures_robustness  Figs. 8, 10-12 (Monte Carlo envelopes, voltages, robust vs LQR)
captions            the values a figure's or table's caption quotes, from its artifacts
scenarios           the scenarios of a configuration (named, grids, defaults) and their configs
checks              the pipeline-only configuration rules (the control stages need the layers)
summary             a summary of a finished run
assumptions         the assumption map (the claims of every scenario) and the best scenario
stability           the damping of the higher modes below which a controller loses stability
findings            tables/findings.md: where each finding of the paper holds, from the run's tables

The entry points are imported lazily (``from piezofgm.studies import
modal_database``), so importing one stage module does not load the others.
"""

from __future__ import annotations

_LAZY = {
    "material_profiles": "materials",
    "modal_database": "modal",
    "frequency_sweep": "modal",
    "table1_rows": "table1",
    "read_paper_table": "table1",
    "reduce": "reduction",
    "synthesize": "synthesis",
    "infeasible_record": "synthesis_records",
    "is_feasible": "synthesis_records",
    "closed_loop_responses": "closedloop",
    "thickness_comparison": "thickness",
    "compare_lqr": "lqr",
    "match_weights": "lqr",
    "monte_carlo": "montecarlo",
    "stability_margins": "margins",
    "check_samples": "margins_check",
    "control_claims": "claims",
    "control_comparison": "tables",
    "claims_table": "tables",
    "check_pipeline_config": "checks",
    "run_summary": "summary",
    "modal_figure": "figures_modal",
    "control_figure": "figures_control",
    "robustness_figure": "figures_robustness",
    "caption_values": "captions",
    "assumption_map": "assumptions",
    "findings_markdown": "findings",
    "stability_boundary": "stability",
    "expand_scenarios": "scenarios",
    "scenario_config": "scenarios",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
