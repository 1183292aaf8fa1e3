"""Time the start-up of every stage job: a fresh Python running the script's imports (issue 21, target 1).

    python benchmarks/bench_startup.py [--repeat 3]

For each stage script of ``workflow/scripts`` (the helpers left out) a fresh
interpreter runs ``import snakemake.script`` (what the ``script:`` directive
loads) and the script's module-level import statements, as a job does before
the script's ``main``; the time is the minimum of ``--repeat`` runs of the
whole process. It also records which of python-control, scipy.signal,
matplotlib.pyplot and cvxpy the imports loaded, and prints a Markdown table
with the targets: at most 0.8 s per stage script, 1.6 s for the synthesis
script (cvxpy). Baselines: ``python`` (an empty interpreter),
``snakemake.script`` alone, and with ``xarray`` (which every stage that
reads or writes an artifact loads).

The load average is printed with the table: on a shared machine the times
are not those of an idle one. Results also go to ``benchmarks/out/startup.md``
and ``benchmarks/out/startup.json``.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "workflow" / "scripts"
#: Workflow scripts that are helpers, not jobs.
HELPERS = {"pipeline_io", "captions", "archive"}
WATCHED = ("control", "scipy.signal", "matplotlib.pyplot", "cvxpy")
#: Start-up targets (s): the synthesis script may load cvxpy.
TARGET, TARGET_SYNTHESIS = 0.8, 1.6
#: Probes without a target: an empty interpreter, snakemake.script, and with xarray (every artifact's reader).
BASELINES = ("python", "snakemake.script", "xarray")


def script_imports(path: Path) -> str:
    """The module-level import statements of a script (``__future__`` left out)."""
    tree = ast.parse(path.read_text())
    return "\n".join(ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))
                     and not (isinstance(n, ast.ImportFrom) and n.module == "__future__"))


def probes() -> dict[str, str]:
    out = {"python": "pass", "snakemake.script": "import snakemake.script",
           "xarray": "import snakemake.script\nimport xarray"}
    for path in sorted(SCRIPTS.glob("*.py")):
        if path.stem not in HELPERS:
            out[path.stem] = "\n".join(["import sys", f"sys.path.insert(0, {str(SCRIPTS)!r})",
                                        "import snakemake.script", script_imports(path)])
    return out


def measure(code: str, repeat: int) -> tuple[float, list[str]]:
    """Minimum wall time of a fresh interpreter running ``code``, and the watched modules it loaded."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    report = f"\nimport json\nprint(json.dumps(sorted(set(sys.modules) & set({WATCHED!r}))))"
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], capture_output=True, env=env, check=True)
        times.append(time.perf_counter() - t0)
    run = subprocess.run([sys.executable, "-c", "import sys\n" + code + report], capture_output=True, text=True,
                         env=env, check=True)
    return min(times), json.loads(run.stdout.strip().splitlines()[-1])


def git_revision() -> str:
    run = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True).stdout.strip()
    return run.stdout.strip() + (" (with uncommitted changes)" if dirty else "")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    load_before = os.getloadavg()
    rows = []
    for name, code in probes().items():
        seconds, loaded = measure(code, args.repeat)
        target = TARGET_SYNTHESIS if name == "synthesis" else TARGET if name not in BASELINES \
            else None
        rows.append({"script": name, "seconds": round(seconds, 3), "loaded": loaded, "target": target,
                     "within": None if target is None else seconds <= target})
    load_after = os.getloadavg()
    head = (f"Start-up of the stage jobs, min of {args.repeat} fresh interpreters; commit {git_revision()}, "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.python_version()} on "
            f"{platform.machine()} ({os.cpu_count()} cores), load average {load_before[0]:.2f} before, "
            f"{load_after[0]:.2f} after.")
    lines = [head, "", "| script | start-up (s) | target (s) | within | heavy modules loaded |",
             "| --- | ---: | ---: | --- | --- |"]
    for r in rows:
        target = "" if r["target"] is None else f"{r['target']:.1f}"
        within = "" if r["within"] is None else ("yes" if r["within"] else "**no**")
        lines.append(f"| {r['script']} | {r['seconds']:.2f} | {target} | {within} | {', '.join(r['loaded'])} |")
    text = "\n".join(lines) + "\n"
    print(text)
    out = ROOT / "benchmarks" / "out"
    out.mkdir(parents=True, exist_ok=True)
    (out / "startup.md").write_text(text)
    (out / "startup.json").write_text(json.dumps({"load_average": [load_before, load_after], "rows": rows},
                                                 indent=2) + "\n")


if __name__ == "__main__":
    main()
