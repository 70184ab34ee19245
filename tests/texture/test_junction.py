"""The junction: the local increment forecast and its hand-over, on inputs whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.texture.coherent import CoherentParams, synthesize_coherent
from chaosynth.texture.junction import (
    GRAIN_BAND,
    fit_local_model,
    forecast_frames,
    gradient,
    gradient_targets,
    handover_weights,
    junction,
    match_gradient,
)


def wave(t, size=48, period=16, speed=1):
    """A sine grating moving ``speed`` px per frame, over a static pattern down the rows (float)."""
    tt = np.arange(t)[:, None, None, None]
    x = np.arange(size)[None, None, :, None]
    y = np.arange(size)[None, :, None, None]
    return 127 + 90 * np.sin(2 * np.pi * (x - speed * tt) / period) + 0 * y


def test_brightness_ramp_is_forecast_exactly():
    # every pixel brightens by 2 levels a frame: the increment is the model's bias, the forecast exact
    rng = np.random.default_rng(0)
    still = rng.integers(20, 120, size=(1, 24, 24, 1))
    clip = (still + 2 * np.arange(30)[:, None, None, None]).astype(np.uint8)
    new = forecast_frames(clip, 29, 5)
    truth = still + 2 * np.arange(30, 35)[:, None, None, None]
    assert np.abs(new - truth).max() < 0.05
    # persistence is 2, 4, ... levels off
    assert np.abs(clip[-1].astype(float) - truth[0]).min() == 2


def test_travelling_wave_beats_persistence():
    full = np.clip(np.rint(wave(60)), 0, 255).astype(np.uint8)
    clip, truth = full[:48], full[48:53].astype(float)
    new = forecast_frames(clip, 47, 5)
    mse = ((new - truth) ** 2).mean(axis=(1, 2, 3))
    last = ((clip[-1].astype(float) - truth) ** 2).mean(axis=(1, 2, 3))
    # the wave moves a pixel a frame: a 3x3 neighbourhood of the last two frames carries it on
    assert mse[0] < 0.05 * last[0] and mse.mean() < 0.05 * last.mean()


def test_forecast_keeps_only_past_frames():
    full = np.clip(np.rint(wave(40)), 0, 255).astype(np.uint8)
    a = forecast_frames(full, 29, 3)
    b = forecast_frames(full[:30], 29, 3)  # the frames after start are never seen
    assert np.array_equal(a, b)
    m = fit_local_model(full, end=29)
    assert m.kernels.shape == (1, 2, 3, 3) and m.bias.shape == (1,) and m.residual >= 0


def test_short_clip_gives_persistence():
    clip = np.full((1, 8, 8, 1), 77, np.uint8)
    assert np.array_equal(forecast_frames(clip, 0, 2), np.full((2, 8, 8, 1), 77, np.float32))


def test_handover_weights():
    assert handover_weights(6, 1, 3).tolist() == [1.0, 0.75, 0.5, 0.25, 0.0, 0.0]
    assert handover_weights(3, 0, 0).tolist() == [0.0, 0.0, 0.0]
    assert handover_weights(3, 5, 1).tolist() == [1.0, 1.0, 1.0]


def test_match_gradient_reaches_the_target():
    import cv2

    rng = np.random.default_rng(1)
    sharp = cv2.GaussianBlur(rng.uniform(60, 190, size=(40, 40)).astype(np.float32), (0, 0), 1.5)[..., None]
    soft = cv2.GaussianBlur(sharp, (0, 0), 1.0).reshape(sharp.shape)
    target = 1.4 * gradient(soft)  # the detail a blend or a forecast lost, brought back
    out = match_gradient(soft, target)
    assert abs(gradient(out) - target) < 0.01 * target
    # a lower target softens
    assert abs(gradient(match_gradient(sharp, 0.8 * gradient(sharp))) - 0.8 * gradient(sharp)) < 0.01 * gradient(sharp)
    # below what a 1-px blur reaches, the blur widens (sigma 2, 4) until the target is met
    blurred = gradient(cv2.GaussianBlur(sharp, (0, 0), 1.0).reshape(sharp.shape))
    low = 0.8 * blurred
    assert abs(gradient(match_gradient(sharp, low)) - low) < 0.01 * low
    assert gradient(match_gradient(sharp, low, widen=0)) > 0.99 * blurred  # without widening it stops at the blur


def test_junction_schedule():
    clip = np.clip(np.rint(wave(40)), 0, 255).astype(np.uint8)
    jn = junction(clip, 39, 2, 3)
    # a wave moving a pixel a frame keeps its contrast under the forecast: the schedule, nearly untouched
    assert len(jn) == 5
    assert np.all(jn.weights <= handover_weights(5, 2, 3) + 1e-6)
    assert np.allclose(jn.weights, [1.0, 1.0, 0.75, 0.5, 0.25], atol=0.03)
    assert np.all(np.diff(jn.weights) <= 0)
    # every wave frame has the same gradient: the targets are that gradient
    assert np.allclose(jn.targets, gradient(clip[-1]), rtol=0.02)


def test_gradient_targets_start_inside_the_clips_band():
    """An untypical last frame: the first target is the band's edge nearest to it, then the clip's mean."""
    clip = np.clip(np.rint(wave(40)), 0, 255).astype(np.uint8)
    mean = gradient(clip[0])  # every frame of the wave has this gradient
    for gain in (1.6, 0.5):  # a last frame with more (less) contrast: more (less) gradient
        c = clip.copy()
        c[-1] = np.clip(np.rint(127 + gain * (clip[-1].astype(float) - 127)), 0, 255).astype(np.uint8)
        t = gradient_targets(c, 39, 4, reach=2)
        edge = (1 + GRAIN_BAND) * mean if gain > 1 else (1 - GRAIN_BAND) * mean
        ref = (39 * mean + gradient(c[-1])) / 40  # the targets' mean over the spread frames, last one included
        assert abs(t[0] - (edge + ref) / 2) < 0.05 * mean  # half-way from the band's edge
        assert np.allclose(t[1:], t[1], rtol=1e-9) and abs(t[1] - mean) < 0.05 * mean
    # a typical last frame starts where it is
    assert np.allclose(gradient_targets(clip, 39, 3, reach=2), gradient(clip[-1]), rtol=0.02)


def test_unpredictable_clip_gets_no_forecast():
    # white noise: the forecast regresses to the mean at once, so the renderer's moments are shown from frame 1
    noise = np.random.default_rng(0).integers(0, 256, size=(40, 32, 32, 1)).astype(np.uint8)
    assert np.all(junction(noise, 39, 2, 3).weights == 0)


def test_coherent_junction_follows_the_real_continuation():
    full = np.clip(np.rint(wave(60, size=32)), 0, 255).astype(np.uint8)
    clip, truth = full[:48], full[48:50].astype(float)
    new, _ = synthesize_coherent(clip, 10, params=CoherentParams(patch=16, overlap=6))
    last = ((clip[-1].astype(float) - truth) ** 2).mean()
    assert ((new[:2] - truth) ** 2).mean() < 0.1 * last
    again, _ = synthesize_coherent(clip, 10, params=CoherentParams(patch=16, overlap=6))
    assert np.array_equal(new, again)
    # without the junction the first frame is another source moment: the wave's next phase, exactly
    off, _ = synthesize_coherent(clip, 10, params=CoherentParams(patch=16, overlap=6, hold=0, handover=0))
    d = ((off[:, None].astype(float) - clip[None, :16].astype(float)) ** 2).mean(axis=(2, 3, 4)).min(axis=1)
    assert np.median(d) < 1.0


def test_junction_needs_the_clip_end():
    # in the middle of the clip the tracks continue: the junction is not used, the source continues exactly
    full = np.clip(np.rint(wave(40, size=32)), 0, 255).astype(np.uint8)
    a, _ = synthesize_coherent(full, 3, params=CoherentParams(patch=16, overlap=6), start=10)
    b, _ = synthesize_coherent(full, 3, params=CoherentParams(patch=16, overlap=6, hold=0, handover=0), start=10)
    assert np.array_equal(a, b)


@pytest.mark.parametrize("field", ["hold", "handover"])
def test_params_checked(field):
    with pytest.raises(ParameterError):
        CoherentParams(**{field: -1})
    with pytest.raises(ParameterError):
        CoherentParams(**{field: True})
    with pytest.raises(ParameterError):
        CoherentParams(w_junction=-1.0)
