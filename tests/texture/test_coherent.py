"""The coherent renderer, its moments and its seams, on inputs whose right answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.metrics import grain, seam_score
from chaosynth.texture.coherent import CoherentParams, limit_change, synthesize_coherent
from chaosynth.texture.moments import auto_patch, block_mean, correlation_length, patch_distance_tables
from chaosynth.texture.seams import (
    cut_mask,
    feather_weights,
    mend_lines,
    min_cut,
    piece_gradients,
    screened_poisson,
    smooth_cut,
)


def travelling_wave(t=48, size=48, period=16, speed=2, channels=1):
    """A sine grating moving ``speed`` px per frame: every frame is a shifted copy of one image."""
    tt = np.arange(t)[:, None, None, None]
    x = np.arange(size)[None, None, :, None]
    y = np.arange(size)[None, :, None, None]
    v = 127 + 90 * np.sin(2 * np.pi * (x - speed * tt) / period) + 20 * np.sin(2 * np.pi * y / 24)
    return np.repeat(np.clip(np.rint(v), 0, 255).astype(np.uint8), channels, axis=3)


def blurred_noise(t, size, seed):
    """``t`` frames of independent noise, each blurred (sigma 1.5 px): no moment follows from another."""
    import cv2

    base = np.random.default_rng(seed).normal(size=(t, size, size, 1))
    clip = np.stack([cv2.GaussianBlur(f, (0, 0), 1.5)[..., None] for f in base])
    return np.clip(127 + 400 * clip, 0, 255).astype(np.uint8)


def test_travelling_wave_continues_as_the_wave():
    clip = travelling_wave()
    new, stats = synthesize_coherent(clip, 40, params=CoherentParams(patch=16, overlap=6))
    assert new.shape == (40, 48, 48, 1) and new.dtype == np.uint8
    # every synthesized frame after the junction's forecast is one of the wave's own phases (period 8 frames)
    p = CoherentParams()
    d = ((new[p.hold + p.handover :, None].astype(float) - clip[None, :8].astype(float)) ** 2).mean(axis=(2, 3, 4))
    nearest = d.min(axis=1)
    # exact phases, apart from rounding, softened cuts and the odd cross-fade: RMS 5 of the wave's 180 levels at most
    assert np.median(nearest) < 1.0 and nearest.max() < 25.0
    assert seam_score(clip, new)["seam_score"] <= 1.2
    g = grain(clip, new)
    assert 0.9 <= g["grain"] <= 1.1
    assert stats["method"] == "coherent" and stats["patch"] == 16


def test_same_input_same_bytes_and_start_in_the_middle():
    clip = travelling_wave(t=30, size=32, channels=3)
    a, _ = synthesize_coherent(clip, 12)
    b, _ = synthesize_coherent(clip, 12)
    assert a.tobytes() == b.tobytes()
    mid, _ = synthesize_coherent(clip, 5, start=10, params=CoherentParams(patch=16, overlap=6))
    assert mid.shape == (5, 32, 32, 3)
    # from the middle of the clip the natural continuation is the clip itself
    assert np.abs(mid[0].astype(int) - clip[11].astype(int)).max() <= 2


def test_random_noise_video_is_not_replayed():
    clip = blurred_noise(60, 40, 0)
    new, stats = synthesize_coherent(clip, 30, params=CoherentParams(patch=16, overlap=6))
    # several source moments in every frame: not a copy of one source frame
    assert stats["moments_per_frame"] >= 3
    from chaosynth.metrics import near_copies

    assert near_copies(clip, new)["fraction"] <= 0.5


@pytest.mark.parametrize(
    "bad",
    [
        dict(patch=0),
        dict(patch=10, overlap=10),
        dict(w_seam=-1),
        dict(share_cap=1.0),
        dict(neighbours=0),
        dict(widen=0),
        dict(lag=True),
        dict(soften=float("nan")),
        dict(w_jump=-1),
        dict(jump_cap=float("inf")),
        dict(fade_needed="yes"),
        dict(w_cover=-0.5),
        dict(cover_radius=-1),
        dict(cover_track=1),
        dict(fade_structure=-1.0),
        dict(fade_structure=float("nan")),
        dict(change_limit=0),
        dict(change_limit=101.0),
        dict(change_limit=True),
        dict(hold_tracks=1),
        dict(w_drift=-1.0),
        dict(w_drift=float("nan")),
        dict(drift_tol=-0.1),
        dict(poisson=-1.0),
        dict(poisson=float("inf")),
    ],
)
def test_bad_settings_name_the_setting(bad):
    with pytest.raises(ParameterError) as err:
        CoherentParams(**bad)
    assert next(iter(bad)) in str(err.value)


def test_bad_frames_and_lengths():
    with pytest.raises(ParameterError, match="frames"):
        synthesize_coherent(np.zeros((10, 8, 8, 1), np.float32), 3)
    with pytest.raises(ParameterError, match="at least 4"):
        synthesize_coherent(np.zeros((3, 8, 8, 1), np.uint8), 3)
    with pytest.raises(ParameterError, match="n_new"):
        synthesize_coherent(np.zeros((10, 8, 8, 1), np.uint8), -1)
    with pytest.raises(ParameterError, match="start"):
        synthesize_coherent(np.zeros((10, 8, 8, 1), np.uint8), 2, start=10)


def test_short_and_still_clips_work():
    still = np.full((6, 20, 20, 1), 90, np.uint8)
    new, _ = synthesize_coherent(still, 8)
    assert (new == 90).all()


def test_min_cut_follows_the_cheap_path():
    err = np.ones((12, 7))
    path = [3, 3, 4, 5, 5, 4, 3, 2, 2, 3, 4, 4]
    err[np.arange(12), path] = 0.0
    assert min_cut(err).tolist() == path


def test_cut_mask_keeps_placed_side_and_fills_the_rest():
    new = np.zeros((10, 10, 1), np.float32)
    old = np.zeros((10, 10, 1), np.float32)
    placed = np.zeros((10, 10), bool)
    assert (cut_mask(new, old, placed) == 1).all()
    placed[:, :4] = True  # a left band of 4 columns
    old[:, :4] = 50.0
    new[:, 1] = 50.0  # the two agree on column 1 only, so the cut runs through it
    m = cut_mask(new, old, placed, soften=0)
    assert (m[:, :2] == 0).all() and (m[:, 2:] == 1).all()


def test_cut_mask_feathers_a_band_where_no_cut_fits():
    placed = np.zeros((12, 12), bool)
    placed[:, :6] = True  # a left band of 6 columns
    old = np.zeros((12, 12, 3), np.float32)
    bright = np.full((12, 12, 3), 200.0, np.float32)  # differs from what is placed everywhere
    step = cut_mask(bright, old, placed, soften=0, feather_err=200.0**2)  # error 200^2 per channel: at the threshold
    ramp = cut_mask(bright, old, placed, soften=0, feather_err=100.0**2)  # above twice it
    assert set(np.unique(step[:, :6])) <= {0.0, 1.0}
    row = ramp[5, :7]
    assert np.allclose(row[:6], (np.arange(6) + 0.5) / 6) and row[6] == 1.0  # a ramp across the whole band
    same = cut_mask(old + 1, old, placed, soften=0, feather_err=2.0)  # error under the threshold: unchanged
    assert np.array_equal(same, cut_mask(old + 1, old, placed, soften=0))
    sliver = np.ones((12, 12), bool)[:, :5]  # a band over the whole of a 5-column patch keeps what is placed
    m = cut_mask(bright[:, :5], old[:, :5], sliver, soften=0, feather_err=50.0**2)
    assert (m == 0).all()


def test_piece_gradients_of_a_plane_and_at_the_frame_edge():
    y, x = np.mgrid[0:7, 0:9].astype(np.float32)
    plane = (2 * x + 3 * y)[..., None]
    gx, gy = piece_gradients(plane, 6, 8)  # one more row and column than the patch: every pair is known
    assert gx.shape == gy.shape == (6, 8, 1)
    assert np.all(gx == 2) and np.all(gy == 3)
    gx, gy = piece_gradients(plane[:6, :8], 6, 8)  # at the frame's edge: no pair beyond it
    assert np.all(gx[:, :-1] == 2) and np.all(gx[:, -1] == 0)
    assert np.all(gy[:-1] == 3) and np.all(gy[-1] == 0)


def test_screened_poisson_keeps_a_consistent_frame_and_spreads_a_step():
    import cv2

    rng = np.random.default_rng(0)
    a = np.stack([cv2.GaussianBlur(rng.normal(size=(40, 60)).astype(np.float32), (0, 0), 2) for _ in range(2)], -1)
    a = 100 + 50 * a
    gx, gy = piece_gradients(a, 40, 60)
    # gradients and values that agree: the frame comes back
    assert np.abs(screened_poisson(a, gx, gy, length=8) - a).max() < 1e-3
    # a step of 20 levels the gradients do not have (a join of two moments): spread, not kept
    b = a.copy()
    b[:, 30:] += 20
    u = screened_poisson(b, gx, gy, length=8)
    added = u - a
    assert np.abs(np.diff(added, axis=1)).max() < 2.0  # 20 at the join before
    assert abs(float(u.mean() - b.mean())) < 1e-3  # the mean brightness is kept
    assert np.abs(u - b)[:, :3].max() < 1.0 and np.abs(u - b)[:, -3:].max() < 1.0  # far from the join: as it was
    assert np.abs(added - added[:1]).max() < 1e-3  # a step down the whole height is spread across only
    for bad in (0, float("inf")):
        with pytest.raises(ParameterError, match="length"):
            screened_poisson(a, gx, gy, length=bad)
    with pytest.raises(ParameterError, match="ext"):
        piece_gradients(a[:38], 40, 60)


def test_gradient_domain_join_in_colour_with_fades_and_without_overlap():
    """Colour strips with fades render, deterministically; with no overlap there is no join to spread."""
    streaks = np.repeat(_streaks(rise=2), 3, axis=-1)
    streaks[..., 0] = np.clip(streaks[..., 0].astype(int) + 30, 0, 255)  # a colour that is not grey
    params = CoherentParams(patch=16, overlap=6, strips=True, fade=2)
    one, stats = synthesize_coherent(streaks, 20, params=params)
    two, _ = synthesize_coherent(streaks, 20, params=params)
    assert stats["settings"]["poisson"] == 1.0 and stats["settings"]["lowpass"] == 0.0  # what runs is reported
    assert one.shape == (20, 48, 48, 3) and np.array_equal(one, two)
    _, stats = synthesize_coherent(streaks, 5, params=CoherentParams(patch=16, overlap=0, strips=True))
    assert stats["settings"]["poisson"] == 0.0


def test_feather_weights_ramp():
    w = feather_weights(6, 6, 3)[..., 0]
    assert w.shape == (6, 6) and w[2, 2] == 1.0 and np.isclose(w[0, 2], 1 / 3)


def test_distance_tables_are_symmetric_and_zero_on_the_diagonal():
    clip = travelling_wave(t=10, size=16)
    d = patch_distance_tables(clip, [(0, 16, 0, 16), (0, 8, 8, 16)], factor=2)
    assert d.shape == (2, 10, 10)
    assert np.allclose(d, d.transpose(0, 2, 1)) and (np.diagonal(d, axis1=1, axis2=2) == 0).all()
    # period 8 frames: moment 0 and moment 8 are the same image
    assert d[0, 0, 8] < 1e-3 < d[0, 0, 4]


def test_block_mean_and_correlation_length():
    v = np.arange(2 * 5 * 5, dtype=np.uint8).reshape(2, 5, 5, 1)
    b = block_mean(v, 2)
    assert b.shape == (2, 3, 3, 1) and b[0, 0, 0, 0] == np.mean([0, 1, 5, 6])
    rng = np.random.default_rng(1)
    import cv2

    fine = np.stack([cv2.GaussianBlur(rng.normal(size=(64, 64)), (0, 0), 1.0) for _ in range(20)])[..., None]
    coarse = np.stack([cv2.GaussianBlur(rng.normal(size=(64, 64)), (0, 0), 5.0) for _ in range(20)])[..., None]
    lf, lc = correlation_length(fine), correlation_length(coarse)
    assert max(lf) < min(lc)
    assert (
        auto_patch((127 + 300 * fine).clip(0, 255).astype(np.uint8))[0]
        <= auto_patch((127 + 3000 * coarse).clip(0, 255).astype(np.uint8))[0]
    )


def test_fine_noise_gets_a_fifth_of_a_small_frame_and_a_fourth_of_a_full_one():
    from chaosynth.texture.moments import frame_fraction

    assert frame_fraction(64) == frame_fraction(128) == 0.2 and frame_fraction(288) == frame_fraction(720) == 0.25
    assert 0.2 < frame_fraction(208) < 0.25
    rng = np.random.default_rng(2)
    for h, w, size in ((128, 128, 26), (288, 352, 72)):  # 1-px noise: the frame sets the size, not the content
        noise = rng.integers(0, 256, size=(6, h, w, 1)).astype(np.uint8)
        assert auto_patch(noise) == (size, round(0.375 * size))


def test_smooth_cut_finds_a_straight_cheap_column():
    err = np.ones((20, 9))
    err[:, 6] = 0.0
    assert (smooth_cut(err) == 6).all()
    m = cut_mask(
        np.zeros((20, 9, 1), np.float32),
        np.zeros((20, 9, 1), np.float32),
        np.ones((20, 9), bool) & (np.arange(9) < 8)[None, :],
        soften=0,
        exact=False,
    )
    assert m.shape == (20, 9)


def _drifting_field(t=40, size=32, seed=3, step=1):
    """Smooth noise sliding ``step`` px a frame: consecutive frames alike, distant moments unlike."""
    import cv2

    rng = np.random.default_rng(seed)
    field = cv2.GaussianBlur(rng.normal(size=(size, size + step * t)).astype(np.float32), (0, 0), 3)
    field = (field - field.min()) / (field.max() - field.min()) * 200 + 28
    return np.stack([field[:, step * k : step * k + size] for k in range(t)]).astype(np.uint8)[..., None]


def _in_source(frame, clip):
    return any(np.array_equal(frame, s) for s in clip)


@pytest.mark.parametrize("fade, share", [(1, 0.7), (2, 0.6)])
def test_a_change_of_moment_fades_where_a_cut_would_jump(fade, share):
    # one patch covering the frame: a change of moment replaces the whole frame by a distant one.
    # Cut, that is a jump of several source steps; a cross-fade of n frames spreads it over n + 1
    from chaosynth.metrics import frame_jumps

    clip = _drifting_field()
    # the fades alone, plain (fade_structure 0: distant moments of a sliding field differ everywhere, so
    # the default fades would leave most of the jump to the change limit)
    one = dict(patch=32, overlap=0, jitter=False, hold=0, handover=0, change_limit=None, fade_structure=0.0)
    cut, _ = synthesize_coherent(clip, 80, params=CoherentParams(fade=0, **one))
    faded, stats = synthesize_coherent(clip, 80, params=CoherentParams(fade=fade, **one))
    assert stats["switch_rate"] > 0.05  # the single track has to leave the clip's end again and again
    j_cut = frame_jumps(np.concatenate([clip[-1:], cut]))[1:]  # after the junction
    j_fade = frame_jumps(np.concatenate([clip[-1:], faded]))[1:]
    assert j_fade.max() < share * j_cut.max()  # measured 0.66 (one frame: half the jump) and 0.49
    assert sum(not _in_source(f, clip) for f in faded) > 0  # the blends are there


def test_a_fade_blends_only_where_the_two_moments_are_alike():
    # known by construction: the old moment's weight is a up to a difference of tau, none from 2 tau on
    from chaosynth.texture.coherent import _fade_mix

    new = np.zeros((1, 5, 3), np.float32)
    old = np.zeros((1, 5, 3), np.float32)
    old[0, :, 1] = [0.0, 10.0, 20.0, 30.0, 50.0]  # the largest channel difference counts
    mixed = _fade_mix(new, old, 0.5, 20.0)
    np.testing.assert_allclose(mixed[0, :, 1], [0.0, 5.0, 10.0, 7.5, 0.0])  # weights 0.5 0.5 0.5 0.25 0
    assert (mixed[..., [0, 2]] == 0).all()
    np.testing.assert_allclose(_fade_mix(new, old, 0.5, 0.0), 0.5 * old)  # tau 0: the plain fade


def test_a_fade_of_unlike_moments_shows_no_ghost():
    # a bright square sliding down the frame: the single patch leaves the clip's end for an earlier
    # moment, where the square is elsewhere. Every change is faded (fade_needed False); with the default
    # the fade blends only where the two moments are alike (the background), so no output pixel is a
    # half-bright ghost of the square (measured: 1092 such pixels with plain fades, 0)
    t, size = 40, 32
    clip = np.full((t, size, size, 1), 60, np.uint8)
    for k in range(t):
        y = 2 + (k * 3) // 5
        clip[k, y : y + 6, 8:14] = 220
    one = dict(patch=32, overlap=0, jitter=False, hold=0, handover=0, change_limit=None, fade_needed=False)
    plain, _ = synthesize_coherent(clip, 80, params=CoherentParams(fade_structure=0.0, **one))
    default, _ = synthesize_coherent(clip, 80, params=CoherentParams(**one))

    def ghosts(v):
        return int(((v > 100) & (v < 180)).sum())

    assert ghosts(plain) > 0  # the plain fade shows the square at two places at half brightness
    assert ghosts(default) == 0


def test_a_change_that_stays_under_the_cap_is_cut():
    # independent noise frames with a bright flash every 6th: the source's own large steps (its 99th
    # percentile) are the flashes, while a change of moment between two noise frames is as large as an
    # ordinary step, under the cap: such changes are cut (the frame stays a source frame), not faded
    rng = np.random.default_rng(3)
    clip = rng.integers(88, 168, size=(48, 32, 32, 1)).astype(np.int64)
    clip[::6] += 80
    clip = clip.astype(np.uint8)
    one = dict(patch=32, overlap=0, jitter=False, w_drift=0.0)  # (the drift term steers away from the flashes)
    needed, _ = synthesize_coherent(clip, 160, params=CoherentParams(**one))
    always, _ = synthesize_coherent(clip, 160, params=CoherentParams(fade_needed=False, **one))
    blends_needed = sum(not _in_source(f, clip) for f in needed)
    blends_always = sum(not _in_source(f, clip) for f in always)
    assert blends_always > 10 and blends_needed <= 0.5 * blends_always


def test_each_patch_uses_the_clip_evenly():
    """Even use of the clip, known by construction: half the output resembles the clip's first half."""
    clip = blurred_noise(48, 32, 3)
    clip[12:24] = clip[0:12]  # the first 12 frames twice: a stretch that loops back cheaply
    settings = dict(patch=16, overlap=6, hold=0, handover=0, w_drift=0.0)  # the coverage cost alone
    share, most = {}, {}
    for key, extra in (("off", dict(w_cover=0.0)), ("track", dict(cover_track=True)), ("default", {})):
        new, stats = synthesize_coherent(clip, 192, params=CoherentParams(**extra, **settings))
        d = ((new[:, None, ::2, ::2].astype(float) - clip[None, :, ::2, ::2]) ** 2).mean(axis=(2, 3, 4))
        share[key], most[key] = float(np.mean(d.argmin(axis=1) < 24)), stats["most_shown"]
    assert stats["settings"]["cover_track"] is False  # a clip with fades: the track going on is not counted
    assert abs(share["track"] - 0.5) < 0.1  # measured 0.47; without the coverage cost 0.24
    assert share["off"] < share["default"] <= share["track"]  # measured 0.24 < 0.38 <= 0.47
    assert most["track"] < most["off"] and most["default"] < most["off"]


