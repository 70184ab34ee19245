"""The dask path: a two-worker LocalCluster gives the bytes of the serial run and the process pool.

Also: BLAS pinned to one thread on the workers, a dying worker is retried, a
patch that fails for good is named in a one-line error, and asking for dask
without it installed says ``pip install chaosynth[dask]``.
"""

from __future__ import annotations

import concurrent.futures as cf
import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main
from chaosynth.errors import ChaosynthError
from chaosynth.io.video import read_video, write_video
from chaosynth.parallel import make_executor
from chaosynth.params import PredictParams
from chaosynth.texture.pipeline import PatchTask, synthesize_texture

HAVE_DASK = importlib.util.find_spec("distributed") is not None
needs_dask = pytest.mark.skipif(not HAVE_DASK, reason="dask.distributed is not installed (extra 'dask')")

PARAMS = PredictParams(standardize="none", bandwidth=0.25, neighbours=8)
N_NEW = 16


@pytest.fixture(scope="module")
def clip(request) -> np.ndarray:
    """24 grey frames of the bundled tree clip, cropped to 55x55 (3x3 = 9 patches)."""
    frames = read_video(Path(__file__).resolve().parents[1] / "samples" / "tree.avi", gray=True, max_frames=24).frames
    return np.ascontiguousarray(frames[:, 100:155, 130:185])


@pytest.fixture(scope="module")
def serial(clip):
    new, _ = synthesize_texture(clip, N_NEW, params=PARAMS)
    return new


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes, one thread each; a patch is retried once after its worker dies."""
    if not HAVE_DASK:
        pytest.skip("dask.distributed is not installed")
    import dask
    from distributed import LocalCluster

    from chaosynth.distributed import LOCAL_CLUSTER_CONFIG

    with dask.config.set({"distributed.scheduler.allowed-failures": 1, **LOCAL_CLUSTER_CONFIG}):
        cl = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=50)
    yield cl
    cl.close()


@pytest.fixture
def dask_ex(cluster):
    ex, close = make_executor(None, cluster.scheduler_address)
    yield ex
    close()


@needs_dask
def test_local_cluster_matches_serial_and_pool(clip, serial, dask_ex):
    new, stats = synthesize_texture(clip, N_NEW, params=PARAMS, executor=dask_ex)
    assert stats["patches"] == 9
    assert new.dtype == np.uint8 and new.shape == (N_NEW, 55, 55, 1)
    assert np.array_equal(new, serial)
    pool, close = make_executor(2)
    try:
        by_pool, _ = synthesize_texture(clip, N_NEW, params=PARAMS, executor=pool)
    finally:
        close()
    assert np.array_equal(by_pool, serial)


@needs_dask
def test_workers_receive_one_patch_only(clip, dask_ex):
    """Every patch task carries one patch's pixels (25x25 at most), every estimate task a chunk of series."""
    seen = []

    class Spy(cf.Executor):
        max_workers = 2

        def submit(self, fn, *args):
            seen.extend(args)
            return dask_ex.submit(fn, *args)

    synthesize_texture(clip, N_NEW, params=PARAMS, executor=Spy())
    patches = [t for t in seen if isinstance(t, PatchTask)]
    chunks = [t for t in seen if not isinstance(t, PatchTask)]  # per-pixel lag/dimension estimates
    assert len(patches) == 9
    assert all(t.data.shape[0] == clip.shape[0] and t.data.shape[1] <= 25 and t.data.shape[2] <= 25 for t in patches)
    assert sum(t.data.nbytes for t in patches) < 3 * clip.nbytes
    assert all(t.series.shape[1] <= 2048 for t in chunks)


