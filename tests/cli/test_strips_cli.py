"""`chaosynth texture` on a clip of rising vertical streaks: strips, said in the summary, same bytes for any --jobs."""

from __future__ import annotations

import json

import cv2
import numpy as np
from click.testing import CliRunner

from chaosynth.cli.main import main
from chaosynth.io.video import write_video


def test_rising_streaks_render_in_strips_with_the_same_bytes_for_any_jobs(tmp_path):
    rng = np.random.default_rng(5)
    s = np.empty((30, 40))
    s[0] = rng.standard_normal(40)
    for i in range(1, 30):  # streaks across that change from frame to frame, a little brightness rising
        s[i] = 0.8 * s[i - 1] + 0.6 * rng.standard_normal(40)
    s = np.stack([cv2.GaussianBlur(r[None, :], (0, 0), 1.5)[0] for r in s])
    y = np.arange(40)[None, :, None]
    v = 127 + 300 * s[:, None, :] * (1 + 0.1 * np.sin(2 * np.pi * (y + 2 * np.arange(30)[:, None, None]) / 24))
    clip = tmp_path / "streaks.mkv"
    write_video(clip, np.clip(np.rint(v), 0, 255).astype(np.uint8)[..., None], 12)
    blobs = []
    for jobs in (1, 2):
        out = tmp_path / f"o{jobs}.mkv"
        r = CliRunner().invoke(main, ["texture", str(clip), "-n", "50", "-o", str(out), "--jobs", str(jobs), "--json"])
        assert r.exit_code == 0, r.output
        summary = json.loads(r.stdout)
        assert summary["strips"] is True and summary["patch_height"] == 40
        blobs.append(out.read_bytes())
    assert blobs[0] == blobs[1]
    r = CliRunner().invoke(main, ["texture", str(clip), "-n", "50", "-o", str(tmp_path / "o.mkv")])
    assert r.exit_code == 0 and "strips" in r.stderr and "px wide" in r.stderr