def test_mend_lines_blends_a_straight_step_into_the_smooth_composite():
    yy, xx = np.mgrid[0:40, 0:40].astype(np.float32)
    smooth = (100 + 2 * xx + yy)[..., None]  # a ramp: steps of 2 across columns
    canvas = smooth.copy()
    canvas[5:16, 20:] += 60  # a moment placed beside a patch's end: a straight step along x = 20, rows 5..15
    out = mend_lines(canvas.copy(), smooth, [20, 30], [])
    step = np.abs(np.diff(out[..., 0], axis=1))
    assert step[5:16, 19].max() < 15  # was 62
    # beside the step (rows, and columns beyond +-3 pixels of the line) the canvas is kept
    assert np.allclose(out[:, :16], canvas[:, :16], atol=1e-3) and np.allclose(out[:, 24:], canvas[:, 24:], atol=1e-3)
    assert np.allclose(out[18:], canvas[18:], atol=1e-3)
    # no listed line, or a line with no step: nothing changes
    assert np.array_equal(mend_lines(canvas.copy(), smooth, [30], [10]), canvas)
    # rows likewise
    rows = smooth.copy()
    rows[25:, 8:30] -= 50
    out = mend_lines(rows.copy(), smooth, [], [25])
    assert np.abs(np.diff(out[..., 0], axis=0))[24, 8:30].max() < 15


