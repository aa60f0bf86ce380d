"""Shared fixtures: the AUTO install (skip marker when absent) and per-test work dirs."""
from pathlib import Path

import pytest

from flexmech_auto.runner import AutoInstall, AutoNotFoundError

ROOT = Path(__file__).resolve().parent.parent
MODELS = Path(__file__).resolve().parent / "models"


@pytest.fixture(scope="session")
def auto_install() -> AutoInstall:
    """The AUTO install the tests run against; skips (with the reason) when there is none.

    `make test` builds AUTO first, so under make this never skips.
    """
    try:
        return AutoInstall.locate()
    except AutoNotFoundError as err:
        pytest.skip(f"AUTO-07p not available: {err}")


@pytest.fixture(scope="session")
def exe_cache(tmp_path_factory) -> Path:
    """One executable cache for the whole session (builds are keyed by source hash)."""
    return tmp_path_factory.mktemp("exe-cache")
