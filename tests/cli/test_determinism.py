"""Same input and options, same bytes, for any --jobs: .avi, .mkv and .mp4 outputs of texture."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main
from chaosynth.io.video import write_video


@pytest.fixture(scope="module")
def small_clip(tmp_path_factory):
    rng = np.random.default_rng(3)
    t = np.arange(24)[:, None, None, None]
    y, x = np.mgrid[:24, :24]
    frames = 120 + 90 * np.sin(2 * np.pi * (t / 8.0 + x[None, :, :, None] / 24.0 + y[None, :, :, None] / 30.0))
    frames = (frames + rng.normal(0, 6, (24, 24, 24, 3))).clip(0, 255).astype(np.uint8)
    p = tmp_path_factory.mktemp("clip") / "waves.avi"
    write_video(p, frames, 12)
    return p


@pytest.mark.parametrize("ext", [".avi", ".mkv", ".mp4"])
def test_jobs_1_and_2_give_the_same_bytes(small_clip, tmp_path, ext):
    blobs = []
    for i, jobs in enumerate([1, 2, 2]):
        out = tmp_path / f"o{i}{ext}"
        r = CliRunner().invoke(
            main,
            [
                "texture",
                str(small_clip),
                "-n",
                "40",
                "--patch",
                "8",
                "--overlap",
                "2",
                "-j",
                str(jobs),
                "-q",
                "-o",
                str(out),
            ],
        )
        assert r.exit_code == 0, r.output
        blobs.append(out.read_bytes())
    assert blobs[0] == blobs[1] == blobs[2]
