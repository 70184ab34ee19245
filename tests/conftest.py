"""Shared fixtures: paths to bundled samples and to ../shared/data when present."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
SAMPLES = REPO / "samples"
SHARED = Path(os.environ.get("CHAOSYNTH_SHARED_DATA", REPO.parent / "shared" / "data"))


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def samples() -> Path:
    return SAMPLES


@pytest.fixture
def shared_data() -> Path:
    """``../shared/data``; tests using it are skipped on a clone without it."""
    if not SHARED.is_dir():
        pytest.skip(f"shared data folder {SHARED} is absent (only in the development workspace)")
    return SHARED
