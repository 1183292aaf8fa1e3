"""Time the full reproduction, a no-op rerun, each rule, the critical path and the job start-up.

    python benchmarks/bench_pipeline.py [--cores 2] [--configfile extra.yaml] [--target paper]
                                        [--label NAME] [--readme] [--keep]

Copies the workflow (Snakefile, workflow/, config/, profiles/) into a
temporary directory, runs ``snakemake --cores N`` from scratch, then three
times again (nothing to do: the first rerun after a run can be slower than
the next ones) and a dry run, and prints

* the wall-clock times of these runs;
* the job time per rule, from the ``benchmark:`` files
  (results/benchmarks/<rule>/... for the paper case, "<rule> (scenarios)"
  for the jobs of every scenario, results/scenarios/<name>/benchmarks/...),
  with the start-up cost of its jobs;
* the critical path: the longest chain of dependent jobs by job time (the
  jobs and their dependencies from a forced dry run, ``snakemake -n
  --forceall``: a job depends on the jobs producing its inputs). No schedule
  on any number of cores finishes before it;
* the start-up of a job: a fresh Python importing what the job's script
  imports (the script's own import lines, plus ``snakemake.script``, which
  the ``script:`` directive loads), min of 3, per workflow script.

Results also go to benchmarks/out/pipeline.json (pipeline_<label>.json with
``--label``). With ``--readme`` the tables are written as Markdown into
benchmarks/README.md, in the section of the label between the markers
``<!-- bench_pipeline LABEL begin -->`` and ``<!-- ... end -->`` (appended
under "Latest measurements" if the label has none yet), with the date, the
machine, the load average and the commit.

Targets (issue 12): full run <= 60 s and no-op rerun <= 2 s on 2 idle cores.
"""

from __future__ import annotations

import argparse
import collections
import csv
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("Snakefile", "workflow", "config", "profiles")
#: Workflow scripts that are helpers, not jobs.
HELPERS = ("pipeline_io.py", "captions.py", "archive.py")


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


def bench_seconds(tsv: Path) -> tuple[float, float]:
    """Job time (s) and max RSS (MB) of one ``benchmark:`` file."""
    with open(tsv) as fh:
        row = next(csv.DictReader(fh, delimiter="\t"))
    rss = row.get("max_rss")
    return float(row["s"]), (float(rss) if rss not in (None, "", "-", "NA") else 0.0)


def dry_run_jobs(text: str) -> list[dict]:
    """The jobs of a dry run's listing: rule, inputs, outputs, benchmark file."""
    jobs = []
    for block in re.split(r"\n(?=(?:local)?(?:rule|checkpoint) \S+:\n)", "\n" + text):
        m = re.match(r"\n?(?:local)?(?:rule|checkpoint) (\S+):\n", block)
        if not m:
            continue
        job = {"rule": m.group(1), "input": [], "output": [], "benchmark": None}
        for key in ("input", "output", "benchmark"):
            f = re.search(rf"^\s+{key}: (.*)$", block, re.M)
            if f:
                files = [x.strip() for x in f.group(1).split(",") if x.strip()]
                job[key] = files[0] if key == "benchmark" else files
        jobs.append(job)
    return jobs


def critical_path(jobs: list[dict], seconds: dict[str, float]) -> tuple[float, list[dict]]:
    """Longest chain of dependent jobs by job time (``seconds`` by benchmark file)."""
    producer = {f: i for i, j in enumerate(jobs) for f in j["output"]}
    deps = [{producer[f] for f in j["input"] if f in producer} for j in jobs]
    cost = [seconds.get(j["benchmark"], 0.0) for j in jobs]
    best: dict[int, tuple[float, int | None]] = {}

    def finish(i: int) -> float:  # memoised longest path ending at job i
        if i not in best:
            prev = max(deps[i], key=finish, default=None)
            best[i] = (cost[i] + (finish(prev) if prev is not None else 0.0), prev)
        return best[i][0]

    sys.setrecursionlimit(max(1000, 4 * len(jobs)))
    end = max(range(len(jobs)), key=finish)
    chain, i = [], end
    while i is not None:
        chain.append({"rule": jobs[i]["rule"], "benchmark": jobs[i]["benchmark"], "s": cost[i]})
        i = best[i][1]
    return best[end][0], chain[::-1]