@needs_dask
def test_scheduler_local_pins_blas_on_two_workers():
    ex, close = make_executor(2, "local")
    try:
        info = ex.client.run(_blas_threads)
        assert len(info) == 2
        assert all(v and max(v) == 1 for v in info.values())
        # dask's MALLOC_TRIM_THRESHOLD_ made every numpy temporary an mmap (1.5x slower patches)
        if "MALLOC_TRIM_THRESHOLD_" not in os.environ:  # (unless this environment sets it itself)
            assert set(ex.client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_").values()) == {None}
        assert ex.max_workers == 2
    finally:
        close()


def _blas_threads():
    from threadpoolctl import threadpool_info

    return [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]


# ------------------------------------------------------------------ failures


def _flaky(fn, task, marker_dir, index, mode):
    """Run ``fn(task)``; for patch ``index``: die/raise on the first try (``once``) or always."""
    if isinstance(task, PatchTask) and task.index == index:
        marker = Path(marker_dir) / f"tried-{index}"
        first = not marker.exists()
        marker.touch()
        if mode == "die-once" and first or mode == "die-always":
            os._exit(13)
        if mode == "raise-once" and first:
            raise RuntimeError("transient failure")
        if mode == "raise-always":
            raise RuntimeError("this patch is cursed")
    return fn(task)


class _Injector(cf.Executor):
    """Submits ``_flaky(fn, task, ...)`` instead of ``fn(task)``.

    ``one_at_a_time`` waits for the previous task before submitting the next.
    A worker that dies takes every task the scheduler had queued on it down
    too, so with several tasks in flight a patch sharing the dying worker can
    run out of retries first and be the one named; one task at a time, the
    only task on the dying worker is the failing patch.
    """

    def __init__(self, inner, *extra, one_at_a_time=False):
        self.inner, self.extra = inner, extra
        self.max_workers = inner.max_workers
        self.one_at_a_time, self.last = one_at_a_time, None

    def submit(self, fn, *args):
        if self.one_at_a_time and self.last is not None:
            cf.wait([self.last])
        self.last = self.inner.submit(_flaky, fn, *args, *self.extra)
        return self.last


@needs_dask
@pytest.mark.parametrize("mode", ["die-once", "raise-once"])
def test_failed_patch_is_retried(clip, serial, dask_ex, tmp_path, mode):
    new, _ = synthesize_texture(clip, N_NEW, params=PARAMS, executor=_Injector(dask_ex, str(tmp_path), 4, mode))
    assert (tmp_path / "tried-4").exists()
    assert np.array_equal(new, serial)


@needs_dask
@pytest.mark.parametrize("mode, why", [("die-always", "died"), ("raise-always", "this patch is cursed")])
def test_patch_failing_for_good_is_named(clip, dask_ex, tmp_path, mode, why):
    with pytest.raises(ChaosynthError) as info:
        ex = _Injector(dask_ex, str(tmp_path), 4, mode, one_at_a_time=True)
        synthesize_texture(clip, N_NEW, params=PARAMS, executor=ex)
    msg = str(info.value)
    # patch 4 is the middle one of the 3x3 grid (patch 25, overlap 10): rows 15:40, columns 15:40
    assert msg.startswith("patch 4 (rows 15:40, columns 15:40)") and why in msg
    assert "\n" not in msg


# ------------------------------------------------------------------ CLI


@pytest.fixture(scope="module")
def small_avi(clip, tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("clip") / "tree_crop.avi"
    write_video(p, clip, 15)
    return p


@needs_dask
def test_cli_scheduler_local_same_bytes_as_serial(small_avi, tmp_path):
    runner = CliRunner()
    outs = {}
    for name, extra in [("serial", ["--jobs", "1"]), ("dask", ["--scheduler", "local", "--jobs", "2"])]:
        out = tmp_path / f"{name}.avi"
        r = runner.invoke(main, ["texture", str(small_avi), "--frames", str(24 + N_NEW), "-o", str(out), "-q", *extra])
        assert r.exit_code == 0, r.output
        outs[name] = read_video(out).frames
    assert np.array_equal(outs["serial"], outs["dask"])
    assert outs["dask"].shape == (24 + N_NEW, 55, 55, 1)


def test_missing_dask_is_a_one_line_error(monkeypatch, small_avi, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)  # "import distributed" now raises ImportError
    with pytest.raises(ChaosynthError, match=r"pip install chaosynth\[dask\]"):
        make_executor(2, "local")
    r = CliRunner().invoke(
        main, ["texture", str(small_avi), "--frames", "30", "-o", str(tmp_path / "o.avi"), "--scheduler", "local", "-q"]
    )
    assert r.exit_code == 1
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("Error:") and "pip install chaosynth[dask]" in lines[0]
    assert not (tmp_path / "o.avi").exists()


def test_unreachable_scheduler_is_a_one_line_error():
    if not HAVE_DASK:
        pytest.skip("dask.distributed is not installed")
    from chaosynth.distributed import dask_executor

    with pytest.raises(ChaosynthError, match="could not reach a dask scheduler at tcp://127.0.0.1:9 within 1 s"):
        dask_executor("tcp://127.0.0.1:9", connect_timeout="1s")


# ------------------------------------------------------------------ bounded work in flight


class _Counting(cf.Executor):
    """Serial executor that records how many submitted tasks were not yet collected."""

    max_workers = 1

    def __init__(self):
        self.live = 0
        self.most = 0
        self.kinds = set()

    def submit(self, fn, *args):
        self.live += 1
        self.most = max(self.most, self.live)
        self.kinds.add(type(args[0]).__name__)
        fut = cf.Future()
        fut.set_result(fn(*args))
        outer = self

        class Tracked(cf.Future):
            def result(self, timeout=None):
                outer.live -= 1
                return fut.result()

        return Tracked()


def test_tasks_in_flight_are_bounded(clip, serial, monkeypatch):
    from chaosynth import executors

    monkeypatch.setattr(executors, "IN_FLIGHT_PER_WORKER", 3)
    ex = _Counting()
    new, _ = synthesize_texture(clip, N_NEW, params=PARAMS, executor=ex)
    assert np.array_equal(new, serial)
    assert ex.most == 3 and ex.kinds == {"PatchTask", "PixelEstimateTask"}


def test_streamed_pixel_maps_equal_the_clip_estimate(clip):
    """Chunked, streamed and on an executor, the maps are the estimate of all the clip's series at once."""
    from chaosynth.embedding.estimate import estimate_embedding
    from chaosynth.texture.estimate import estimate_pixel_maps
    from chaosynth.texture.pipeline import pixel_maps_streamed

    opts = dict(max_dim=10, dim_method="fnn", fnn_threshold=0.05)
    ref = estimate_embedding(clip.reshape(clip.shape[0], -1).astype(np.float64), keep_curves=False, **opts)
    ex = _Counting()
    got = pixel_maps_streamed(clip, options=opts, chunk_pixels=500, executor=ex, in_flight=2)
    assert ex.most == 2  # 3025 series in 7 chunks, two alive at a time
    serial = estimate_pixel_maps(clip, options=opts, chunk_pixels=333)
    for k in ("lags", "dims", "constant"):
        assert np.array_equal(getattr(got, k).reshape(-1), getattr(ref, k))
        assert np.array_equal(getattr(serial, k).reshape(-1), getattr(ref, k))
