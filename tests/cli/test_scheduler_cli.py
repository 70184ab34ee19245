"""--scheduler on mocap and evaluate: same results as the local run (dask LocalCluster)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main

pytest.importorskip("distributed", reason="the dask extra (pip install chaosynth[dask]) is not installed")


def test_mocap_scheduler_local_same_bytes(samples, tmp_path):
    outs = []
    for i, extra in enumerate([[], ["--scheduler", "local"]]):
        out = tmp_path / f"m{i}.amc"
        r = CliRunner().invoke(
            main, ["mocap", str(samples / "07_01.amc"), "--frames", "400", "-o", str(out), "-q", *extra]
        )
        assert r.exit_code == 0, r.output
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]


def test_evaluate_scheduler_local_same_figures(tmp_path, samples):
    from chaosynth.io.video import read_video, write_video

    fr = read_video(samples / "tree.avi", gray=True, max_frames=40).frames[:, 100:132, 150:182]
    clip = tmp_path / "c.avi"
    write_video(clip, fr, 15)
    res = []
    for extra in ([], ["--scheduler", "local", "--jobs", "2"]):
        r = CliRunner().invoke(main, ["evaluate", str(clip), "--methods", "kernel,last", "--json", "-q", *extra])
        assert r.exit_code == 0, r.output
        res.append(json.loads(r.stdout))
    a, b = (x["heldout"]["kernel"]["mse"]["all"] for x in res)
    assert np.isclose(a, b, rtol=0, atol=0)
