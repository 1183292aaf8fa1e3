"""Light jobs: a stage module imports only the heavy packages its stage uses.

Each pipeline job is a fresh Python process, so every package a stage module
imports at load time is paid once per job (python-control about 1.2 s with
scipy.signal and matplotlib, cvxpy 0.9 s, matplotlib 0.5 s, scipy.linalg
0.3 s on an idle machine). The tables say which of them a stage may load;
anything else must be imported inside the function that needs it.

Two levels are held: the stage modules of :mod:`piezofgm.studies`, and every
stage script of ``workflow/scripts`` (a fresh interpreter runs the script's
module-level imports, as Snakemake runs them before the script's ``main``),
and, for the control stages, their study functions run on a small case.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("control", "cvxpy", "matplotlib", "scipy", "slycot")

#: Heavy packages each stage module may load when imported.
ALLOWED = {
    "modal": set(),  # scipy is imported by the eigen solve, when it runs
    "table1": set(),
    "materials": set(),
    "tables": set(),
    "findings": set(),
    "claims": set(),
    "margins_check": set(),
    "synthesis_records": set(),
    "figures_modal": {"matplotlib"},
    "figures_control": {"matplotlib"},
    "figures_robustness": {"matplotlib"},
    "reduction": {"scipy"},  # the e(s) fit (scipy.optimize)
    "closedloop": set(),
    "stability": {"scipy"},  # scipy.linalg, with the LQG controllers it reads
    "lqr": {"scipy"},
    "montecarlo": {"scipy"},
    "margins": {"scipy"},
    "synthesis": {"cvxpy", "scipy"},
    "thickness": {"cvxpy", "scipy"},
}


@pytest.mark.parametrize("stage", sorted(ALLOWED))
def test_a_stage_module_loads_only_what_its_stage_uses(stage):
    code = (f"import sys, json, piezofgm.studies.{stage}; "
            f"print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    loaded = set(json.loads(out))
    assert loaded <= ALLOWED[stage], f"piezofgm.studies.{stage} loads {sorted(loaded - ALLOWED[stage])}"


def test_the_beam_data_types_import_without_scipy():
    code = ("import sys, piezofgm.beam.modal, piezofgm.beam.piezo, piezofgm.beam.eigen; "
            "print(any(m.split('.')[0] == 'scipy' for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


# --------------------------------------------------------------------------------------
# the stage scripts
# --------------------------------------------------------------------------------------

SCRIPTS = Path(__file__).resolve().parents[1] / "workflow" / "scripts"

#: Modules of workflow/scripts that are no stage: the helpers the scripts import, and the
#: archive command.
HELPERS = {"pipeline_io", "captions", "archive"}

#: The modules a stage script may find loaded after its imports: python-control and
#: scipy.signal never; matplotlib.pyplot only where the script draws a figure; cvxpy only
#: where it designs H-infinity controllers.
WATCHED = ("control", "scipy.signal", "matplotlib.pyplot", "cvxpy")
DRAW = {"matplotlib.pyplot"}
SCRIPT_ALLOWED = {
    "assumptions": DRAW,
    "closedloop": set(),
    "control_claims": set(),
    "figures_best": DRAW,
    "figures_control": DRAW,
    "figures_modal": DRAW,
    "figures_robustness": DRAW,
    "findings": set(),
    "lqr": set(),
    "margins": set(),
    "margins_check": set(),
    "materials": set(),
    "modal": set(),
    "montecarlo": set(),
    "reduction": set(),
    "stability": set(),
    "stability_boundary": DRAW,
    "sweep": set(),
    "synthesis": {"cvxpy"},
    "table1": set(),
    "tables": set(),
    "thickness": {"cvxpy"},  # it designs a nominal controller per thickness
}


def script_imports(path: Path) -> str:
    """The module-level import statements of a script, as source (``__future__`` left out)."""
    tree = ast.parse(path.read_text())
    return "\n".join(ast.unparse(node) for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))
                     and not (isinstance(node, ast.ImportFrom) and node.module == "__future__"))


def loaded_after(source: str) -> set[str]:
    """The watched modules a fresh interpreter holds after running ``source`` (scripts on sys.path)."""
    code = (f"import sys\nsys.path.insert(0, {str(SCRIPTS)!r})\nimport snakemake.script\n{source}\n"
            f"import json\nprint(json.dumps(sorted(set(sys.modules) & set({WATCHED!r}))))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return set(json.loads(run.stdout.strip().splitlines()[-1]))


def test_every_stage_script_has_its_list():
    stages = {p.stem for p in SCRIPTS.glob("*.py")} - HELPERS
    assert stages == set(SCRIPT_ALLOWED), (f"scripts without a list: {sorted(stages - set(SCRIPT_ALLOWED))}; "
                                           f"lists without a script: {sorted(set(SCRIPT_ALLOWED) - stages)}")


@pytest.mark.parametrize("script", sorted(SCRIPT_ALLOWED))
def test_a_stage_script_loads_only_its_heavy_modules(script):
    source = script_imports(SCRIPTS / f"{script}.py")
    assert "import" in source
    loaded = loaded_after(source)
    assert loaded <= SCRIPT_ALLOWED[script], (f"workflow/scripts/{script}.py loads "
                                              f"{sorted(loaded - SCRIPT_ALLOWED[script])} at its imports")


def test_the_check_sees_python_control():
    # the check can fail: building the public StateSpace loads python-control
    assert "control" in loaded_after("from piezofgm.beam.modal import ModalData\n"
                                     "from piezofgm.models.statespace import modal_state_space\n"
                                     "modal_state_space(ModalData([1.0], [0.1], [1.0], [1.0], [1.0], [1.0]))")


# --------------------------------------------------------------------------------------
# the control stages, when they run
# --------------------------------------------------------------------------------------

#: The reduction and control stages' study functions on a small case, reading the artifacts the way the
#: stage scripts read them (datasets, matrices), each in the order of the pipeline.
CONTROL_CHAIN = """
import sys, json
import numpy as np, xarray as xr
from piezofgm.beam.modal import ModalResult
from piezofgm.io.names import Synthesis
from piezofgm.models.statespace import matrices_from_dataset
from piezofgm.synthesis.lqr import controller_matrices_from_dataset
from piezofgm.studies.reduction import reduce
from piezofgm.studies.synthesis import synthesize
from piezofgm.studies.closedloop import closed_loop_responses
from piezofgm.studies.lqr import compare_lqr
from piezofgm.studies.stability import stability_boundary
from piezofgm.studies.margins import stability_margins
from piezofgm.studies.montecarlo import monte_carlo

