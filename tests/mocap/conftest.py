"""Fixtures of the mocap tests: the bundled CMU 07 skeleton and walk 07_01 (parsed once)."""

from __future__ import annotations

from pathlib import Path

import pytest

from chaosynth.mocap.amc import read_amc
from chaosynth.mocap.asf import read_asf

BUNDLED = Path(__file__).resolve().parents[2] / "samples"


@pytest.fixture(scope="session")
def skel07():
    return read_asf(BUNDLED / "07.asf")


@pytest.fixture(scope="session")
def walk07(skel07):
    return read_amc(BUNDLED / "07_01.amc", skel07)


@pytest.fixture(scope="session")
def walk07_positions(skel07, walk07):
    from chaosynth.mocap.skeleton import forward_kinematics

    return forward_kinematics(skel07, walk07.values)
