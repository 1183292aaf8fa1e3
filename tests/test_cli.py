"""The ``piezofgm`` command line and the configuration-file reader."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from piezofgm.cli import main
from piezofgm.config import ConfigError
from piezofgm.config_file import read_config_file

ROOT = Path(__file__).resolve().parents[1]


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_duplicate_key_is_refused_with_its_name_and_lines(tmp_path):
    f = _write(tmp_path, "dup.yaml", "beam:\n  length: 10\n  width: 1\n  length: 12\n")
    with pytest.raises(ConfigError) as err:
        read_config_file(f)
    text = str(err.value)
    assert "'length'" in text and "line 4" in text and "line 2" in text and "dup.yaml" in text


def test_duplicate_key_at_top_level_is_refused(tmp_path):
    f = _write(tmp_path, "dup.yaml", "beam: {length: 10}\nbeam: {length: 12}\n")
    with pytest.raises(ConfigError, match="duplicate key 'beam'"):
        read_config_file(f)


def test_syntax_error_names_file_and_line(tmp_path):
    f = _write(tmp_path, "bad.yaml", "beam:\n  length: 10\n  width: [1,\n")
    with pytest.raises(ConfigError) as err:
        read_config_file(f)
    assert "bad.yaml, line " in str(err.value)


def test_missing_file_is_one_line(tmp_path):
    with pytest.raises(ConfigError) as err:
        read_config_file(tmp_path / "nowhere.yaml")
    assert str(err.value) == f"config file {tmp_path / 'nowhere.yaml'} does not exist"


def test_non_mapping_and_empty_files(tmp_path):
    with pytest.raises(ConfigError, match="must hold a mapping"):
        read_config_file(_write(tmp_path, "list.yaml", "- 1\n- 2\n"))
    assert read_config_file(_write(tmp_path, "empty.yaml", "")) == {}


def test_modal_prints_table1_frequency(capsys):
    # Paper, Table 1: n = 0 with piezo layers, f1 = 1.1872 Hz (8 TSDT elements).
    assert main(["modal", "--n", "0", "--modes", "3"]) == 0
    out = capsys.readouterr().out.splitlines()
    row = next(line for line in out if line.split()[:1] == ["1"])
    f1 = float(row.split()[1])
    assert abs(f1 - 1.1872) / 1.1872 < 3e-3
    assert sum(1 for line in out if line.split() and line.split()[0].isdigit()) == 3


def test_modal_reads_an_overlay(tmp_path, capsys):
    # Without piezo layers the first frequency is the paper's 1.2045 Hz (n = 0).
    f = _write(tmp_path, "bare.yaml", "piezo:\n  enabled: false\n")
    assert main(["modal", "--n", "0", "--modes", "1", "--config", str(f)]) == 0
    out = capsys.readouterr().out
    assert "without piezo layers" in out
    f1 = float(out.splitlines()[-1].split()[1])
    assert abs(f1 - 1.2045) / 1.2045 < 3e-3


def test_check_config_names_the_bad_key(tmp_path, capsys):
    good = _write(tmp_path, "good.yaml", "beam:\n  elements: 16\n")
    assert main(["check-config", str(good)]) == 0
    bad = _write(tmp_path, "bad.yaml", "beam:\n  thickness: -0.4\n")
    assert main(["check-config", str(good), str(bad)]) == 2
    err = capsys.readouterr().err
    assert "beam.thickness" in err and "Traceback" not in err


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
def test_check_config_refuses_non_finite_numbers(tmp_path, capsys, value):
    bad = _write(tmp_path, "nan.yaml", f"beam:\n  length: {value}\n")
    assert main(["check-config", str(bad)]) == 2
    assert "beam.length" in capsys.readouterr().err


def test_summary_of_a_results_directory(tmp_path, capsys):
    tables = tmp_path / "tables"
    tables.mkdir()
    (tables / "claims.csv").write_text(
        "claim,paper_section,metric,value,paper_value,threshold,holds\n"
        "a,6.2,m,1,,<= 0,True\nb,6.2,m,1,,<= 0,True\nc,6.2,m,1,,<= 0,False\nd,6.3,m,1,,(reported),\n")
    (tables / "table1.csv").write_text(
        "n,mode,piezo,f_hz,paper_hz,deviation_pct,flag\n"
        "0,1,True,1.1881,1.1872,0.0753,\n5,2,False,6.2,6.1674,-0.25,\n0,2,False,7.6,7.7784,-2.3,paper inconsistent\n")
    (tmp_path / "synthesis").mkdir()
    (tmp_path / "synthesis" / "robust_n2.nc").write_bytes(b"")
    assert main(["summary", "--results", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "claims: 2 of 3 evaluated hold (1 reported only)" in out
    assert "worst unflagged deviation 0.25 % (n = 5, mode 2, without piezo)" in out
    assert "robust_n2" in out
    assert "warnings" not in out
    # Solver warnings of the stage logs (as pipeline_io writes them) are counted by stage and case.
    (tmp_path / "logs" / "synthesis").mkdir(parents=True)
    (tmp_path / "logs" / "synthesis" / "robust_n2.log").write_text(
        "INFO starting\n"
        "WARNING stage lqr, n = 2: R_common not matched; closest R on the scan used\n"
        "WARNING stage synthesis, kind = robust, n = 2: Python warning UserWarning from problem.py: "
        "Solution may be inaccurate.\n"
        "WARNING stage synthesis, kind = robust, n = 2: Python warning UserWarning from problem.py: "
        "Solution may be inaccurate.\n")
    assert main(["summary", "--results", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "solver/library warnings: 2 logged" in out and "stage synthesis, kind = robust, n = 2 (2)" in out
    assert "stage lqr" not in out  # a stage's own warning is not a solver warning


def test_summary_without_results_names_the_command_that_builds_them(tmp_path, capsys):
    assert main(["summary", "--results", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "run the workflow first (snakemake --cores 2" in err
    assert f"snakemake --cores 2 {tmp_path / 'tables' / 'claims.csv'}" in err


def test_python_dash_m_is_the_same_command(tmp_path):
    bad = _write(tmp_path, "bad.yaml", "beam:\n  width: 0\n")
    proc = subprocess.run([sys.executable, "-m", "piezofgm", "check-config", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "beam.width" in proc.stderr and "Traceback" not in proc.stderr


# -- the command line never shows a traceback for bad input -------------------------


def _one_line_error(capsys) -> str:
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1, captured
    assert "Traceback" not in captured.err
    return captured.err


def test_version_is_the_package_version(capsys):
    import tomllib

    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"piezofgm {version}\n"


def test_help_is_plain_text_with_help_on_every_argument(capsys):
    import argparse

    from piezofgm.cli import _parser

    parser = _parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in [("piezofgm", parser), *subs.choices.items()]:
        for action in sub._actions:
            assert action.help, f"{name}: {action.dest} has no help"
        for args in (["--help"], [name, "--help"]) if name != "piezofgm" else (["--help"],):
            assert main(args) == 0
            text = capsys.readouterr().out
            assert "``" not in text and ":func:" not in text and ":mod:" not in text, text


@pytest.mark.parametrize("value", ["-1", "nan", "inf", "1e400", "two"])
def test_a_bad_n_is_one_line_naming_the_argument(capsys, value):
    assert main(["modal", "--n", value]) == 2
    err = _one_line_error(capsys)
    assert err.startswith("piezofgm modal: argument --n: must be a") and repr(value) in err


def test_a_value_that_looks_like_an_option_gets_the_equals_form(capsys):
    # argparse reads "-inf" (not a negative number to it) as an option
    assert main(["modal", "--n", "-inf"]) == 2
    assert "expected one argument (write a value starting with '-' as --n=VALUE)" in _one_line_error(capsys)
    assert main(["modal", "--n=-inf"]) == 2
    assert "argument --n: must be a finite number >= 0, got '-inf'" in _one_line_error(capsys)


@pytest.mark.parametrize("args, words", [
    (["modal", "--n", "2", "--modes", "0"], "argument --modes: must be >= 1, got '0'"),
    (["modal", "--n", "2", "--modes", "two"], "argument --modes: must be an integer"),
    (["modal"], "the following arguments are required: --n"),
    (["check-config"], "the following arguments are required: FILE"),
    (["frequencies"], "invalid choice: 'frequencies'"),
    ([], "the following arguments are required: COMMAND"),
])
def test_a_bad_command_line_is_one_line(capsys, args, words):
    assert main(args) == 2
    assert words in _one_line_error(capsys)


def test_a_missing_or_unreadable_file_is_one_line_naming_it(tmp_path, capsys):
    assert main(["modal", "--n", "2", "--config", str(tmp_path / "nowhere.yaml")]) == 2
    assert f"config file {tmp_path / 'nowhere.yaml'} does not exist" in _one_line_error(capsys)
    assert main(["check-config", str(tmp_path)]) == 2
    assert f"config file {tmp_path} cannot be read" in _one_line_error(capsys)


def test_the_console_script_exits_2_without_a_traceback():
    proc = subprocess.run([sys.executable, "-m", "piezofgm", "modal", "--n", "nan"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().startswith("piezofgm modal: argument --n:")


def test_a_bare_nan_in_yaml_gets_the_yaml_hint(tmp_path, capsys):
    # YAML 1.1 reads a bare nan as the text 'nan' (its NaN is .nan): there are no quotes to remove.
    bad = _write(tmp_path, "nan.yaml", "beam:\n  length: nan\n")
    assert main(["check-config", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "beam.length must be a number, got 'nan'" in err and "a bare nan or inf as text" in err
    assert "remove the quotes" not in err
    quoted = _write(tmp_path, "quoted.yaml", 'beam:\n  length: "20"\n')
    assert main(["check-config", str(quoted)]) == 2
    assert "remove the quotes" in capsys.readouterr().err


def test_check_config_says_what_the_run_builds(capsys):
    tiny = ROOT / "tests" / "pipeline" / "tiny_config.yaml"
    assert main(["check-config", str(ROOT / "config" / "config.yaml"), str(tiny)]) == 0
    out = capsys.readouterr().out
    # tiny_config.yaml: modal n 0 and 2, controllers at 2, 20 + 4 samples; its 2 scenarios of the
    # 12 + 2 + 2 + 2 + 1 of the default study and its own 2.
    assert "modal artifacts at n = [0, 2], Table 1 at n = [0], controllers at n = [2]" in out
    assert "Monte Carlo 20 samples and 4 material samples per n" in out
    assert "scenarios: 2 of 21 (study.scenarios: uniform_low, same)" in out


def test_summary_sorts_controllers_by_n_and_counts_failing_claims_by_section(tmp_path, capsys):
    tables = tmp_path / "tables"
    tables.mkdir()
    (tables / "claims.csv").write_text(
        "claim,paper_section,metric,value,paper_value,threshold,holds\n"
        "a,6.10,m,1,,<= 0,False\nb,6.2,m,1,,<= 0,False\nc,\"6.2, Fig. 5\",m,1,,<= 0,False\nd,5,m,1,,<= 0,True\n"
        "e,5,m,1,,<= 0,False\n")
    (tmp_path / "synthesis").mkdir()
    for name in ("robust_n300", "robust_n2", "nominal_n50", "robust_n50", "robust_n5", "robust_n3"):
        (tmp_path / "synthesis" / f"{name}.nc").write_bytes(b"")
    (tmp_path / "logs" / "synthesis").mkdir(parents=True)
    (tmp_path / "logs" / "synthesis" / "robust_n2.log").write_text(
        "WARNING stage synthesis, kind = robust, n = 2, scope = " + str(tmp_path) + ": Python warning "
        "UserWarning from problem.py: x\nWARNING stage lqr, n = 2, scope = " + str(tmp_path)
        + "/scenarios/low: Python warning UserWarning from problem.py: x\n")
    assert main(["summary", "--results", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "claims: 1 of 5 evaluated hold" in out
    assert (f"failing claims by paper section: Sec. 5: 1, Sec. 6.2: 2, Sec. 6.10: 1; each claim, its metric "
            f"and threshold: {tmp_path}/tables/claims.md") in out
    assert "nominal_n50, robust_n2, robust_n3, robust_n5, robust_n50, robust_n300" in out
    assert "stage synthesis, kind = robust, n = 2 (1)" in out and "stage lqr, n = 2, scenario low (1)" in out
    assert "scope =" not in out


def test_summary_points_to_the_findings_of_the_run(tmp_path, capsys):
    tables = tmp_path / "tables"
    tables.mkdir()
    (tables / "claims.csv").write_text("claim,paper_section,metric,value,paper_value,threshold,holds\na,6.2,m,1,,<= 0,True\n")
    assert main(["summary", "--results", str(tmp_path)]) == 0
    assert "findings.md" not in capsys.readouterr().out   # a run that has not written them
    (tables / "findings.md").write_text("# Findings of this run\n")
    assert main(["summary", "--results", str(tmp_path)]) == 0
    assert f"best reading and the paper numbers no reading reproduces: {tables / 'findings.md'}" in capsys.readouterr().out


def test_a_reader_that_stops_early_gets_no_traceback(monkeypatch, capsys):
    # piezofgm summary | head -1: the pipe's reader has gone when the command prints
    import os

    from piezofgm.cli import main_exit

    read, write = os.pipe()
    os.close(read)
    with capsys.disabled():
        monkeypatch.setattr(sys, "stdout", os.fdopen(write, "w", buffering=1))
        monkeypatch.setattr(sys, "argv", ["piezofgm", "modal", "--n", "2"])
        with pytest.raises(SystemExit) as stop:
            main_exit()
    assert stop.value.code == 1