def test_clips_whose_blends_leave_the_palette_get_cuts_not_blends():
    """Red and green moments: a blend of two is olive, a colour the clip never shows (like a flame's pink-grey)."""
    from chaosynth.texture.junction import junction

    wave = travelling_wave(t=24, size=32)[..., 0] > 127
    clip = np.zeros(wave.shape + (3,), np.uint8)
    clip[..., 0] = np.where(wave, 255, 0)
    clip[..., 1] = np.where(wave, 0, 255)
    _, stats = synthesize_coherent(clip, 6, params=CoherentParams(patch=16, overlap=6))
    assert (stats["settings"]["fade"], stats["settings"]["feather"], stats["settings"]["cover_track"]) == (
        0,
        0.01,
        True,
    )
    _, grey = synthesize_coherent(travelling_wave(t=24, size=32), 6, params=CoherentParams(patch=16, overlap=6))
    assert (grey["settings"]["fade"], grey["settings"]["feather"], grey["settings"]["cover_track"]) == (1, 0.0, False)
    # the junction's forecast is not shown there (weights 0), its gradient targets still apply
    jn = junction(clip, 23, 3, 3, min_keep=np.inf)
    assert np.all(jn.weights == 0) and len(jn.targets) == 6
    assert np.any(junction(clip, 23, 3, 3).weights > 0)


