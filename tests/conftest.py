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


# The bundled CMU 07 skeleton and walk 07_01, parsed once (mocap and CLI tests).
BUNDLED = Path(__file__).resolve().parents[1] / "samples"


@pytest.fixture(scope="session")
def skel07():
    from chaosynth.mocap.asf import read_asf

    return read_asf(BUNDLED / "07.asf")


@pytest.fixture(scope="session")
def walk07(skel07):
    from chaosynth.mocap.amc import read_amc

    return read_amc(BUNDLED / "07_01.amc", skel07)


@pytest.fixture(scope="session")
def walk07_positions(skel07, walk07):
    from chaosynth.mocap.skeleton import forward_kinematics

    return forward_kinematics(skel07, walk07.values)


@pytest.fixture
def executors_started(monkeypatch) -> list:
    """The ``jobs`` of every ``make_executor`` call the test makes (each runs in-process instead)."""
    import chaosynth.backends as backends

    started: list = []
    real = backends.make_executor

    def spy(jobs=None, scheduler=None):
        started.append(jobs)
        return real(1, scheduler)

    monkeypatch.setattr(backends, "make_executor", spy)
    return started
