"""Helpers of the end-to-end workflow tests.

Each test works on a copy of the workflow (Snakefile, workflow/, config/,
profiles/) in a temporary directory, with config/config.yaml replaced by the
paper case merged with the tiny configuration of ``tiny_config.yaml`` (few n
values, few samples, short horizons), so that a full run takes seconds.

Session fixtures build the tiny pipeline once locally (``tiny_run``); the
tests copy that directory (results, metadata and all) when they change it.
"""

from __future__ import annotations

import collections
import copy
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from piezofgm.config import merge_config

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # tests/ (bad_configs)

WORKFLOW_SOURCES = ("Snakefile", "workflow", "config", "profiles")
TINY = HERE / "tiny_config.yaml"
RUN_TIMEOUT = 1800  # s: the tiny run builds three scopes, on a loaded CI machine


merge = merge_config  # Snakemake's merge of --configfile onto configfile:

def paper_config() -> dict:
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


SCENARIO_SECTIONS = ("scenarios", "scenario_grids", "scenario_defaults")


def tiny_config() -> dict:
    """The paper case merged with tiny_config.yaml, whose scenario sections replace
    the default study's (a merge would keep config.yaml's scenario_defaults), every
    scenario selected, so that a test can add scenarios; the file used as a
    --configfile overlay builds the same two scenarios (tests/test_scenarios.py)."""
    tiny = yaml.safe_load(TINY.read_text())
    config = merge(paper_config(), tiny)
    for key in SCENARIO_SECTIONS:
        config[key] = tiny.get(key, {})
    config["study"] = {"scenarios": "all"}
    return config


def write_config(workdir: Path, config: dict) -> None:
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))


def read_config(workdir: Path) -> dict:
    return yaml.safe_load((workdir / "config" / "config.yaml").read_text())


def make_workflow(dest: Path, config: dict | None = None) -> Path:
    """Copy the workflow sources into ``dest`` and write its config."""
    dest.mkdir(parents=True, exist_ok=True)
    for name in WORKFLOW_SOURCES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(
                src,
                dest / name,
                symlinks=False,
                ignore=shutil.ignore_patterns("__pycache__", "*.pyc"),
            )
        else:
            shutil.copy2(src, dest / name)
    write_config(dest, tiny_config() if config is None else config)
    return dest


def copy_run(src: Path, dest: Path) -> Path:
    """Copy a workflow directory with its results and Snakemake metadata.

    Modification times are kept, so Snakemake sees the same state.
    """
    shutil.copytree(src, dest, symlinks=True, ignore=shutil.ignore_patterns("locks"))
    return dest


EXTRA_ENV: dict[str, str] = {}


def env() -> dict:
    e = dict(os.environ)
    e.update(EXTRA_ENV)
    e["PATH"] = str(Path(sys.executable).parent) + os.pathsep + e.get("PATH", "")
    e.setdefault("MPLBACKEND", "Agg")
    return e


def snakemake_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", *args]