def test_limit_change_dissolves_a_frame_just_under_the_limit():
    rng = np.random.default_rng(5)
    prev = rng.integers(60, 120, size=(24, 24, 3)).astype(np.uint8)
    exact = prev.astype(np.float32) + 40.0  # a change of 40 levels everywhere
    frame = np.rint(exact).astype(np.uint8)
    w = limit_change(frame, exact, prev, 30.0)
    change = np.abs(frame.astype(float) - prev).mean()
    assert 29.5 <= change <= 30.0 and 0.74 <= w <= 0.75  # prev + w * 40, rounded
    # never below the least weight: a change of 40 against a limit of 10 becomes 20, not 10
    frame = np.rint(exact).astype(np.uint8)
    assert limit_change(frame, exact, prev, 10.0) == 0.5
    assert np.abs(frame.astype(float) - prev).mean() == 20.0
    # at or under the limit: untouched
    same = np.rint(exact).astype(np.uint8)
    assert limit_change(same, exact, prev, 40.0) == 1.0 and np.array_equal(same, np.rint(exact).astype(np.uint8))


def test_no_output_frame_changes_more_than_the_source_allows():
    """A whole-frame patch cut between moments jumps; chosen again or dissolved, no frame changes more than the source's 99th percentile."""
    from chaosynth.metrics import frame_jumps

    clip = _drifting_field(t=60, seed=4, step=3)  # every step alike, a change of moment up to 1.4 times one
    one = dict(patch=32, overlap=0, jitter=False, hold=0, handover=0, fade=0)
    limit = float(np.percentile(frame_jumps(clip), 99))
    free, _ = synthesize_coherent(clip, 120, params=CoherentParams(change_limit=None, **one))
    held, stats = synthesize_coherent(clip, 120, params=CoherentParams(**one))
    j_free = frame_jumps(np.concatenate([clip[-1:], free]))
    j_held = frame_jumps(np.concatenate([clip[-1:], held]))
    assert (j_free > limit).sum() >= 3  # the cuts jump: measured 6, up to 1.40 times the limit
    assert j_held.max() <= limit
    assert stats["retried_frames"] >= 1 and stats["limited_frames"] >= 1 and stats["limited_weight_min"] >= 0.5


