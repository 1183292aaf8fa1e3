"""The ``piezofgm`` command line: library tasks without writing Python.

::

    piezofgm modal --n 2 [--config FILE ...] [--modes K]
    piezofgm check-config FILE [FILE ...]
    piezofgm summary [--results DIR]
    piezofgm --version

``python -m piezofgm`` is the same command. Configuration files are merged in
the order given on top of the paper case (as Snakemake merges
``--configfile`` overlays on ``config/config.yaml``) and validated before any
work starts. Bad input never ends in a traceback: a bad argument, a bad or
missing file, an invalid configuration and missing results each end the
command with one line on stderr (naming the argument, the file or the key,
and for missing results the command that builds them) and exit status 2.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import NoReturn, Sequence

__all__ = ["main", "main_exit"]

_DESCRIPTION = """\
Library tasks of piezofgm without writing Python: the natural frequencies of
one beam, a check of configuration files before a run of the workflow, and the
claims summary of a finished run. Configuration files are merged in the order
given on top of the paper case (config/config.yaml), as Snakemake merges its
--configfile overlays.
"""

_EPILOG = """\
examples:
  piezofgm modal --n 2 --modes 5
  piezofgm modal --n 0 --config mycase.yaml
  piezofgm check-config config/config.yaml mycase.yaml
  piezofgm summary --results results

Bad input ends the command with exit status 2 and a message on stderr that
starts with the argument, file or key at fault (one line; an invalid
configuration adds an "also:" line for each further problem).
"""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (and exit status 2)."""

    def error(self, message: str) -> NoReturn:
        if message.endswith("expected one argument"):  # e.g. --n -inf: read as an option
            option = message.split()[1].rstrip(":")
            message += f" (write a value starting with '-' as {option}=VALUE)"
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _n_index(text: str) -> float:
    """``--n``: a finite number >= 0 (the volume-fraction index)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    """``--modes``: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return value


def _read_configs(files: Sequence[str]) -> dict:
    """The files merged in order (no validation yet)."""
    from piezofgm.config import merge_config
    from piezofgm.config_file import read_config_file

    merged: dict = {}
    for name in files:
        merged = merge_config(merged, read_config_file(name))
    return merged


def _cmd_modal(args: argparse.Namespace) -> int:
    from piezofgm.beam.modal import modal_analysis
    from piezofgm.config import resolve_config

    config = resolve_config(_read_configs(args.config))
    res = modal_analysis(config, args.n)
    k = min(args.modes, res.n_modes)
    layers = "with" if config["piezo"]["enabled"] else "without"
    print(f"n = {args.n:g}, {config['beam']['elements']} {config['beam']['theory']} elements, "
          f"{config['beam']['boundary']}, {layers} piezo layers")
    print(f"{'mode':>4}  {'f (Hz)':>12}  {'zeta':>8}")
    for i in range(k):
        print(f"{i + 1:>4}  {res.frequencies_hz[i]:>12.6g}  {res.zeta[i]:>8.4g}")
    return 0


def _cmd_check_config(args: argparse.Namespace) -> int:
    from piezofgm.config import resolve_config
    from piezofgm.studies.checks import check_pipeline_config, run_plan

    config = check_pipeline_config(resolve_config(_read_configs(args.files)))
    print(f"{', '.join(args.files)}: valid ({sum(len(v) for v in config.values() if isinstance(v, dict))} "
          f"keys in {len(config)} sections)")
    print(run_plan(config))
    return 0


def _cmd_summary(args: argparse.Namespace) -> int:
    from piezofgm.studies.summary import results_summary

    text = results_summary(args.results)
    if text is None:
        claims = Path(args.results) / "tables" / "claims.csv"
        print(f"piezofgm summary: no {claims}: run the workflow first (snakemake --cores 2, or "
              f"snakemake --cores 2 {claims} for the tables alone)", file=sys.stderr)
        return 2
    print(text)
    return 0


def _parser() -> argparse.ArgumentParser:
    from importlib.metadata import PackageNotFoundError, version

    try:
        installed = version("piezofgm")
    except PackageNotFoundError:  # run from a source tree that was never installed
        installed = "unknown (not installed)"
    parser = _Parser(prog="piezofgm", description=_DESCRIPTION, epilog=_EPILOG,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"piezofgm {installed}",
                        help="print the version of piezofgm and exit")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser,
                                help="the task; piezofgm COMMAND --help for its arguments")
    m = sub.add_parser("modal", help="print the natural frequencies of one beam",
                       description="Modal analysis of the configured beam at one volume-fraction index n: "
                                   "natural frequencies (Hz) and modal damping ratios.")
    m.add_argument("--n", type=_n_index, required=True, metavar="N",
                   help="volume-fraction index of the power law, a finite number >= 0 (0: all top material)")
    m.add_argument("--config", nargs="+", default=[], metavar="FILE",
                   help="configuration file(s) merged on the paper case, in order (default: the paper case)")
    m.add_argument("--modes", type=_positive_int, default=10, metavar="K",
                   help="how many modes to print, an integer >= 1 (default 10)")
    m.set_defaults(run=_cmd_modal)
    c = sub.add_parser("check-config", help="validate configuration files and say what a run builds",
                       description="Validate configuration files merged in order on the paper case, with the "
                                   "rules the workflow applies before any job, and print what a run of the "
                                   "workflow with them builds.")
    c.add_argument("files", nargs="+", metavar="FILE",
                   help="configuration file(s): config/config.yaml and any overlays, merged in order")
    c.set_defaults(run=_cmd_check_config)
    s = sub.add_parser("summary", help="the claims summary of a results directory",
                       description="The summary a successful run prints: claims holding, failing claims by "
                                   "paper section, the worst Table 1 deviation, the verified controllers.")
    s.add_argument("--results", default="results", metavar="DIR",
                   help="results directory of a run (default: results)")
    s.set_defaults(run=_cmd_summary)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 for bad input (one line on stderr).

    Examples
    --------
    >>> main(["modal", "--n", "nan"])  # doctest: +SKIP
    piezofgm modal: argument --n: must be a finite number >= 0, got 'nan' (see piezofgm modal --help)
    2
    """
    from piezofgm.config import ConfigError

    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help, --version (0) and argument errors (2)
        return int(stop.code or 0)
    try:
        return args.run(args)
    except ConfigError as err:
        print(f"piezofgm {args.command}: invalid configuration: {err}", file=sys.stderr)
    except ValueError as err:  # a value the configuration allows but the analysis refuses
        print(f"piezofgm {args.command}: {err}", file=sys.stderr)
    return 2


def main_exit() -> None:
    """Entry point of the ``piezofgm`` console script (exits with :func:`main`'s status).

    A reader that stops early (``piezofgm summary | head -3``) ends the
    command quietly, as for any Unix filter.
    """
    try:
        status = main()
        sys.stdout.flush()
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        status = 1
    sys.exit(status)
