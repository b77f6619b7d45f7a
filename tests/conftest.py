"""Shared fixtures: the default subject and fresh Exudyn systems."""

from __future__ import annotations

import os

import pytest

from hbexu.cache import CACHE_DIR_VARIABLE
from hbexu.subject import make_subject

# every test settles from scratch (a stance from the user's cache would hide what a test changed); the
# cache's own tests set a folder of their own. Set before any worker or subprocess starts: they inherit it.
os.environ[CACHE_DIR_VARIABLE] = ""


@pytest.fixture(scope="session")
def subject():
    """The paper's subject: 1.79 m, 77 kg."""
    return make_subject()


@pytest.fixture
def mbs():
    """A new, empty Exudyn MainSystem (its SystemContainer kept alive with it)."""
    import exudyn as exu

    container = exu.SystemContainer()
    yield container.AddSystem()  # the container stays alive until the test ends


@pytest.fixture(scope="session")
def executor():
    """A real local Dask cluster of two worker processes, shared by the study tests."""
    pytest.importorskip("distributed")
    from hbexu.study import dask_executor

    with dask_executor(workers=2) as running:
        yield running