def test_holding_the_tracks_replaces_most_dissolves():
    """A frame above the change limit is tried again with every track going on, before any dissolve."""
    from chaosynth.metrics import frame_jumps

    clip = _drifting_field(t=80, seed=1, step=3)  # 4 patches; going on along a track moves by one step
    # the tries alone; with 8 moments to choose from, the stiffer budget cannot avoid the dissolves
    one = dict(patch=16, overlap=4, hold=0, handover=0, w_drift=0.0, widen=1)
    limit = float(np.percentile(frame_jumps(clip), 99))
    held, st_held = synthesize_coherent(clip, 120, params=CoherentParams(**one))
    stiff, st_stiff = synthesize_coherent(clip, 120, params=CoherentParams(hold_tracks=False, **one))
    assert frame_jumps(np.concatenate([clip[-1:], held])).max() <= limit  # the limit still holds
    assert st_stiff["limited_frames"] >= 3  # the stiffer budget alone leaves dissolves (measured 4)
    assert st_held["limited_frames"] < st_stiff["limited_frames"]  # measured 1: a patch at the clip's end
    assert st_held["retried_frames"] >= 1


def test_a_clip_that_barely_changes_is_not_dissolved_into_stillness():
    clip = _drifting_field()  # one pixel a frame: any change of moment is several of its steps
    _, stats = synthesize_coherent(clip, 80, params=CoherentParams(patch=32, overlap=0, jitter=False, fade=0))
    # the dissolves were needed (down to 0.22 without a least weight) and stop at an even one
    assert stats["limited_frames"] >= 5 and stats["limited_weight_min"] == 0.5


