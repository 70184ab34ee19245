import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.predict import make_predictor
from chaosynth.predict.no_stall import LOOP_PERIODS, NoStallGuard, dominant_period, loop_settings, loop_window


def test_guard_with_memory_one_forbids_the_last_window():
    g = NoStallGuard(50, window=3, memory=1, neighbours=4)
    assert g.banned is None
    assert g.step(10) == slice(7, 11)
    assert g.step(1) == slice(0, 2)  # clipped at row 0
    assert g.banned == slice(0, 2)


def test_guard_with_memory_remembers_several_windows():
    g = NoStallGuard(40, window=2, memory=2, neighbours=3)
    first = g.step(10)
    assert np.flatnonzero(first).tolist() == [8, 9, 10]
    second = g.step(30)
    assert np.flatnonzero(second).tolist() == [8, 9, 10, 28, 29, 30]
    third = g.step(20)  # the oldest (10) is forgotten
    assert np.flatnonzero(third).tolist() == [18, 19, 20, 28, 29, 30]


def test_guard_keeps_enough_rows_for_the_neighbours():
    g = NoStallGuard(12, window=4, memory=3, neighbours=4)
    assert np.flatnonzero(g.step(4)).tolist() == [0, 1, 2, 3, 4]  # 7 rows left
    # both windows would forbid rows 0..9 and leave 2 rows for 4 neighbours: only the last window stays
    assert g.step(9) == slice(5, 10)


def test_guard_arguments_are_checked():
    with pytest.raises(ParameterError, match="memory"):
        NoStallGuard(10, window=2, memory=0, neighbours=2)
    with pytest.raises(ParameterError, match="window"):
        NoStallGuard(10, window=-1, memory=1, neighbours=2)
    assert NoStallGuard.applies(11, 2, 8) and not NoStallGuard.applies(10, 2, 8)


def test_loop_window_goes_back_whole_periods():
    assert loop_window(128.0, 300) == 192  # two periods fit: loops go back two
    assert loop_window(128.0, 200) == 64
    assert loop_window(128.0, 100) is None
    assert loop_window(float("nan"), 300) is None
    assert loop_window(1.0, 300) is None


def test_loop_settings():
    assert loop_settings(128.0, 300, 2, 12) == (192, 13)
    assert loop_settings(128.0, 300, 108, 12) is None  # 192 + 108 rows do not leave the guard room
    assert loop_settings(float("nan"), 300, 2, 12) is None


def test_dominant_period_of_a_stride():
    fps = 120.0
    t = np.arange(600) / fps
    x = np.column_stack([np.sin(2 * np.pi * t / 1.1), np.cos(2 * np.pi * t / 1.1), np.full(600, 2.0)])
    assert dominant_period(x) == pytest.approx(1.1 * fps, abs=1.5)  # the biased autocorrelation pulls it a little short
    assert LOOP_PERIODS == (0.3 * fps, 3.0 * fps)
    assert np.isnan(dominant_period(np.ones((600, 2))))  # nothing moves
    assert np.isnan(dominant_period(x, (150.0, 250.0)))  # no peak between one and two periods


def test_no_stall_keeps_a_forecast_from_freezing():
    # a sine, then a slow ramp away from it: the last state's nearest row is its own predecessor,
    # whose successor is the state itself -- a fixed point of the update
    t = np.arange(200)
    x = np.concatenate([np.sin(2 * np.pi * t / 25), np.linspace(2.0, 2.1, 21)])[:, None]
    opts = dict(lags=1, dims=2, neighbours=1, pull=0.0, standardize="none")
    free = make_predictor("kernel", no_stall=False, **opts).fit(x).forecast(60)
    guarded = make_predictor("kernel", no_stall=True, **opts).fit(x).forecast(60)
    assert np.ptp(free) < 1e-12  # frozen at the last sample
    assert np.all(np.abs(np.diff(guarded[:, 0])) > 1e-3)  # never the same sample twice in a row
