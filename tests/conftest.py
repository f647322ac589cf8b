"""Shared fixtures: the default contact tables (LMA on CHN60) are built once per session."""

import pytest


@pytest.fixture(scope="session")
def tables():
    from kernels.contact_tables import build_tables

    return build_tables()


@pytest.fixture(scope="session")
def taichi_ready():
    from kernels import runtime

    runtime.init()
    return True