def run_snakemake(
    workdir: Path, *args: str, check: bool = True, timeout: float = RUN_TIMEOUT
) -> subprocess.CompletedProcess:
    """Run Snakemake in ``workdir``; with ``check``, fail the test on error."""
    proc = subprocess.run(
        snakemake_cmd(*args),
        cwd=workdir,
        env=env(),
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    if check and proc.returncode != 0:
        pytest.fail(
            f"snakemake {' '.join(args)} failed ({proc.returncode}) in {workdir}:\n"
            + tail(proc.stdout + proc.stderr)
        )
    return proc


def tail(text: str, lines: int = 60) -> str:
    return "\n".join(text.splitlines()[-lines:])


def start_snakemake(workdir: Path, *args: str) -> subprocess.Popen:
    """Start Snakemake in its own process group (to kill it with its jobs)."""
    return subprocess.Popen(
        snakemake_cmd(*args),
        cwd=workdir,
        env=env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )


def kill_group(proc: subprocess.Popen) -> None:
    """SIGKILL a process group started by :func:`start_snakemake`."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=60)


_STATS = re.compile(r"^Job stats:\s*\n.*?\n-+\s+-+\s*\n(?P<rows>.*?)^total\s+\d+", re.M | re.S)


def planned_jobs(workdir: Path, *args: str) -> collections.Counter:
    """Jobs per rule that ``snakemake -n`` would run (rule ``all`` excluded)."""
    proc = run_snakemake(workdir, "-n", *args)
    out = proc.stdout + proc.stderr
    if "Nothing to be done" in out:
        return collections.Counter()
    m = _STATS.search(out)
    assert m, "no job stats in the dry run output:\n" + tail(out)
    jobs = collections.Counter()
    for line in m["rows"].strip().splitlines():
        name, count = line.split()
        if name != "all":
            jobs[name] = int(count)
    return jobs


def dry_run_text(workdir: Path, *args: str) -> str:
    proc = run_snakemake(workdir, "-n", *args)
    return proc.stdout + proc.stderr


def rule_names(workdir: Path) -> set[str]:
    proc = run_snakemake(workdir, "--list-rules")
    names = set()
    for line in proc.stdout.splitlines():
        line = line.strip()
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", line):
            names.add(line)
    return names


def require_rules(workdir: Path, *names: str) -> None:
    """Fail the test if a stage it checks has no rule (renamed or removed)."""
    missing = sorted(set(names) - rule_names(workdir))
    if missing:
        pytest.fail(f"stage rule(s) not in the workflow (renamed or removed?): {', '.join(missing)}")


def artifacts(workdir: Path, pattern: str = "**/*.nc") -> list[Path]:
    return sorted(
        p.relative_to(workdir / "results")
        for p in (workdir / "results").glob(pattern)
        if p.is_file()
    )


def tree_state(path: Path) -> dict[str, tuple[int, int, bytes]]:
    """Every file below ``path`` with its size, mtime and content."""
    if not path.exists():
        return {}
    return {
        str(p.relative_to(path)): (p.stat().st_size, p.stat().st_mtime_ns, p.read_bytes())
        for p in sorted(path.rglob("*"))
        if p.is_file()
    } | {str(p.relative_to(path)) + "/": (0, 0, b"") for p in path.rglob("*") if p.is_dir()}


def wait_for(predicate, timeout: float, interval: float = 0.05) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(interval)
    return False


def final_targets_missing(workdir: Path) -> bool:
    """True if the pipeline still has work to do."""
    proc = run_snakemake(workdir, "-n", check=False)
    return "Nothing to be done" not in proc.stdout + proc.stderr


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory) -> Path:
    """The tiny pipeline built once, locally with 2 cores."""
    wd = make_workflow(tmp_path_factory.mktemp("tiny") / "wf")
    names = rule_names(wd)
    if not names - {"all"}:
        pytest.fail("the workflow has no stage rules")
    run_snakemake(wd, "--cores", "2")
    return wd


@pytest.fixture(scope="session")
def rules_of_tiny_run(tiny_run) -> set[str]:
    return rule_names(tiny_run)


_JOB = re.compile(r"^(?:local)?(?:rule|checkpoint) (?P<rule>\w+):\n(?P<body>(?:[ \t]+.*\n?)*)", re.M)


def planned_job_list(workdir: Path, *args: str) -> list[dict]:
    """Every job of ``snakemake -n``: rule, wildcards and reason (``all`` excluded)."""
    text = dry_run_text(workdir, *args)
    jobs = []
    for m in _JOB.finditer(text):
        if m["rule"] == "all":
            continue
        body = m["body"]
        wc = re.search(r"^\s+wildcards: (.*)$", body, re.M)
        reason = re.search(r"^\s+reason: (.*)$", body, re.M)
        wildcards = {}
        if wc:
            for item in wc[1].split(", "):
                k, _, v = item.partition("=")
                wildcards[k.strip()] = v.strip()
        jobs.append(
            {"rule": m["rule"], "wildcards": wildcards, "reason": reason[1] if reason else ""}
        )
    return jobs


def edit_config(workdir: Path, edit) -> dict:
    """Apply ``edit(config)`` to the workflow's config file; return the old config."""
    old = read_config(workdir)
    new = copy.deepcopy(old)
    edit(new)
    write_config(workdir, new)
    return old


@pytest.fixture(scope="session")
def cluster_run(tiny_run, tmp_path_factory) -> Path:
    """The tiny pipeline built from scratch through profiles/local-cluster."""
    wd = make_workflow(tmp_path_factory.mktemp("cluster") / "wf")
    # The job groups of the SLURM profile, so that grouped jobs are shown to
    # run from their declared inputs too.
    slurm = yaml.safe_load((ROOT / "profiles" / "slurm" / "config.yaml").read_text())
    names = rule_names(wd)
    groups = {r: g for r, g in slurm.get("groups", {}).items() if r in names}
    args = ["--profile", "profiles/local-cluster", "--jobs", "2"]
    if groups:
        used = set(groups.values())
        args += ["--groups", *(f"{r}={g}" for r, g in groups.items())]
        args += [
            "--group-components",
            *(f"{g}={k}" for g, k in slurm.get("group-components", {}).items() if g in used),
        ]
    run_snakemake(wd, *args)
    return wd