def _streaks(t=40, size=48, seed=0, rise=0):
    """Vertical streaks whose pattern across changes from frame to frame (AR(1)); ``rise`` px a frame upwards."""
    import cv2

    rng = np.random.default_rng(seed)
    s = np.empty((t, size))
    s[0] = rng.standard_normal(size)
    for i in range(1, t):
        s[i] = 0.8 * s[i - 1] + 0.6 * rng.standard_normal(size)
    s = np.stack([cv2.GaussianBlur(r[None, :], (0, 0), 1.5)[0] for r in s])
    y = np.arange(size)[None, :, None]
    v = 127 + 300 * s[:, None, :] * (1 + 0.1 * np.sin(2 * np.pi * (y + rise * np.arange(t)[:, None, None]) / 24))
    return np.clip(np.rint(v), 0, 255).astype(np.uint8)[..., None]


def test_strips_only_for_up_and_down_structures_that_do_not_move_sideways():
    from chaosynth.texture.moments import sideways_motion, use_strips, vertical_grain

    streaks = _streaks(rise=2)
    assert vertical_grain(streaks) > 5 and 0.9 < sideways_motion(streaks)
    assert use_strips(streaks)
    assert not use_strips(np.swapaxes(streaks, 1, 2))  # the same texture lying down: horizontal structures
    wave = travelling_wave()  # vertical lines moving across: a sideways shift explains every change
    assert vertical_grain(wave) > 5 and sideways_motion(wave) < 0.1
    assert not use_strips(wave)


