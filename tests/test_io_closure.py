"""The import closure behind the rules' code digests (piezofgm.io.closure)."""

import sys
import textwrap

import pytest

from piezofgm.io.closure import code_digest, import_closure


@pytest.fixture
def tpkg(tmp_path, monkeypatch):
    """A throw-away package: a -> b (relative) -> c; the package re-exports heavy; d is unused."""
    root = tmp_path / "tpkg"
    root.mkdir()
    files = {
        "__init__.py": "from .heavy import thing\n",
        "heavy.py": "import numpy\nthing = 1\n",
        "a.py": "from . import b\n",
        "b.py": "def f():\n    from .c import g\n    return g()\n",
        "c.py": "def g():\n    return 2\n",
        "d.py": "x = 3\n",
        "user.py": "from tpkg import thing\n",
        "sub/__init__.py": "",
        "sub/e.py": "from ..c import g\nfrom . import f2\n",
        "sub/f2.py": "",
    }
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield root
    for mod in [m for m in sys.modules if m == "tpkg" or m.startswith("tpkg.")]:
        del sys.modules[mod]


def test_modal_study_closure_has_the_fe_model_and_not_the_synthesis():
    mods = import_closure(["piezofgm.studies.modal"])
    assert "piezofgm.beam.fe" in mods
    assert "piezofgm.beam.materials" in mods
    assert not any(m == "piezofgm.synthesis" or m.startswith("piezofgm.synthesis.") for m in mods)
    assert not any(m.startswith("piezofgm.robustness") for m in mods)


def test_closedloop_study_closure_reaches_the_simulation():
    mods = import_closure(["piezofgm.studies.closedloop"])
    assert "piezofgm.models.simulation" in mods
    assert "piezofgm.io.names" in mods
    assert "piezofgm.plotting" not in mods


def test_relative_and_function_level_imports_are_followed(tpkg):
    mods = import_closure(["tpkg.a"], package="tpkg")
    # a -> b (from . import b), b -> c (import inside a function); tpkg as parent only
    assert set(mods) == {"tpkg.a", "tpkg.b", "tpkg.c", "tpkg"}
    mods = import_closure(["tpkg.sub.e"], package="tpkg")
    assert set(mods) == {"tpkg.sub.e", "tpkg.c", "tpkg.sub.f2", "tpkg.sub", "tpkg"}


def test_a_name_from_a_package_follows_its_init(tpkg):
    mods = import_closure(["tpkg.user"], package="tpkg")
    assert set(mods) == {"tpkg.user", "tpkg", "tpkg.heavy"}


def test_script_root_and_search_path(tpkg, tmp_path):
    scripts = tmp_path / "scripts"
    scripts.mkdir()
    (scripts / "helper.py").write_text("import tpkg.c\n")
    (scripts / "stage.py").write_text("import helper\nimport numpy\nfrom tpkg.a import b\n")
    mods = import_closure([scripts / "stage.py"], package="tpkg", search_path=[scripts])
    assert set(mods) == {"stage.py", "helper", "tpkg", "tpkg.a", "tpkg.b", "tpkg.c"}
    # without the search path the helper (and what only it imports) is not found
    mods = import_closure([scripts / "stage.py"], package="tpkg")
    assert "helper" not in mods


def test_digest_follows_the_closure_only(tpkg):
    before = code_digest(["tpkg.a"], package="tpkg")
    (tpkg / "d.py").write_text("x = 4\n")  # not in the closure of a
    assert code_digest(["tpkg.a"], package="tpkg") == before
    (tpkg / "c.py").write_text(textwrap.dedent("""
        def g():
            return 3
    """))
    assert code_digest(["tpkg.a"], package="tpkg") != before


def test_bad_roots_are_named():
    with pytest.raises(ValueError, match="piezofgm.nonexistent"):
        import_closure(["piezofgm.nonexistent"])
    with pytest.raises(ValueError, match="no_such_script.py"):
        import_closure(["no_such_script.py"])


def test_import_statements_match_a_full_walk_of_the_tree():
    """The statement-only walk finds exactly the imports a walk of every node finds.

    Second method: :func:`ast.walk` over the whole tree. Cases: imports in
    functions, classes, loops, ``with``, ``try``/``except``/``else``/``finally``,
    ``match`` cases and ``if``/``else``, next to expressions that only look like
    imports; then every source file of the package, the scripts and the tests.
    """
    import ast
    from pathlib import Path

    from piezofgm.io.closure import _import_statements

    src = textwrap.dedent('''
        import a
        def f():
            import b
            class C:
                from c import d
            return lambda: __import__("not_a_statement")
        for i in range(2):
            while True:
                with open("x") as h:
                    import e
                break
            else:
                import f2
        try:
            import g
        except ImportError:
            from h import i as j
        else:
            import k
        finally:
            from . import m
        match 1:
            case 1:
                import n
            case _:
                if True:
                    import o
                else:
                    import p
        async def q():
            async with x:
                import r
            async for y in z:
                import s
        s = "import t"
    ''')

    def both(tree):
        walked = sorted(ast.dump(n) for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom)))
        return walked, sorted(ast.dump(n) for n in _import_statements(tree))

    walked, found = both(ast.parse(src))
    assert len(walked) == 14 and found == walked
    root = Path(__file__).resolve().parents[1]
    files = [*(root / "src" / "piezofgm").rglob("*.py"), *(root / "workflow" / "scripts").glob("*.py"),
             *(root / "tests").glob("*.py")]
    assert len(files) > 100
    for f in files:
        walked, found = both(ast.parse(f.read_text(), filename=str(f)))
        assert found == walked, f.name
