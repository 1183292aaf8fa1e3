"""A change of beam.elements reruns the modal stage and what depends on it, and only that.

The modal stages (materials, modal, sweep, table1, figures 1-4) of a tiny
case are built in a temporary copy of the workflow; then beam.elements is
changed and ``snakemake -n`` must plan exactly the jobs that read the mesh
(every modal artifact, the sweep) and their consumers (Table 1, Figs. 2-4),
and neither the materials stage nor Fig. 1, which do not depend on the mesh.
"""

from __future__ import annotations

import collections
import copy
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.pipeline

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("Snakefile", "workflow", "config", "profiles")
TINY = {
    "modal": {"n_values": [0.0, 2.0], "shape_points": 41},
    "table1": {"n_values": [0.0]},
    "sweep": {"points": 3},
    "simulation": {"t_end": 10.0, "dt": 0.05, "w_points": 200},
    "control": {"n_values": [2.0], "n_reference": 2.0},
    "figures": {"dpi": 40, "fig3_n": 2.0, "fig4_n": [2.0], "fig8_n": [2.0], "fig10_n": [2.0]},
}
TARGETS = [
    "results/materials/materials.nc",
    "results/modal/modal_n0.nc",
    "results/modal/modal_n2.nc",
    "results/modal/sweep.nc",
    "results/tables/table1.csv",
    "results/figures/fig01.png",
    "results/figures/fig02.png",
    "results/figures/fig03.png",
    "results/figures/fig04.png",
]
_STATS = re.compile(r"^Job stats:\s*\n.*?\n-+\s+-+\s*\n(?P<rows>.*?)^total\s+\d+", re.M | re.S)


def merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def snakemake(workdir: Path, *args: str) -> str:
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    proc = subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=workdir, env=env,
                          capture_output=True, text=True, timeout=600)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, "\n".join(out.splitlines()[-60:])
    return out


def planned(workdir: Path) -> collections.Counter:
    out = snakemake(workdir, "-n", "--cores", "1", *TARGETS)
    if "Nothing to be done" in out:
        return collections.Counter()
    m = _STATS.search(out)
    assert m, out
    jobs = collections.Counter()
    for line in m["rows"].strip().splitlines():
        name, count = line.split()
        jobs[name] = int(count)
    return jobs


def test_beam_elements_change_reruns_exactly_the_modal_stage_and_its_consumers(tmp_path):
    wd = tmp_path / "wf"
    wd.mkdir()
    for name in SOURCES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, wd / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, wd / name)
    cfg_path = wd / "config" / "config.yaml"
    cfg = merge(yaml.safe_load(cfg_path.read_text()), TINY)
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    snakemake(wd, "--cores", "2", *TARGETS)
    assert planned(wd) == collections.Counter()  # up to date

    cfg["beam"]["elements"] = cfg["beam"]["elements"] + 2
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    jobs = planned(wd)
    assert jobs == collections.Counter(
        {"modal": 2, "sweep": 1, "table1": 1, "figure_fig02": 1, "figure_fig03": 1, "figure_fig04": 1}
    )