def test_strips_span_the_height_and_leave_no_horizontal_join():
    """Frames constant down every column stay so with strips (only vertical cuts); square patches cut across."""
    clip = _streaks(t=40, size=48, seed=1)
    clip[:] = clip[:, :1]  # every row the same
    strips, stats = synthesize_coherent(clip, 30, params=CoherentParams(patch=16, overlap=6, strips=True))
    assert stats["strips"] and stats["patch_height"] == 48 and stats["patch"] == 16
    # every frame, the junction's and the slivers at the frame's edge included (no top band is cut in them)
    assert np.array_equal(strips, np.broadcast_to(strips[:, :1], strips.shape))
    squares, stats = synthesize_coherent(clip, 30, params=CoherentParams(patch=16, overlap=6, strips=False))
    assert not stats["strips"] and stats["patch_height"] == 16
    assert np.abs(squares.astype(int) - squares[:, :1]).max() > 10


def test_grey_strips_are_rendered_as_flames():
    # grey blends never leave the palette, so grey flames are known by their strips: no fades, no dissolves,
    # no forecast junction (which showed the last frame as a ghost on the full HD flame in grey)
    streaks = _streaks(rise=2)
    _, stats = synthesize_coherent(streaks, 10, params=CoherentParams(patch=16, overlap=6))
    assert stats["strips"] and stats["settings"]["fade"] == 0 and stats["settings"]["feather"] > 0
    assert stats["settings"]["poisson"] == 1.0  # and their joins are spread in the gradient domain
    lying = np.ascontiguousarray(np.swapaxes(streaks, 1, 2))
    _, stats = synthesize_coherent(lying, 10, params=CoherentParams(patch=16, overlap=6))
    assert not stats["strips"] and stats["settings"]["fade"] == 1 and stats["settings"]["feather"] == 0
    assert stats["settings"]["poisson"] == 0.0