def rule_scripts(cwd: Path) -> dict[str, str]:
    """Script of each rule (the workflow loaded through snakemake's API; {} if that fails)."""
    code = (
        "import json\nfrom pathlib import Path\n"
        "from snakemake.api import SnakemakeApi\n"
        "from snakemake.settings.types import ConfigSettings, ResourceSettings, StorageSettings\n"
        "with SnakemakeApi() as api:\n"
        "    wf = api.workflow(resource_settings=ResourceSettings(), config_settings=ConfigSettings(),\n"
        "                      storage_settings=StorageSettings(), snakefile=Path('Snakefile'), workdir=Path('.'))\n"
        "    print(json.dumps({r.name: Path(r.script).name for r in wf._workflow.rules if r.script}))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True)
    try:
        return json.loads(proc.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {}


def startup_cost(cwd: Path) -> dict[str, float]:
    """Seconds for a fresh Python to import what each workflow script imports (min of 3)."""
    scripts = cwd / "workflow" / "scripts"
    probes = {"python": "pass", "snakemake.script": "import snakemake.script"}
    for path in sorted(scripts.glob("*.py")):
        if path.name in HELPERS:
            continue
        lines = [ln for ln in path.read_text().splitlines()
                 if re.match(r"^(from|import) ", ln) and "__future__" not in ln]
        probes[path.name] = "\n".join(["import sys", f"sys.path.insert(0, {str(scripts)!r})",
                                        "import snakemake.script", *lines])
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = {}
    for name, code in probes.items():
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, env=env)
            times.append(time.perf_counter() - t0)
        out[name] = min(times)
    return out


def per_rule(jobs: list[dict], seconds: dict[str, tuple[float, float]], scripts: dict[str, str],
             startup: dict[str, float]) -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = collections.defaultdict(
        lambda: {"jobs": 0, "total_s": 0.0, "max_s": 0.0, "max_rss_mb": 0.0, "startup_s": 0.0}
    )
    for job in jobs:
        if job["benchmark"] not in seconds:
            continue
        s, rss = seconds[job["benchmark"]]
        scenario = job["benchmark"].startswith("results/scenarios/")
        r = out[job["rule"] + (" (scenarios)" if scenario else "")]
        r["jobs"] += 1
        r["total_s"] += s
        r["max_s"] = max(r["max_s"], s)
        r["max_rss_mb"] = max(r["max_rss_mb"], rss)
        r["startup_s"] += startup.get(scripts.get(job["rule"], ""), 0.0)
    return dict(out)


def release(work: Path, keep: bool) -> None:
    """Remove the run directory, or say where it was kept."""
    if keep:
        print(f"\nrun directory kept: {work}")
    else:
        shutil.rmtree(work, ignore_errors=True)


def git_revision() -> str:
    """The commit of the sources measured (``+dirty`` with uncommitted changes), or ``unknown``."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                                capture_output=True, text=True, check=True).stdout.splitlines()
        dirty = [line for line in status if not line.endswith("benchmarks/README.md")]  # its own output
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return rev + ("+dirty" if dirty else "")


def markdown_section(res: dict) -> str:
    """The Markdown of one measurement: what was run, where and when, the wall times, the job
    time per rule, the critical path and the start-up of the jobs."""
    what = " ".join(["snakemake --cores", str(res["cores"]), *res["targets"]]
                    + (["--configfile", res["configfile"]] if res["configfile"] else []))
    lines = [f"`{what}` from scratch in a temporary copy of the workflow, measured {res['date']} at "
             f"{res['commit']} on {res['machine']} ({res['cpu_count']} CPUs, Python {res['python']}; "
             f"load average {res['load_average_before_after'][0]:.2f} before, "
             f"{res['load_average_before_after'][1]:.2f} after):",
             "",
             "| run | wall time s |", "|---|---|",
             f"| from scratch ({res['jobs']} jobs) | {res['full_s']:.1f} |",
             f"| no-op rerun (then) | {res['noop_runs_s'][0]:.2f} ({res['noop_runs_s'][1]:.2f}, "
             f"{res['noop_runs_s'][2]:.2f}) |",
             f"| dry run | {res['dry_run_s']:.2f} |",
             "",
             "| rule | jobs | job time s | max s | of it start-up s | max RSS MB |", "|---|---|---|---|---|---|"]
    for rule, r in sorted(res["rules"].items(), key=lambda kv: -kv[1]["total_s"]):
        lines.append(f"| {rule} | {r['jobs']} | {r['total_s']:.1f} | {r['max_s']:.1f} | {r['startup_s']:.1f} "
                     f"| {r['max_rss_mb']:.0f} |")
    tot = (sum(r["jobs"] for r in res["rules"].values()), sum(r["total_s"] for r in res["rules"].values()),
           sum(r["startup_s"] for r in res["rules"].values()))
    lines += [f"| all rules | {tot[0]} | {tot[1]:.1f} | | {tot[2]:.1f} | |", "",
              f"Critical path: {res['critical_path_s']:.1f} s of job time over {len(res['critical_path'])} jobs "
              "(" + ", ".join(f"{c['rule']} {c['s']:.1f} s" for c in res["critical_path"]) + ")."]
    return "\n".join(lines) + "\n"


def replace_section(text: str, label: str, section: str, anchor: str = "### Latest measurements") -> str:
    """``text`` with the section of ``label`` (between its markers) replaced by ``section``; a new
    section goes at the end of the block that starts at ``anchor`` (before the next ``## `` heading).

    >>> t = "# B\\n### Latest measurements\\nintro\\n## Next\\n"
    >>> t2 = replace_section(t, "paper", "one\\n")
    >>> t2.count("one"), t2.index("one") < t2.index("## Next")
    (1, True)
    >>> replace_section(t2, "paper", "two\\n").count("one"), replace_section(t2, "paper", "two\\n").count("two")
    (0, 1)
    """
    begin, end = f"<!-- bench_pipeline {label} begin -->", f"<!-- bench_pipeline {label} end -->"
    block = f"{begin}\n{section}{end}\n"
    if begin in text and end in text:
        a, b = text.index(begin), text.index(end) + len(end) + 1
        return text[:a] + block + text[b:]
    if anchor not in text:
        return text.rstrip("\n") + "\n\n" + anchor + "\n\n" + block
    start = text.index(anchor) + len(anchor)
    nxt = text.find("\n## ", start)
    at = len(text) if nxt < 0 else nxt + 1
    return text[:at].rstrip("\n") + "\n\n" + block + "\n" + text[at:]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--configfile", default=None)
    ap.add_argument("--target", action="append", default=[], help="a target rule or file (repeatable)")
    ap.add_argument("--label", default=None, help="name of the measurement (output file, README section)")
    ap.add_argument("--readme", action="store_true", help="write the tables into benchmarks/README.md")
    ap.add_argument("--keep", action="store_true", help="keep the run directory")
    args = ap.parse_args()
    label = args.label or ("_".join(args.target) or "default")

    work = Path(tempfile.mkdtemp(prefix="piezofgm-bench-"))
    copy_workflow(work)
    smk = [sys.executable, "-m", "snakemake", "--cores", str(args.cores), *args.target]
    if args.configfile:
        smk += ["--configfile", str(Path(args.configfile).resolve())]

    load = os.getloadavg()
    full, _ = timed(smk, work)
    noops = []
    for _ in range(3):
        noop, proc = timed(smk, work)
        assert "Nothing to be done" in proc.stdout + proc.stderr, "the rerun was not a no-op"
        noops.append(noop)
    dry, _ = timed(smk + ["-n"], work)
    _, listing = timed(smk + ["-n", "--forceall"], work)
    jobs = dry_run_jobs(listing.stdout + listing.stderr)
    seconds = {str(t.relative_to(work)): bench_seconds(t)
               for t in (work / "results").rglob("*.tsv") if "benchmarks" in t.relative_to(work).parts}
    startup = startup_cost(work)
    scripts = rule_scripts(work)
    rules = per_rule(jobs, seconds, scripts, startup)
    path_s, chain = critical_path(jobs, {k: v[0] for k, v in seconds.items()})
    load_after = os.getloadavg()

    print(f"load average (1 min) before / after: {load[0]:.2f} / {load_after[0]:.2f} "
          f"on {os.cpu_count()} CPUs")
    print(f"full run ({args.cores} cores): {full:6.1f} s   (target <= 60 s)")
    print(f"no-op rerun:          {noops[0]:6.2f} s   (target <= 2 s; then {noops[1]:.2f} s, {noops[2]:.2f} s)")
    print(f"dry run:              {dry:6.2f} s")
    print()
    print(f"{'rule':<24}{'jobs':>5}{'total s':>10}{'max s':>9}{'start-up s':>12}{'max RSS MB':>12}")
    for rule, r in sorted(rules.items(), key=lambda kv: -kv[1]["total_s"]):
        print(f"{rule:<24}{r['jobs']:>5d}{r['total_s']:>10.2f}{r['max_s']:>9.2f}"
              f"{r['startup_s']:>12.2f}{r['max_rss_mb']:>12.0f}")
    total_jobs = sum(r["jobs"] for r in rules.values())
    total_s = sum(r["total_s"] for r in rules.values())
    total_up = sum(r["startup_s"] for r in rules.values())
    print(f"{'all rules':<24}{total_jobs:>5d}{total_s:>10.2f}{'':>9}{total_up:>12.2f}")
    print()
    print(f"critical path: {path_s:.1f} s of job time over {len(chain)} jobs")
    for step in chain:
        print(f"  {step['s']:7.2f} s  {step['rule']:<20} {step['benchmark']}")
    print()
    print("start-up of a job: a fresh Python importing what the script imports (min of 3):")
    for name, s in startup.items():
        print(f"  {name:<24} {s:6.2f} s")

    out = ROOT / "benchmarks" / "out"
    out.mkdir(exist_ok=True)
    res = {
                "cores": args.cores,
                "targets": args.target,
                "configfile": args.configfile,
                "date": time.strftime("%Y-%m-%d"),
                "commit": git_revision(),
                "machine": f"{platform.system()} {platform.machine()}",
                "jobs": len(jobs),
                "load_average_before_after": [load[0], load_after[0]],
                "full_s": full,
                "noop_s": noops[0],
                "noop_runs_s": noops,
                "dry_run_s": dry,
                "rules": rules,
                "critical_path_s": path_s,
                "critical_path": chain,
                "startup_s": startup,
                "rule_scripts": scripts,
                "python": platform.python_version(),
                "cpu_count": os.cpu_count(),
    }
    name = "pipeline.json" if args.label is None and not args.target else f"pipeline_{label}.json"
    (out / name).write_text(json.dumps(res, indent=2) + "\n")
    if args.readme:
        readme = ROOT / "benchmarks" / "README.md"
        readme.write_text(replace_section(readme.read_text(), label, markdown_section(res)))
        print(f"benchmarks/README.md: section {label!r} written")
    release(work, args.keep)


if __name__ == "__main__":
    main()