modal_ds, reduction = xr.load_dataset(sys.argv[1]), json.loads(sys.argv[2])
modal = ModalResult.from_dataset(modal_ds)
unc = {"frequency": 0.01, "damping": 0.01}
red = reduce(modal_ds, modes=2, uncertainty={**reduction["uncertainty"], **unc}, error_bound=reduction["error_bound"])
synth = {"modes": 2, "effort_weight": 1e-7, "noise_weight": 1e-3, "backoff": 1.02, "tolerance": 0.02,
         "robust": {"multiplier": "scalar", "beta_points": 5, "samples": 10}, "uncertainty": unc}
K = {k: synthesize(k, modal, red if k == "robust" else None, synth) for k in ("nominal", "robust")}
sim = {"t_end": 1.0, "dt": 0.01, "w_min": 0.1, "w_max": 1000.0, "settling_band": 0.02}
closed_loop_responses(modal_ds, K, modes=2, w_points=50, impulse=1.0, **sim)
lqr = compare_lqr(modal, matrices_from_dataset(K["robust"], Synthesis.CONTROLLER),
                  {"lqr": {"selection": "given", "R": [1e-4], "Q": "modal_energy", "q_scale": 1.0,
                           "observer": {"process_noise": 1.0, "sensor_noise": 1e-6}},
                   "simulation": sim, "modes": 2, "impulse": 1.0})
stability_boundary(modal_ds, K["nominal"], K["robust"], lqr, modes=2, effort_weight=1e-7)
controllers = {k: matrices_from_dataset(K[k], Synthesis.CONTROLLER) for k in K}
controllers.update(controller_matrices_from_dataset(lqr))
# the margins of a state feedback and of an output feedback (zero gains: the damped open loop, whose
# margin is certified quickly), both given as arrays
stability_margins(modal, red, {"zero_state_feedback": np.zeros(4), "zero_output_feedback": ([], [], [], [[0.0]])},
                  {"margin": {"grid_points": 15, "epsilon": 0.0, "search_samples": 10}, "seed": 1, "modes": 2,
                   "w_min": 0.1, "w_max": 1000.0})
monte_carlo(modal, {"open_loop": None, **controllers},
            {"montecarlo": {"samples": 4, "seed": 7, "confidence": 0.95, "material_samples": 0,
                            "material": {}, "material_damping": "coefficients"},
             "simulation": sim, "reduction": {"modes": 2, "uncertainty": unc}, "impulse": 1.0,
             "physics": {"beam": {"elements": 4}}})
print(json.dumps(sorted(set(sys.modules) & {"control", "scipy.signal", "matplotlib.pyplot"})))
"""


@pytest.mark.slow
def test_the_reduction_and_control_stages_run_without_python_control(tmp_path):
    import piezofgm
    from piezofgm.studies.modal import modal_database

    cfg = piezofgm.default_config()["reduction"]
    modal_database({"beam": {"elements": 4}}, 2.0).to_netcdf(tmp_path / "modal.nc")
    run = subprocess.run([sys.executable, "-c", CONTROL_CHAIN, str(tmp_path / "modal.nc"), json.dumps(cfg)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-3000:]
    assert json.loads(run.stdout.strip().splitlines()[-1]) == []
