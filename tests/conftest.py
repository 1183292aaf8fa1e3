"""Test-session set-up shared by every test directory.

The suite runs on two worker processes (pytest-xdist, ``-n auto
--maxprocesses=2 --dist loadgroup`` in pyproject.toml). Each test file is one
group, so that its module-scoped fixtures are built once; every end-to-end
pipeline test (marker ``pipeline``) joins one group, so that the tiny
pipeline run the session fixtures of ``tests/pipeline`` build is made once and
two Snakemake runs never compete for the two cores.
"""

from __future__ import annotations

import pytest


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        group = "pipeline" if item.get_closest_marker("pipeline") else item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(group))
