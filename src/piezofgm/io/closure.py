"""The import closure of a module or script, and a digest of its source.

A pipeline rule reruns when the code it runs changes. Which code that is, is
not kept by hand: :func:`import_closure` reads the ``import`` statements of
the script (with :mod:`ast`, nothing is imported) and follows those that name
modules of the package, transitively; :func:`code_digest` hashes the files it
finds.

A package imported only as the parent of a module (``piezofgm.beam`` for
``import piezofgm.beam.fe``) contributes its own file but not its imports: its
re-exports do not change what the module computes. A package imported for a
name it defines (``from piezofgm.models import closed_loop``) is followed like
any module.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

__all__ = ["import_closure", "code_digest", "source_digest"]


def _package_dir(package: str) -> Path:
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise ValueError(f"package {package!r} is not an importable package")
    return Path(list(spec.submodule_search_locations)[0])


class _Resolver:
    """Module name -> source file, for the package and the top-level modules of ``search_path``."""

    def __init__(self, package: str, search_path: Sequence[Path]):
        self.package = package
        self.root = _package_dir(package)
        self.search_path = [Path(p) for p in search_path]
        self._files: dict[str, Path | None] = {}  # one closure looks a module up many times

    def file(self, name: str) -> Path | None:
        if name not in self._files:
            self._files[name] = self._find(name)
        return self._files[name]

    def _find(self, name: str) -> Path | None:
        parts = name.split(".")
        if parts[0] == self.package:
            base = self.root.joinpath(*parts[1:])
            candidates = [base / "__init__.py", base.with_suffix(".py")] if len(parts) > 1 \
                else [self.root / "__init__.py"]
        elif len(parts) == 1:
            candidates = [d / f"{name}.py" for d in self.search_path]
        else:
            return None
        return next((c for c in candidates if c.is_file()), None)


#: Fields of a statement that hold statements (``handlers``: except clauses, ``cases``: match cases).
_BODIES = ("body", "orelse", "finalbody", "handlers", "cases")


def _import_statements(tree: ast.Module):
    """The ``import`` and ``from ... import`` statements of a module, at any depth.

    Only statement lists are walked (module, function, class and compound
    statement bodies, except clauses, match cases): an import is a statement,
    so no expression can hold one, and the expressions (most of the tree)
    are skipped.
    """
    todo = [tree]
    while todo:
        node = todo.pop()
        for field in _BODIES:
            for child in getattr(node, field, None) or ():
                if isinstance(child, (ast.Import, ast.ImportFrom)):
                    yield child
                elif isinstance(child, (ast.stmt, ast.excepthandler, ast.match_case)):
                    todo.append(child)


def _imports(tree: ast.AST, module: str, is_package: bool, resolver: _Resolver):
    """(explicit, parents) module names imported by a parsed module."""
    explicit, parents = set(), set()

    def add(name: str) -> None:
        parts = name.split(".")
        explicit.add(name)
        parents.update(".".join(parts[:i]) for i in range(1, len(parts)))

    for node in _import_statements(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                pkg = module.split(".") if is_package else module.split(".")[:-1]
                pkg = pkg[: len(pkg) - (node.level - 1)]
                base = ".".join(pkg + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                if alias.name != "*" and resolver.file(sub) is not None:
                    add(sub)
                    parents.add(base)
                else:
                    add(base)
    return explicit, parents - explicit


_PARSED: dict[tuple, tuple[frozenset, frozenset]] = {}


def _file_imports(f: Path, module: str, resolver: _Resolver) -> tuple[frozenset, frozenset]:
    """:func:`_imports` of one file, parsed once per process and file version.

    The Snakefile computes a digest per rule, and the closures of the rules
    share most of their files: each file is read and walked once (keyed by its
    path, size and modification time, so an edited file is read again).
    """
    st = f.stat()
    key = (str(f), st.st_mtime_ns, st.st_size, module, resolver.package,
           tuple(str(p) for p in resolver.search_path))
    if key not in _PARSED:
        tree = ast.parse(f.read_text(), filename=str(f))
        explicit, parents = _imports(tree, module, f.name == "__init__.py", resolver)
        _PARSED[key] = (frozenset(explicit), frozenset(parents))
    return _PARSED[key]


def import_closure(
    roots: Iterable[str | os.PathLike],
    *,
    package: str = "piezofgm",
    search_path: Sequence[str | os.PathLike] = (),
) -> dict[str, Path]:
    """Source files of the modules the roots import, transitively.

    Parameters
    ----------
    roots : iterable of str or path-like
        Dotted module names (``"piezofgm.studies.modal"``) or paths of Python
        files (a pipeline script); a path is keyed by its file name.
    package : str, optional
        The package whose modules are followed (default ``piezofgm``).
    search_path : sequence of path-like, optional
        Directories of further top-level modules to follow (for instance the
        scripts directory, so that a script's ``import pipeline_io`` counts).

    Returns
    -------
    dict of str to pathlib.Path
        Module name (or root file name) -> source file, the roots included.
        Modules outside ``package`` and ``search_path`` (numpy, ...) are not listed.

    Raises
    ------
    ValueError
        If a root module is not found or a root file does not exist.

    Examples
    --------
    >>> mods = import_closure(["piezofgm.beam.modal"])
    >>> "piezofgm.beam.fe" in mods, any(m.startswith("piezofgm.synthesis") for m in mods)
    (True, False)
    """
    resolver = _Resolver(package, [Path(p) for p in search_path])
    found: dict[str, Path] = {}
    todo: list[tuple[str, Path, bool]] = []  # (name, file, follow its imports)
    for root in roots:
        if isinstance(root, str) and not root.endswith(".py"):
            f = resolver.file(root)
            if f is None:
                raise ValueError(f"roots: module {root!r} not found in {package} or the search path")
            todo.append((root, f, True))
        else:
            f = Path(root)
            if not f.is_file():
                raise ValueError(f"roots: file {str(f)!r} does not exist")
            todo.append((f.name, f, True))
    followed: set[str] = set()
    while todo:
        name, f, follow = todo.pop()
        found[name] = f
        if not follow or name in followed:
            continue
        followed.add(name)
        module = "" if name.endswith(".py") else name
        explicit, parents = _file_imports(f, module, resolver)
        for mod in sorted(explicit):
            g = resolver.file(mod)
            if g is not None and mod not in followed:
                todo.append((mod, g, True))
        for mod in sorted(parents):
            g = resolver.file(mod)
            if g is not None and mod not in found:
                todo.append((mod, g, False))
    return found


def code_digest(
    roots: Iterable[str | os.PathLike],
    *,
    package: str = "piezofgm",
    search_path: Sequence[str | os.PathLike] = (),
) -> str:
    """First 16 hex digits of the SHA-256 of the sources in :func:`import_closure`.

    Each file contributes its module name and its bytes, in sorted order, so
    the digest changes when a module of the closure changes, appears or goes.

    Parameters
    ----------
    roots, package, search_path
        As for :func:`import_closure`.

    Examples
    --------
    >>> len(code_digest(["piezofgm.beam.fe"]))
    16
    """
    return source_digest(import_closure(roots, package=package, search_path=search_path))


def source_digest(files: Mapping[str, Path]) -> str:
    """First 16 hex digits of the SHA-256 over ``name, bytes`` of each file, by name."""
    h = hashlib.sha256()
    for name in sorted(files):
        h.update(name.encode())
        h.update(Path(files[name]).read_bytes())
    return h.hexdigest()[:16]
