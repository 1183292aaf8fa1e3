#!/usr/bin/env python3
"""Local stand-in for a cluster's submit command (cluster-generic executor).

``submit.py JOBSCRIPT`` starts the job in the background and prints a job id,
as ``sbatch --parsable`` would. The job does not run in the workflow
directory: it runs in a fresh sandbox directory that holds only the workflow
sources (Snakefile, workflow/, config/) and the job's declared input files.
Afterwards the files the job created under results/ (outputs, log,
benchmark) are copied back and the executor's finished/failed marker is set.
A job that reads anything it did not declare therefore fails, so a run
through this profile shows that every job is its own process fed by its
declared inputs alone.

Standard library only.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

SOURCES = ("Snakefile", "workflow", "config")
KEEP = os.environ.get("PIEZOFGM_KEEP_SANDBOX") == "1"


def properties(jobscript: str) -> dict:
    for line in jobscript.splitlines():
        if line.startswith("# properties = "):
            return json.loads(line[len("# properties = ") :])
    raise SystemExit("submit.py: no '# properties =' line in the job script")


def split_command(jobscript: str) -> tuple[str, str, str]:
    """The job's command and its finished / failed marker files."""
    body = [ln for ln in jobscript.splitlines() if ln and not ln.startswith("#")]
    command = " ".join(body)
    m = re.search(
        r"^(?P<cmd>.*?) && touch '(?P<ok>[^']+)' \|\| \(touch '(?P<fail>[^']+)'; exit 1\)\s*$",
        command,
    )
    if not m:
        raise SystemExit("submit.py: unexpected job script layout")
    return m["cmd"], m["ok"], m["fail"]


def run(jobscript_text: str, workdir: Path) -> int:
    props = properties(jobscript_text)
    command, ok_marker, fail_marker = split_command(jobscript_text)
    sandbox = Path(tempfile.mkdtemp(prefix=f"piezofgm-job{props['jobid']}-"))
    try:
        for name in SOURCES:
            src = workdir / name
            if src.is_dir():
                shutil.copytree(src, sandbox / name, symlinks=False)
            elif src.exists():
                shutil.copy2(src, sandbox / name)
        copied = set()
        for f in props.get("input", []):
            src = workdir / f
            dst = sandbox / f
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)
            copied.add(dst.resolve())
        # The command refers to the workflow directory by its absolute path.
        command = command.replace(str(workdir), str(sandbox))
        for waited in re.findall(r"'([^']*\.snakemake/tmp\.[^']*)'", command):
            Path(waited).mkdir(parents=True, exist_ok=True)
        rc = subprocess.call(["/bin/sh", "-c", command], cwd=sandbox)
        results = sandbox / "results"
        if results.is_dir():
            for f in results.rglob("*"):
                if f.is_file() and f.resolve() not in copied:
                    dst = workdir / f.relative_to(sandbox)
                    dst.parent.mkdir(parents=True, exist_ok=True)
                    tmp = dst.with_name(f".{dst.name}.copy")
                    shutil.copy2(f, tmp)
                    os.replace(tmp, dst)
    except Exception as exc:  # noqa: BLE001 - report any failure through the marker
        print(f"submit.py: job {props.get('jobid')} failed: {exc}", file=sys.stderr)
        rc = 1
    finally:
        if not KEEP:
            shutil.rmtree(sandbox, ignore_errors=True)
    Path(ok_marker if rc == 0 else fail_marker).touch()
    return rc


def main() -> None:
    if len(sys.argv) == 4 and sys.argv[1] == "--run":
        text = Path(sys.argv[2]).read_text()
        Path(sys.argv[2]).unlink()
        sys.exit(run(text, Path(sys.argv[3])))
    if len(sys.argv) != 2:
        raise SystemExit("usage: submit.py JOBSCRIPT")
    workdir = Path.cwd().resolve()
    # Keep a copy: the executor may remove its job script once submitted.
    fd, copy = tempfile.mkstemp(prefix="piezofgm-jobscript-", suffix=".sh")
    with os.fdopen(fd, "w") as fh:
        fh.write(Path(sys.argv[1]).read_text())
    log_dir = workdir / ".snakemake" / "local-cluster"
    log_dir.mkdir(parents=True, exist_ok=True)
    jobid = properties(Path(copy).read_text()).get("jobid")
    with open(log_dir / f"job{jobid}.out", "w") as out:
        proc = subprocess.Popen(
            [sys.executable, __file__, "--run", copy, str(workdir)],
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    print(proc.pid)


if __name__ == "__main__":
    main()