def test_strip_spans_merge_slivers_at_the_edges():
    from chaosynth.texture.coherent import _strip_spans

    starts = [0, 37, 74, 111, 148, 170]  # patch 59, overlap 22 on a 229-px padded width (192 + a stride)
    # offset 0: the last strip adds nothing beyond the one before (207 > 192): dropped, that one reaches the edge
    assert _strip_spans(starts, 59, 0, 192) == [(0, 59), (37, 96), (74, 133), (111, 170), (148, 192), (192, 192)]
    # offset 26: the last adds 11 px (< 18, half a stride): merged; the first adds 11 px beyond the second: merged
    assert _strip_spans(starts, 59, 26, 192) == [(0, 0), (0, 70), (48, 107), (85, 144), (122, 192), (192, 192)]
    # offset 36: the first adds 1 px (merged), the last 21 px (kept)
    assert _strip_spans(starts, 59, 36, 192) == [(0, 0), (0, 60), (38, 97), (75, 134), (112, 171), (134, 192)]


def _flickering_noise(t=80, size=48, seed=0, amp=40):
    """Blurred AR(1) noise whose whole frame brightens and darkens once over the clip (amplitude ``amp``)."""
    import cv2

    rng = np.random.default_rng(seed)
    z = rng.standard_normal((size, size))
    f = np.empty((t, size, size))
    for i in range(t):
        z = 0.7 * z + 0.7 * rng.standard_normal((size, size))
        f[i] = cv2.GaussianBlur(z, (0, 0), 2)
    f = 127 + 60 * f / f.std() + amp * np.sin(2 * np.pi * np.arange(t) / t)[:, None, None]
    return np.clip(np.rint(f), 0, 255).astype(np.uint8)[..., None]


@pytest.mark.parametrize("seed", [0, 2])
def test_the_drift_term_holds_the_slow_brightness_near_the_clips(seed):
    """Tracks wandering through the clip's bright and dark halves together drift; the term pulls them back."""
    from chaosynth.metrics import windowed_mean_drift

    clip = _flickering_noise(seed=seed)
    one = dict(patch=16, overlap=4)
    free, _ = synthesize_coherent(clip, 160, params=CoherentParams(w_drift=0.0, **one))
    held, _ = synthesize_coherent(clip, 160, params=CoherentParams(**one))
    firm, _ = synthesize_coherent(clip, 160, params=CoherentParams(w_drift=40.0, **one))
    d_free, d_held, d_firm = (windowed_mean_drift(clip, v, 20) for v in (free, held, firm))  # window T // 4
    assert d_free.max() > 0.4  # measured 0.50 and 0.49
    # the mean window's drift, measured: 0.354 -> 0.282 (default) -> 0.253 (40); 0.386 -> 0.294 -> 0.242
    assert d_held.mean() < 0.85 * d_free.mean()
    assert d_firm.mean() < 0.75 * d_free.mean()
    assert d_held.max() < d_free.max() and d_firm.max() < d_free.max()


def test_the_drift_term_leaves_a_clip_without_slow_drift_alone():
    """Within ``drift_tol`` the term does nothing: the same bytes as without it (it would bias every choice)."""
    clip = _flickering_noise(seed=0, amp=0)  # windowed drift 0.07 without the term
    one = dict(patch=16, overlap=4)
    free, _ = synthesize_coherent(clip, 160, params=CoherentParams(w_drift=0.0, **one))
    held, _ = synthesize_coherent(clip, 160, params=CoherentParams(**one))
    assert np.array_equal(free, held)
    always, _ = synthesize_coherent(clip, 160, params=CoherentParams(drift_tol=0.0, **one))
    assert not np.array_equal(free, always)  # with no band the term acts on every frame


def test_widen_multiplies_the_moments_proposed():
    """``widen`` proposals per neighbour: 8 neighbours widened twice propose what 16 neighbours do."""
    clip = travelling_wave(t=48, size=32)
    one = dict(patch=16, overlap=4)
    a, sa = synthesize_coherent(clip, 30, params=CoherentParams(neighbours=8, widen=2, **one))
    b, _ = synthesize_coherent(clip, 30, params=CoherentParams(neighbours=16, widen=1, **one))
    c, _ = synthesize_coherent(clip, 30, params=CoherentParams(neighbours=8, widen=1, **one))
    assert np.array_equal(a, b)
    assert sa["settings"]["widen"] == 2 and sa["settings"]["neighbours"] == 8
    assert not np.array_equal(a, c)
