"""Time the full reproduction, a no-op rerun and each rule (run on demand).

    python benchmarks/bench_pipeline.py [--cores 2] [--configfile extra.yaml] [--keep]

Copies the workflow (Snakefile, workflow/, config/, profiles/) into a
temporary directory, runs ``snakemake --cores N`` from scratch, then again
(nothing to do) and a dry run, and prints the wall-clock times with the
per-rule breakdown of the ``benchmark:`` files (results/benchmarks/<rule>/).
The job start-up cost (a Python process importing the library, as every
script job does) is measured separately. Results also go to
benchmarks/out/pipeline.json.

Targets (issue 5): full run < 60 s and no-op rerun < 3 s on 2 cores.
"""

from __future__ import annotations

import argparse
import collections
import csv
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("Snakefile", "workflow", "config", "profiles")


def copy_workflow(dest: Path) -> None:
    for name in SOURCES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, symlinks=False,
                            ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / name)


def timed(cmd: list[str], cwd: Path) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-4000:] + proc.stderr[-4000:])
        raise SystemExit(f"failed: {' '.join(cmd)}")
    return dt, proc


def per_rule(bench_dir: Path) -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = collections.defaultdict(
        lambda: {"jobs": 0, "total_s": 0.0, "max_s": 0.0, "max_rss_mb": 0.0}
    )
    for tsv in sorted(bench_dir.rglob("*.tsv")):
        rule = tsv.relative_to(bench_dir).parts[0]
        with open(tsv) as fh:
            row = next(csv.DictReader(fh, delimiter="\t"))
        s = float(row["s"])
        rss = float(row.get("max_rss") or 0) if row.get("max_rss") not in ("-", "NA") else 0.0
        r = out[rule]
        r["jobs"] += 1
        r["total_s"] += s
        r["max_s"] = max(r["max_s"], s)
        r["max_rss_mb"] = max(r["max_rss_mb"], rss)
    return dict(out)


def startup_cost(cwd: Path) -> dict[str, float]:
    """Seconds for a fresh Python to import what a script job imports."""
    probes = {
        "python": "pass",
        "snakemake.script": "import snakemake.script",
        "piezofgm.modal": "import piezofgm.modal",
        "piezofgm.synthesis": "import piezofgm.synthesis",
        "matplotlib.pyplot": "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot",
        "xarray+netCDF4": "import xarray, netCDF4",
    }
    out = {}
    for name, code in probes.items():
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True)
            times.append(time.perf_counter() - t0)
        out[name] = min(times)
    return out


def release(work: Path, keep: bool) -> None:
    """Remove the run directory, or say where it was kept."""
    if keep:
        print(f"\nrun directory kept: {work}")
    else:
        shutil.rmtree(work, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--configfile", default=None)
    ap.add_argument("--keep", action="store_true", help="keep the run directory")
    args = ap.parse_args()

    work = Path(tempfile.mkdtemp(prefix="piezofgm-bench-"))
    copy_workflow(work)
    smk = [sys.executable, "-m", "snakemake", "--cores", str(args.cores)]
    if args.configfile:
        smk += ["--configfile", str(Path(args.configfile).resolve())]

    full, _ = timed(smk, work)
    noop, proc = timed(smk, work)
    dry, _ = timed(smk + ["-n"], work)
    assert "Nothing to be done" in proc.stdout + proc.stderr, "the rerun was not a no-op"
    rules = per_rule(work / "results" / "benchmarks")
    startup = startup_cost(work)

    print(f"full run ({args.cores} cores): {full:6.1f} s   (target < 60 s)")
    print(f"no-op rerun:          {noop:6.2f} s   (target < 3 s)")
    print(f"dry run:              {dry:6.2f} s")
    print()
    print(f"{'rule':<24}{'jobs':>5}{'total s':>10}{'max s':>9}{'max RSS MB':>12}")
    for rule, r in sorted(rules.items(), key=lambda kv: -kv[1]["total_s"]):
        print(f"{rule:<24}{r['jobs']:>5d}{r['total_s']:>10.2f}{r['max_s']:>9.2f}{r['max_rss_mb']:>12.0f}")
    total_jobs = sum(r["jobs"] for r in rules.values())
    total_s = sum(r["total_s"] for r in rules.values())
    print(f"{'all rules':<24}{total_jobs:>5d}{total_s:>10.2f}")
    print()
    print("start-up of a fresh Python process (min of 3):")
    for name, s in startup.items():
        print(f"  import {name:<20} {s:6.2f} s")

    out = ROOT / "benchmarks" / "out"
    out.mkdir(exist_ok=True)
    (out / "pipeline.json").write_text(
        json.dumps(
            {
                "cores": args.cores,
                "full_s": full,
                "noop_s": noop,
                "dry_run_s": dry,
                "rules": rules,
                "startup_s": startup,
                "python": platform.python_version(),
                "cpu_count": os.cpu_count(),
            },
            indent=2,
        )
        + "\n"
    )
    release(work, args.keep)


if __name__ == "__main__":
    main()
