"""chaosynth.executors: the ground floor of execution, and the backends above it that never import each other.

The answers are known by construction: tasks are integers, ``fn`` squares
them, executors finish them in reverse order or count what is in flight.
"""

from __future__ import annotations

import ast
import concurrent.futures as cf
import subprocess
import sys
from pathlib import Path

import pytest

from chaosynth import executors
from chaosynth.errors import ChaosynthError, InputError, ParameterError
from chaosynth.executors import (
    IN_FLIGHT_PER_WORKER,
    SerialExecutor,
    TaskError,
    bounded_map,
    default_jobs,
    describe_failure,
    executor_workers,
    task_failure,
)

PKG = Path(__file__).resolve().parents[1] / "chaosynth"
GROUND_FLOOR = ("chaosynth.errors", "chaosynth.executors")


def _chaosynth_imports(module: str) -> set[str]:
    """Every ``chaosynth.*`` module ``module`` (a file under chaosynth/) imports, function-level ones too."""
    out = set()
    for node in ast.walk(ast.parse((PKG / module).read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            assert node.level == 0, f"{module}: relative import"
            out.add(node.module)
            if node.module == "chaosynth":
                out.update(f"chaosynth.{a.name}" for a in node.names)
    return {m for m in out if m == "chaosynth" or m.startswith("chaosynth.")}


# ------------------------------------------------------------------ layering


def test_executors_is_ground_floor():
    assert _chaosynth_imports("executors.py") <= {"chaosynth.errors"}


def test_distributed_imports_only_the_ground_floor():
    assert _chaosynth_imports("distributed.py") <= set(GROUND_FLOOR)


def test_parallel_does_not_import_distributed():
    # chaosynth.backends only for the lazy re-export of make_executor (parallel.__getattr__)
    assert _chaosynth_imports("parallel.py") <= set(GROUND_FLOOR) | {"chaosynth.backends"}


def test_parallel_and_distributed_load_without_each_other():
    code = (
        "import sys, importlib; importlib.import_module(sys.argv[1]); "
        "print(sorted(m for m in sys.modules if m.startswith('chaosynth')))"
    )
    for mod, other in [
        ("chaosynth.parallel", "chaosynth.distributed"),
        ("chaosynth.distributed", "chaosynth.parallel"),
    ]:
        out = subprocess.run(
            [sys.executable, "-c", code, mod], capture_output=True, text=True, check=True, cwd=PKG.parent
        ).stdout
        loaded = set(ast.literal_eval(out))
        assert mod in loaded and other not in loaded and "chaosynth.backends" not in loaded, loaded


def test_public_names_still_importable_where_they_were():
    from chaosynth import backends, parallel
    from chaosynth.texture import estimate, pipeline

    assert parallel.make_executor is backends.make_executor
    assert parallel.SerialExecutor is SerialExecutor
    assert parallel.default_jobs is default_jobs
    assert parallel.pin_blas_threads is executors.pin_blas_threads
    assert pipeline.IN_FLIGHT_PER_WORKER == IN_FLIGHT_PER_WORKER
    assert pipeline.PatchError is TaskError
    assert callable(pipeline.pixel_maps_streamed) and callable(estimate.estimate_pixel_maps)
    with pytest.raises(AttributeError):
        parallel.no_such_name  # noqa: B018


def test_make_executor_serial_and_bad_jobs():
    from chaosynth.backends import make_executor

    ex, close = make_executor(1)
    assert isinstance(ex, SerialExecutor) and executor_workers(ex) == 1
    close()
    with pytest.raises(ParameterError, match="jobs: must be >= 1"):
        make_executor(0)


@pytest.mark.skipif(default_jobs() < 2, reason="one core: make_executor(2) runs serially")
def test_process_pool_says_its_workers():
    from chaosynth.parallel import ProcessPool, make_executor

    ex, close = make_executor(2)
    try:
        assert isinstance(ex, ProcessPool) and ex.max_workers == 2 and executor_workers(ex) == 2
        assert list(bounded_map(abs, range(-5, 0), ex)) == [5, 4, 3, 2, 1]
    finally:
        close()


# ------------------------------------------------------------------ helpers


class _Reversed(cf.Executor):
    """Runs nothing at submit; the first ``result()`` asked for runs every pending task, last submitted first."""

    max_workers = 2

    def __init__(self):
        self.pending: list[tuple[cf.Future, object, tuple]] = []
        self.order: list[object] = []
        self.futures: list[cf.Future] = []

    def submit(self, fn, /, *args):
        ex = self

        class Deferred(cf.Future):
            def result(self, timeout=None):
                ex.drain()
                return super().result(timeout)

        fut = Deferred()
        self.pending.append((fut, fn, args))
        self.futures.append(fut)
        return fut

    def drain(self):
        while self.pending:
            fut, fn, args = self.pending.pop()
            if not fut.set_running_or_notify_cancel():
                continue
            self.order.append(args[0])
            try:
                fut.set_result(fn(*args))
            except Exception as exc:  # noqa: BLE001 - delivered through the future
                fut.set_exception(exc)


class _Counting(cf.Executor):
    """Runs each task at submit; counts tasks submitted and not yet collected."""

    def __init__(self, max_workers=1):
        self.max_workers = max_workers
        self.live = 0
        self.most = 0

    def submit(self, fn, /, *args):
        self.live += 1
        self.most = max(self.most, self.live)
        inner = SerialExecutor().submit(fn, *args)
        outer = self

        class Tracked(cf.Future):
            def result(self, timeout=None):
                outer.live -= 1
                return inner.result(timeout)

        return Tracked()


class _Source:
    """``range(n)`` that records how many items were taken."""

    def __init__(self, n):
        self.n, self.taken = n, 0

    def __iter__(self):
        for i in range(self.n):
            self.taken += 1
            yield i


def _square(x):
    return x * x


def _boom_at(k):
    def fn(x):
        if x == k:
            raise RuntimeError("boom")
        return x

    return fn


# ------------------------------------------------------------------ bounded_map


@pytest.mark.parametrize(
    "make",
    [lambda: None, SerialExecutor, _Reversed, lambda: cf.ThreadPoolExecutor(3)],
    ids=["inline", "serial", "reversed", "threads"],
)
def test_results_come_in_task_order(make):
    ex = make()
    assert list(bounded_map(_square, range(20), ex, in_flight=5)) == [i * i for i in range(20)]
    if isinstance(ex, _Reversed):
        assert ex.order[:5] == [4, 3, 2, 1, 0]  # it really finished them backwards
    if isinstance(ex, cf.Executor):
        ex.shutdown()


@pytest.mark.parametrize("in_flight", [1, 3, 7])
def test_at_most_in_flight_tasks_are_submitted_ahead(in_flight):
    n = 12
    src, ex = _Source(n), _Counting()
    for i, res in enumerate(bounded_map(_square, src, ex, in_flight=in_flight)):
        assert res == i * i
        # result i is out, tasks i+1 .. i+in_flight are in flight, nothing more was taken
        assert src.taken == min(n, i + 1 + in_flight)
        assert ex.live == min(in_flight, n - i - 1)
    assert ex.most == in_flight


def test_default_in_flight_is_per_worker():
    ex = _Counting(max_workers=2)
    assert list(bounded_map(_square, range(50), ex)) == [i * i for i in range(50)]
    assert ex.most == IN_FLIGHT_PER_WORKER * 2


def test_default_in_flight_follows_the_module_constant(monkeypatch):
    monkeypatch.setattr(executors, "IN_FLIGHT_PER_WORKER", 3)
    ex = _Counting(max_workers=2)
    list(bounded_map(_square, range(20), ex))
    assert ex.most == 6


def test_without_executor_tasks_are_taken_one_at_a_time():
    src = _Source(6)
    for i, _ in enumerate(bounded_map(_square, src)):
        assert src.taken == i + 1


@pytest.mark.parametrize("make", [lambda: None, SerialExecutor, _Reversed], ids=["inline", "serial", "reversed"])
def test_failure_is_wrapped_with_the_task_named(make):
    with pytest.raises(TaskError) as info:
        list(bounded_map(_boom_at(3), range(10), make(), in_flight=4))
    assert str(info.value) == "task 3 failed: RuntimeError: boom"
    assert isinstance(info.value.__cause__, RuntimeError)


def test_project_errors_keep_their_class():
    def bad(x):
        if x == 1:
            raise InputError("clip too short")
        return x

    with pytest.raises(InputError, match=r"^task 1: clip too short$"):
        list(bounded_map(bad, range(4), SerialExecutor()))


def test_label_and_fail_hooks():
    tasks = [("a", 1), ("b", 0), ("c", 2)]

    def inv(t):
        return 1 / t[1]

    def fail(lab, exc):
        return ParameterError(f"item {lab!r}: {describe_failure(exc)}")

    with pytest.raises(ParameterError, match=r"^item 'b': ZeroDivisionError: division by zero$"):
        list(bounded_map(inv, tasks, _Reversed(), label=lambda pos, t: t[0], fail=fail))


class _OnDemand(_Reversed):
    """Runs a task only when its own ``result()`` is asked for."""

    def submit(self, fn, /, *args):
        class OwnResult(cf.Future):
            def result(self, timeout=None):
                if self.set_running_or_notify_cancel():
                    try:
                        self.set_result(fn(*args))
                    except Exception as exc:  # noqa: BLE001 - delivered through the future
                        self.set_exception(exc)
                return super().result(timeout)

        fut = OwnResult()
        self.futures.append(fut)
        return fut


def test_pending_tasks_are_cancelled_on_failure():
    ex = _OnDemand()
    with pytest.raises(TaskError, match="^task 0 failed"):
        list(bounded_map(_boom_at(0), range(10), ex, in_flight=4))
    assert len(ex.futures) == 4  # nothing submitted after the failure
    assert all(f.cancelled() for f in ex.futures[1:])


def test_pending_tasks_are_cancelled_when_the_caller_stops():
    ex = _Counting()
    futs = []
    real_submit = ex.submit

    def submit(fn, /, *args):
        f = real_submit(fn, *args)
        futs.append(f)
        return f

    ex.submit = submit
    it = bounded_map(_square, range(10), ex, in_flight=3)
    assert next(it) == 0
    it.close()
    assert len(futs) == 4 and all(f.cancelled() for f in futs[1:])


# ------------------------------------------------------------------ failures and workers


def test_describe_failure():
    from concurrent.futures.process import BrokenProcessPool

    assert describe_failure(BrokenProcessPool("x")) == "a worker process died (BrokenProcessPool)"
    assert describe_failure(ValueError()) == "ValueError"
    assert describe_failure(ValueError("two\n  lines")) == "ValueError: two lines"
    long = describe_failure(ValueError("x" * 500))
    assert long == "ValueError: " + "x" * 197 + "..."


def test_task_failure():
    err = task_failure("patch 4 (rows 15:40, columns 15:40)", KeyError("k"))
    assert type(err) is TaskError and isinstance(err, ChaosynthError)
    assert str(err) == "patch 4 (rows 15:40, columns 15:40) failed: KeyError: 'k'"
    err = task_failure("chunk 2", ParameterError("bad lag"))
    assert type(err) is ParameterError and str(err) == "chunk 2: bad lag"


def test_patch_and_chunk_failures_use_the_one_helper(monkeypatch):
    import numpy as np

    from chaosynth.texture import estimate
    from chaosynth.texture.pipeline import patch_failure

    assert (
        str(patch_failure(4, (15, 40, 15, 40), RuntimeError("x")))
        == "patch 4 (rows 15:40, columns 15:40) failed: RuntimeError: x"
    )
    real = estimate.estimate_embedding

    def cursed(series, **kw):  # fails on the chunk holding series 9
        if (series[0] == 99).any():
            raise RuntimeError("boom")
        return real(series, **kw)

    monkeypatch.setattr(estimate, "estimate_embedding", cursed)
    frames = np.zeros((30, 4, 5, 1), dtype=np.uint8)  # 20 series, 5 an image row
    frames[0, 1, 4, 0] = 99  # series 9: chunk 1 of 8 series (8:16, image rows 1:4)
    for ex in (None, _Reversed()):
        with pytest.raises(TaskError) as info:
            estimate.estimate_pixel_maps(frames, chunk_pixels=8, executor=ex)
        assert str(info.value) == "lag/dimension estimate 1 (series 8:16, image rows 1:4) failed: RuntimeError: boom"


def test_executor_workers():
    class Public(cf.Executor):
        max_workers = 5

    class PrivateOnly(cf.Executor):
        _max_workers = 5  # not a stdlib pool: its private attribute is not read

    assert executor_workers(Public()) == 5
    assert executor_workers(PrivateOnly()) == default_jobs()
    assert executor_workers(SerialExecutor()) == 1
    with cf.ThreadPoolExecutor(3) as threads:
        assert executor_workers(threads) == 3
