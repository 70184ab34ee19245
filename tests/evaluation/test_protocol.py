"""The generic three-protocol driver (chaosynth.evaluation.protocol), on toy methods whose errors are known."""

from __future__ import annotations

import json

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.evaluation import evaluate_series
from chaosynth.evaluation.protocol import (
    DEFAULT_TRAIN_FRACTION,
    Evaluation,
    cumulative,
    plan,
    run_protocols,
    split_point,
)
from chaosynth.params import PredictParams

#: Toy methods: the label is the method name; the forecast is the truth plus this offset.
OFFSETS = {"last": 0.0, "loop": 2.0}
HORIZONS = (1, 3, "all")


def _toy(truth, calls):
    """Protocol functions of a toy kind: forecast = truth + offset of the method (errors known)."""

    def heldout(p, stage):
        calls.append(("heldout", p.method))
        if stage:
            stage(0, 1)
        pred = truth + OFFSETS[p.method]
        per_frame = ((pred - truth) ** 2).mean(axis=1)
        return {"mse": cumulative(per_frame, HORIZONS)}, pred, {"mse": per_frame}

    def long(p, stage):
        calls.append(("long", p.method))
        if stage:
            stage(0, 1)
        return {"level": float(OFFSETS[p.method])}, np.full((5, truth.shape[1]), OFFSETS[p.method])

    def in_sample(p, stage):
        calls.append(("in_sample", p.method))
        if stage:
            stage(0, 1)
        return {"mse": OFFSETS[p.method] ** 2}, truth[:2] + OFFSETS[p.method]

    return heldout, long, in_sample


def _methods():
    return {"exact": PredictParams(method="last"), "off2": PredictParams(method="loop")}


def test_plan_checks_and_split():
    pl = plan("toy", 100, _methods(), train_fraction=0.67, length=1.5, horizons=HORIZONS, min_train=12)
    assert (pl.n_train, pl.n_long, pl.s0) == (67, 150, 34)
    s = pl.summary
    assert s["kind"] == "toy" and s["train_frames"] == 67 and s["test_frames"] == 33
    assert s["horizons"] == ["1", "3", "all"] and s["in_sample_frames"] == 100 - 34 - 1
    assert list(s["methods"]) == ["exact", "off2"]
    assert s["methods"]["exact"]["method"] == "last" and set(s["methods"]["exact"]) == {
        "method",
        "n_components",
        "seed",
    }
    # the long output is at least n + margin frames
    assert (
        plan(
            "toy", 100, _methods(), train_fraction=0.67, length=1.001, horizons=HORIZONS, min_train=12, long_margin=9
        ).n_long
        == 109
    )
    with pytest.raises(ParameterError, match="at least one method"):
        plan("toy", 100, {}, train_fraction=0.67, length=2, horizons=HORIZONS, min_train=12)
    with pytest.raises(ParameterError, match="PredictParams"):
        plan("toy", 100, {"x": "kernel"}, train_fraction=0.67, length=2, horizons=HORIZONS, min_train=12)
    with pytest.raises(ParameterError, match="at least 40"):
        plan("toy", 50, _methods(), train_fraction=0.67, length=2, horizons=HORIZONS, min_train=40)
    with pytest.raises(ParameterError, match="longer than the input"):
        plan("toy", 100, _methods(), train_fraction=0.67, length=1, horizons=HORIZONS, min_train=12)


def test_split_point_is_round_of_the_fraction():
    assert DEFAULT_TRAIN_FRACTION == 0.67
    assert [split_point(n) for n in (100, 306, 316, 329, 343)] == [67, 205, 212, 220, 230]
    assert split_point(10, 0.5, min_train=5) == 5


