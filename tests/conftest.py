"""Shared fixtures: where the external test data lives.

The data (Moving AI maps, SYNTCOMP parity games) is read-only and never
copied into the repo.  It is looked up in ``$OTG_SHARED_DATA`` or, by
default, ``../shared/data`` beside the checkout; tests that need it are
skipped with a clear reason when it is absent.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

REPO = Path(__file__).resolve().parents[1]


def shared_data_dir() -> Path:
    env = os.environ.get("OTG_SHARED_DATA")
    return Path(env) if env else REPO.parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    root = shared_data_dir()
    if not root.is_dir():
        pytest.skip(f"external test data not found at {root} (set OTG_SHARED_DATA to its folder)")
    return root
