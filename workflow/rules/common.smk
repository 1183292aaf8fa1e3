# Shared helpers of the rule files: artifact naming, code digests, targets.
import hashlib
from pathlib import Path

import piezofgm

RESULTS = "results"
PKG_DIR = Path(piezofgm.__file__).parent

# Every rule file appends the files `rule all` must build.
FINAL_TARGETS = []


wildcard_constraints:
    n=r"[0-9]+(\.[0-9]+)?(e[+-]?[0-9]+)?",
    kind="nominal|robust",


def nstr(n):
    """Canonical text of a volume-fraction index in file names (2.0 -> '2')."""
    return format(float(n), "g")


def code_digest(*modules):
    """Digest of the library modules a rule imports (rerun when they change).

    Each name is a module of piezofgm ("fe", "modal") or a subpackage
    ("plotting"); a subpackage digests all its .py files.
    """
    h = hashlib.sha256()
    for name in sorted(modules):
        p = PKG_DIR / name
        files = sorted(p.rglob("*.py")) if p.is_dir() else [PKG_DIR / f"{name}.py"]
        for f in files:
            h.update(f.relative_to(PKG_DIR).as_posix().encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]