def test_run_protocols_on_a_toy_kind_gives_the_known_errors():
    truth = np.arange(12, dtype=float).reshape(4, 3)
    calls, progress = [], []
    pl = plan("toy", 10, _methods(), train_fraction=0.6, length=1.5, horizons=HORIZONS, min_train=2)
    heldout, long, in_sample = _toy(truth, calls)
    ev = Evaluation("toy", pl.summary, truth, truth)
    out = run_protocols(
        ev,
        pl.methods,
        heldout=heldout,
        long=long,
        in_sample=in_sample,
        on_progress=lambda label, d, t: progress.append((label, d, t)),
        keep_outputs=True,
    )
    assert out is ev
    s = ev.summary
    # forecast = truth + offset: the squared error is offset^2 at every horizon
    assert s["heldout"]["exact"]["mse"] == {"1": 0.0, "3": 0.0, "all": 0.0}
    assert s["heldout"]["off2"]["mse"] == {"1": 4.0, "3": 4.0, "all": 4.0}
    assert s["in_sample"]["off2"]["mse"] == 4.0 and s["long"]["off2"]["level"] == 2.0
    for sec in ("heldout", "long", "in_sample"):
        for m in ("exact", "off2"):
            assert s[sec][m]["seconds"] >= 0
    assert s["errors"] == {}
    # order: every protocol of one method, then the next method; one progress label per protocol
    assert calls == [
        ("heldout", "last"),
        ("long", "last"),
        ("in_sample", "last"),
        ("heldout", "loop"),
        ("long", "loop"),
        ("in_sample", "loop"),
    ]
    assert [p[0] for p in progress] == [
        "held-out exact",
        "long exact",
        "in-sample exact",
        "held-out off2",
        "long off2",
        "in-sample off2",
    ]
    np.testing.assert_array_equal(ev.heldout["off2"], truth + 2)
    np.testing.assert_array_equal(ev.curves["off2"]["mse"], np.full(4, 4.0))
    assert ev.long["exact"].shape == (5, 3) and ev.in_sample["exact"].shape == (2, 3)
    json.dumps(s, allow_nan=False)


def test_run_protocols_records_a_failed_protocol_and_goes_on():
    truth = np.zeros((4, 2))
    calls = []
    heldout, _, in_sample = _toy(truth, calls)

    def long(p, stage):
        if p.method == "loop":
            raise ParameterError("too short for a loop")
        return {"level": 0.0}, truth

    pl = plan("toy", 10, _methods(), train_fraction=0.6, length=1.5, horizons=HORIZONS, min_train=2)
    ev = run_protocols(
        Evaluation("toy", pl.summary, truth, truth),
        pl.methods,
        heldout=heldout,
        long=long,
        in_sample=in_sample,
        keep_outputs=True,
    )
    s = ev.summary
    assert s["long"]["off2"] is None and s["errors"] == {"off2": {"long": "too short for a loop"}}
    assert "off2" not in ev.long and "exact" in ev.long
    assert s["in_sample"]["off2"]["mse"] == 4.0  # the next protocol still ran
    # without keep_outputs nothing is kept, the figures are the same
    ev2 = run_protocols(
        Evaluation(
            "toy",
            plan("toy", 10, _methods(), train_fraction=0.6, length=1.5, horizons=HORIZONS, min_train=2).summary,
            truth,
            truth,
        ),
        pl.methods,
        heldout=heldout,
        long=long,
        in_sample=in_sample,
    )
    assert ev2.heldout == {} and ev2.long == {} and ev2.curves.keys() == {"exact", "off2"}

    def broken(p, stage):
        raise RuntimeError("a bug, not a bad input")

    with pytest.raises(RuntimeError):
        run_protocols(
            Evaluation("toy", pl.summary, truth, truth), pl.methods, heldout=broken, long=long, in_sample=in_sample
        )


def test_evaluate_series_on_a_ramp_gives_the_persistence_errors():
    # x_t = t: 'last' repeats the last training value, so step k of the forecast is off by exactly k
    t = 100
    x = np.arange(t, dtype=float)
    ev = evaluate_series(x, {"last": PredictParams(method="last")}, length=1.5, keep_outputs=True)
    s = ev.summary
    n_train = split_point(t)
    assert s["train_frames"] == n_train == 67
    np.testing.assert_array_equal(ev.heldout["last"][:, 0], np.full(t - n_train, n_train - 1.0))
    k = np.arange(1, t - n_train + 1, dtype=float)
    for h in ("1", "5", "10", "25"):
        assert s["heldout"]["last"]["mse"][h] == pytest.approx(np.mean(k[: int(h)] ** 2))
    assert s["heldout"]["last"]["mse"]["all"] == pytest.approx(np.mean(k**2))
    assert s["heldout"]["last"]["mse"]["50"] is None  # beyond the 33 held-out steps
    truth_sd = x[n_train:].std()
    assert s["heldout"]["last"]["nrmse"]["all"] == pytest.approx(np.sqrt(np.mean(k**2)) / truth_sd)
    # in-sample from floor(0.34 T) = 34: off by 1 .. 65
    s0 = s["in_sample_start"]
    k0 = np.arange(1, t - s0, dtype=float)
    assert s0 == 34 and s["in_sample"]["last"]["mse"] == pytest.approx(np.mean(k0**2))
    assert ev.long["last"].shape == (50, 1)
