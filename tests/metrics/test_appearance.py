"""chaosynth.metrics.appearance on constructed inputs whose answer is known."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter

from chaosynth import metrics as M
from chaosynth.errors import ParameterError
from chaosynth.metrics import appearance as A


def smooth_texture(rng, t=90, h=40, w=48, phi=0.95, sigma=2.0, colour=False):
    """Stationary texture: spatially smooth noise evolving as AR(1) in time, uint8."""
    x = np.empty((t, h, w))
    x[0] = rng.standard_normal((h, w))
    for i in range(1, t):
        x[i] = phi * x[i - 1] + math.sqrt(1 - phi**2) * rng.standard_normal((h, w))
    x = gaussian_filter(x, sigma=(0, sigma, sigma), mode="wrap")
    x = 128 + 40 * x / x.std()
    if colour:  # a warm palette: red, orange, dark brown
        x = np.stack([x, 0.6 * x, 0.25 * x], axis=-1)
    return np.clip(np.rint(x), 0, 255).astype(np.uint8)


def looped_texture(rng, t=150, period=16, noise=4.0, colour=False):
    """A smooth texture cycling through ``period`` states, fresh pixel noise every frame.

    Every state recurs, so a later stretch is a new realisation whose frames the
    source has already shown (up to the noise): the right answer for every figure is ~1.
    """
    base = smooth_texture(rng, t=period, phi=0.7).astype(float)
    v = base[np.arange(t) % period] + rng.normal(0, noise, (t,) + base.shape[1:])
    if colour:
        v = np.stack([v, 0.6 * v, 0.25 * v], axis=-1)
    return np.clip(np.rint(v), 0, 255).astype(np.uint8)


def gradient(frame):
    f = frame.astype(float)
    return np.abs(np.diff(f, axis=1)).mean() + np.abs(np.diff(f, axis=0)).mean()


@pytest.fixture
def clip(rng):
    """(source, synth): two stretches of one stationary process."""
    v = looped_texture(rng)
    return v[:50], v[50:]


# --------------------------------------------------------------------------- grain


def test_grain_is_one_for_the_source_and_rises_with_noise(rng, clip):
    src, syn = clip
    same = M.grain(src, src)
    assert same["grain"] == 1.0
    per_frame = np.array([gradient(f) for f in src])
    assert same["grain_first"] == pytest.approx(list(per_frame[:5] / per_frame.mean()), rel=1e-12)
    assert 0.9 < M.grain(src, syn)["grain"] < 1.1
    noisy = np.clip(syn + rng.normal(0, 8, syn.shape), 0, 255)
    assert M.grain(src, noisy)["grain"] > 1.2
    blurred = gaussian_filter(syn.astype(float), sigma=(0, 2, 2))
    assert M.grain(src, blurred)["grain"] < 0.8


def test_grain_first_sees_a_burst_at_the_junction(rng, clip):
    src, syn = clip
    burst = syn.astype(float)
    burst[1] += rng.normal(0, 15, burst[1].shape)
    g = M.grain(src, burst)
    assert len(g["grain_first"]) == 5
    assert g["grain_first"][1] > 1.5
    assert all(0.85 < g["grain_first"][k] < 1.15 for k in (0, 2, 3, 4))
    assert len(M.grain(src, syn[:3])["grain_first"]) == 3


def test_grain_of_a_known_ramp():
    # each frame: value = 2 * column; |dx| = 2 everywhere, |dy| = 0
    src = np.tile((2 * np.arange(10))[None, None, :], (4, 6, 1)).astype(np.uint8)
    g = M.grain(src, src[:, :, ::-1])  # reversed ramp: same |dx|
    assert g["gradient_source"] == pytest.approx(2.0)
    assert g["grain"] == pytest.approx(1.0)
    flat = np.zeros_like(src)
    assert M.grain(src, flat)["grain"] == 0.0
    assert M.grain(flat, flat)["grain"] == 1.0
    assert M.grain(flat, src)["grain"] == math.inf


# --------------------------------------------------------------------------- seam score


def test_seam_score_of_a_clean_texture_is_about_one(clip):
    src, syn = clip
    res = M.seam_score(src, syn)
    assert res["seam_score"] < 1.15
    assert res["seam_score"] == max(res["seam_score_columns"], res["seam_score_rows"])
    assert M.seam_score(src, src)["seam_score"] == 1.0


def test_a_drawn_grid_line_raises_the_seam_score(clip):
    src, syn = clip
    col = syn.copy()
    col[:, :, 20] = np.clip(col[:, :, 20].astype(int) + 40, 0, 255)  # a brighter column
    res = M.seam_score(src, col)
    assert res["seam_score_columns"] > 1.2
    assert res["seam_worst_column"] in (20, 21)  # the lines on either side of column 20
    assert res["seam_score_rows"] < 1.15
    row = syn.copy()
    row[:, 25:] = np.clip(row[:, 25:].astype(int) - 30, 0, 255)  # a step between rows 24 and 25
    res = M.seam_score(src, row)
    assert res["seam_score"] > 1.2 and res["seam_worst_row"] == 25


def test_seam_score_ignores_edges_the_source_has(clip):
    src, syn = clip
    src2, syn2 = src.copy(), syn.copy()
    src2[:, :, 30:] //= 2  # a fixed edge in both: not a seam
    syn2[:, :, 30:] //= 2
    assert M.seam_score(src2, syn2)["seam_score"] < 1.15
    assert M.seam_ratio(syn2, xs=[30], ys=[]) > 1.5  # the grid-line figure would see it


def test_seam_floor_tames_nearly_flat_source_lines(rng, clip):
    src, syn = clip
    src2, syn2 = src.astype(float), syn.astype(float)
    src2[:, :, :6] = 128.0  # a flat band: source gradient 0 there
    syn2[:, :, :6] = 128.0 + rng.normal(0, 0.5, syn2[:, :, :6].shape)  # a little noise in the synthesis
    assert M.seam_score(src2, syn2)["seam_score"] == math.inf  # x / 0
    tamed = M.seam_score(src2, syn2, floor=0.1)
    assert math.isfinite(tamed["seam_score"]) and tamed["seam_score"] < 2.0
    assert M.seam_score(src, syn, floor=0.1)["seam_score"] <= M.seam_score(src, syn)["seam_score"] + 1e-12
    with pytest.raises(ParameterError):
        M.seam_score(src, syn, floor=-1)


# --------------------------------------------------------------------------- structure


def test_shuffled_source_frames_have_structure_at_least_one(rng, clip):
    src, _ = clip
    shuffled = src[rng.permutation(src.shape[0])]
    res = M.structure_ratio(src, shuffled)
    assert res["structure_synth"] == pytest.approx(1.0)
    assert res["structure_source"] < 1.0
    assert res["structure_ratio"] >= 1.0


def test_structure_ratio_falls_for_noise_and_for_mixed_blocks(rng, clip):
    src, syn = clip
    assert 0.8 < M.structure_ratio(src, syn)["structure_ratio"] < 1.2  # same process
    noisy = np.clip(syn + rng.normal(0, 25, syn.shape), 0, 255)
    assert M.structure_ratio(src, noisy)["structure_ratio"] < 0.7
    # blocks of 12x12 taken from unrelated moments: every frame a patchwork
    patchwork = syn.copy()
    for by in range(0, 40, 12):
        for bx in range(0, 48, 12):
            patchwork[:, by : by + 12, bx : bx + 12] = np.roll(syn, int(rng.integers(5, 90)), axis=0)[
                :, by : by + 12, bx : bx + 12
            ]
    assert M.structure_ratio(src, patchwork)["structure_ratio"] < 0.8


def test_structure_candidates_agree_with_exhaustive_search(rng, clip):
    src, syn = clip
    mixed = np.concatenate([syn[:30], np.clip(syn[30:] + rng.normal(0, 10, syn[30:].shape), 0, 255)])
    exact = M.structure_ratio(src, mixed, candidates=None, max_queries=None)
    fast = M.structure_ratio(src, mixed, candidates=4, max_queries=40)
    assert fast["structure_ratio"] == pytest.approx(exact["structure_ratio"], abs=0.02)
    # each candidate-search best SSIM is a lower bound of the exhaustive one
    full_q = M.structure_ratio(src, mixed, candidates=4, max_queries=None)
    assert full_q["structure_synth"] <= exact["structure_synth"] + 1e-12
    assert full_q["structure_synth"] == pytest.approx(exact["structure_synth"], abs=0.01)


def test_structure_source_reference_skips_the_nearest_frames():
    # a clip where frame t equals frame t+1 (pairs): with |dt| > 2 a frame cannot use its twin
    rng = np.random.default_rng(3)
    base = smooth_texture(rng, t=20, phi=0.0)
    pairs = np.repeat(base, 2, axis=0)
    res = M.structure_ratio(pairs, pairs, candidates=None, max_queries=None)
    assert res["structure_source"] < 0.5  # independent frames; twins excluded
    assert res["structure_synth"] == pytest.approx(1.0)


# --------------------------------------------------------------------------- colour


def test_off_palette_counts_an_out_of_palette_blob(rng):
    v = smooth_texture(rng, t=60, colour=True)
    src, syn = v[:30], v[30:].copy()
    assert M.off_palette(src, src[::-1]) == 0.0
    assert M.off_palette(src, syn) < 0.005
    syn[:, 10:20, 10:18] = (30, 200, 60)  # green: far from the warm palette
    share = 10 * 8 / (40 * 48)
    assert M.off_palette(src, syn) == pytest.approx(share, abs=0.005)
    assert M.off_palette(src, src.astype(float) + 0.2) == 0.0  # rounded to the same colours


def test_off_palette_is_zero_for_grey_clips(clip):
    src, syn = clip
    assert M.off_palette(src, syn) == 0.0
    assert M.off_palette(src[..., None], syn[..., None] // 2) == 0.0


def test_off_palette_bins_are_four_lab_units():
    from skimage.color import rgb2lab

    src = np.full((2, 4, 4, 3), 128, dtype=np.uint8)  # neutral grey: a* = b* = 0
    syn = src.copy()
    syn[:, 0, 0] = (150, 120, 128)  # a* of a few units
    a_star = rgb2lab(np.array([[[150, 120, 128]]]) / 255.0)[0, 0, 1]
    expect = 1 / 16 if a_star >= 4.0 else 0.0
    assert M.off_palette(src, syn) == pytest.approx(expect)


def test_rgb_to_lab_is_skimage_bit_for_bit():
    from skimage.color import rgb2lab

    from chaosynth.metrics.appearance import rgb_to_lab

    rng = np.random.default_rng(3)
    rgb = np.concatenate([rng.integers(0, 256, (200_000, 3)), [[0, 0, 0], [255, 255, 255], [10, 10, 11]]])
    x = (rgb.astype(np.float64) / 255.0).reshape(-1, 1, 3)
    assert np.array_equal(rgb_to_lab(x), rgb2lab(x))  # the shape the metric uses
    flat = x.reshape(-1, 3)
    assert np.allclose(rgb_to_lab(flat), rgb2lab(flat), rtol=0, atol=1e-9)


def test_off_palette_does_not_import_scipy():
    import subprocess
    import sys

    code = (
        "import sys, numpy as np; from chaosynth.metrics import off_palette; "
        "c = np.zeros((2, 4, 4, 3), np.uint8); off_palette(c, c + 9); "
        "print('scipy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------- report and errors


def test_appearance_report_gathers_every_figure_json_safe(rng):
    v = smooth_texture(rng, t=60, colour=True)
    src, syn = v[:30], v[30:]
    rep = M.appearance_report(src, syn)
    json.dumps(rep, allow_nan=False)
    for key in (
        "grain",
        "grain_first",
        "seam_score",
        "seam_score_columns",
        "seam_score_rows",
        "structure_ratio",
        "structure_synth",
        "structure_source",
        "off_palette",
        "straight_edges",
        "straight_edges_rows",
        "straight_edges_columns",
    ):
        assert key in rep
    assert rep["straight_edges"] == M.straight_edges(src, syn)["straight_edges"]
    assert rep["grain"] == pytest.approx(M.grain(src, syn)["grain"])
    assert rep["seam_score"] == pytest.approx(M.seam_score(src, syn)["seam_score"])
    assert rep["structure_ratio"] == pytest.approx(M.structure_ratio(src, syn)["structure_ratio"])
    assert rep["off_palette"] == M.off_palette(src, syn)
    flat = np.zeros_like(src)
    assert M.appearance_report(flat, src)["grain"] is None  # inf becomes None in JSON


def test_appearance_inputs_are_checked(clip):
    src, syn = clip
    with pytest.raises(ParameterError):
        M.grain(src, syn[:, :20])
    with pytest.raises(ParameterError):
        M.structure_ratio(src[:3], syn)
    with pytest.raises(ParameterError):
        M.structure_ratio(src[:, :5, :5], syn[:, :5, :5])
    with pytest.raises(ParameterError):
        M.off_palette(np.stack([src, src], -1), np.stack([syn, syn], -1))
    with pytest.raises(ParameterError):
        M.structure_ratio(src, syn, candidates=0)
    assert A.N_FIRST == 5


def test_figures_on_a_looped_colour_texture_are_about_one(rng):
    v = looped_texture(rng, t=120, colour=True)
    rep = M.appearance_report(v[:40], v[40:])
    assert 0.9 < rep["grain"] < 1.1
    assert all(0.8 < g < 1.2 for g in rep["grain_first"])
    assert rep["seam_score"] < 1.2
    assert 0.9 < rep["structure_ratio"] < 1.1
    assert rep["off_palette"] < 0.005
