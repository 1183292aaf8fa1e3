"""Workflow conventions: Snakemake's linter, snakefmt, and the rules of the rule files."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
RULE_FILES = sorted((ROOT / "workflow" / "rules").glob("*.smk"))


def _run(*cmd):
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_snakemake_lint_is_clean():
    proc = _run(sys.executable, "-m", "snakemake", "--lint")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_snakefmt_check_is_clean():
    snakefmt = Path(sys.executable).with_name("snakefmt")
    proc = _run(str(snakefmt), "--check", "Snakefile", "workflow/rules")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def _rule_blocks(text):
    """(name, body) of every rule; anonymous rules get their ``name:`` value."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^(\s*)(?:rule|checkpoint)\s*(\w*)\s*:\s*$", line)
        if not m:
            continue
        indent = len(m[1])
        body = []
        for nxt in lines[i + 1 :]:
            if nxt.strip() and len(nxt) - len(nxt.lstrip()) <= indent:
                break
            body.append(nxt)
        body = "\n".join(body)
        name = m[2]
        if not name:
            nm = re.search(r"^\s+name:\s*\n\s+(.+)$", body, re.M)
            name = nm[1].strip() if nm else "<anonymous>"
        yield name, body


def _stage_rules():
    for f in RULE_FILES:
        for name, body in _rule_blocks(f.read_text()):
            yield f.name, name, body


STAGE_RULES = list(_stage_rules())


@pytest.mark.parametrize(
    "fname,name,body", STAGE_RULES, ids=[f"{f}:{n}" for f, n, _ in STAGE_RULES]
)
def test_rule_declares_log_benchmark_conda_and_code(fname, name, body):
    for directive in ("log:", "benchmark:", "conda:", "params:"):
        assert re.search(rf"^\s+{directive}", body, re.M), f"{name}: no {directive}"
    assert "code=code_digest(" in body, f"{name}: params lack code=code_digest(...)"
    assert re.search(r"logs/", body), f"{name}: log not under results/logs/"
    assert re.search(r"benchmarks/", body), f"{name}: benchmark not under results/benchmarks/"
    assert "../envs/piezofgm.yaml" in body or "CONDA_ENV" in body, f"{name}: other conda env"


def test_scripts_do_not_read_the_config():
    for script in sorted((ROOT / "workflow" / "scripts").glob("*.py")):
        text = script.read_text()
        assert "snakemake.config" not in text, f"{script.name} reads snakemake.config"


def test_conda_env_installs_the_package_with_pip():
    env = yaml.safe_load((ROOT / "workflow" / "envs" / "piezofgm.yaml").read_text())
    deps = env["dependencies"]
    assert any(str(d).startswith("python=3.11") for d in deps)
    pip = next(d["pip"] for d in deps if isinstance(d, dict) and "pip" in d)
    assert "-e ../.." in pip


def test_slurm_profile_names_existing_rules():
    prof = yaml.safe_load((ROOT / "profiles" / "slurm" / "config.yaml").read_text())
    assert prof["executor"] == "slurm"
    names = {n for _, n, _ in STAGE_RULES}
    for rule in list(prof.get("set-resources", {})) + list(prof.get("groups", {})):
        assert rule in names, f"profiles/slurm names an unknown rule {rule!r}"
    for res in prof["set-resources"].values():
        assert set(res) <= {"runtime", "mem_mb", "cpus_per_task", "slurm_partition", "slurm_extra"}


def test_every_caption_exists_for_the_report():
    report = ROOT / "workflow" / "report"
    for name in [f"fig{i:02d}" for i in range(1, 13)] + ["table1", "claims", "control_comparison"]:
        text = (report / f"{name}.rst").read_text()
        assert "Driven by" in text, name
