"""Light jobs: a stage module imports only the heavy packages its stage uses.

Each pipeline job is a fresh Python process, so every package a stage module
imports at load time is paid once per job (python-control about 1.2 s with
scipy.signal and matplotlib, cvxpy 0.9 s, matplotlib 0.5 s, scipy.linalg
0.3 s on an idle machine). The table says which of them a stage may load;
anything else must be imported inside the function that needs it.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("control", "cvxpy", "matplotlib", "scipy", "slycot")

#: Heavy packages each stage module may load when imported.
ALLOWED = {
    "modal": set(),  # scipy is imported by the eigen solve, when it runs
    "table1": set(),
    "materials": set(),
    "tables": set(),
    "claims": set(),
    "margins_check": set(),
    "synthesis_records": set(),
    "figures_modal": {"matplotlib"},
    "figures_control": {"matplotlib"},
    "figures_robustness": {"matplotlib"},
    "reduction": {"control", "matplotlib", "scipy"},  # python-control loads the other two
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
