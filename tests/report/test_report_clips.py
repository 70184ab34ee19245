"""chaosynth.report.clips: tiles side by side with label strips, and the mp4 + subsampled GIF of a clip."""

from __future__ import annotations

import numpy as np

from chaosynth.report import LABEL_H, MAX_GIF_FRAMES, SOURCE_COLOUR, SYNTH_COLOUR, tile_clips
from chaosynth.report.clips import _resize, _write_clip


def _clip(t, h, w, c, value):
    return np.full((t, h, w, c), value, np.uint8)


def test_tiles_sit_side_by_side_with_label_strips():
    t = 4
    grey = _clip(t, 12, 16, 1, 40)
    colour = _clip(t, 12, 16, 3, 200)
    synth = np.array([False, True, False, True])
    out = tile_clips([("source", grey, None), ("method", colour, synth)], target=16)
    # longer side 16 = target: no scaling; two columns 2 px apart, one label strip on top
    assert out.shape == (t, 12 + LABEL_H, 2 * 16 + 2, 3) and out.dtype == np.uint8
    assert (out[:, LABEL_H:, :16] == 40).all()  # grey tile repeated to RGB
    assert (out[:, LABEL_H:, 18:] == 200).all()
    assert (out[:, LABEL_H:, 16:18] == 255).all()  # white gutter
    # the strip's background (a corner away from the text) follows the synthesized flags
    for i in range(t):
        assert tuple(out[i, 0, 0]) == SOURCE_COLOUR
        assert tuple(out[i, 0, 18 + 15]) == (SYNTH_COLOUR if synth[i] else SOURCE_COLOUR)
    # the label text is drawn (dark, anti-aliased) inside the strip, not over the picture
    assert out[0, :LABEL_H, :16].min() < 120


def test_tiles_wrap_into_rows():
    clips = [(f"m{k}", _clip(2, 8, 8, 3, 10 * k), None) for k in range(7)]
    out = tile_clips(clips, target=8, max_columns=3)
    assert out.shape == (2, 3 * (8 + LABEL_H), 3 * 8 + 2 * 2, 3)
    # the 7th tile starts the third row, first column
    assert (out[:, 2 * (8 + LABEL_H) + LABEL_H :, :8] == 60).all()
    # the empty cells of the last row stay white (below the label line, which a long label may overrun)
    assert (out[:, 2 * (8 + LABEL_H) + LABEL_H :, 10:] == 255).all()


def test_resize_upscales_by_whole_factors_and_shrinks_by_area():
    small = np.arange(2 * 5 * 4 * 3, dtype=np.uint8).reshape(2, 5, 4, 3)
    up = _resize(small, 16)  # longer side 5 -> factor 3
    assert up.shape == (2, 15, 12, 3)
    assert np.array_equal(up[:, ::3, ::3], small)
    big = np.full((1, 100, 50, 3), 7, np.uint8)
    down = _resize(big, 20)
    assert down.shape == (1, 20, 10, 3) and (down == 7).all()


def test_write_clip_keeps_every_frame_in_mp4_and_subsamples_the_gif(tmp_path):
    from chaosynth.io.video import probe_video, read_video

    n = MAX_GIF_FRAMES + 10
    frames = np.zeros((n, 16, 16, 3), np.uint8)
    frames[:, :, :, 0] = (np.arange(n) % 256)[:, None, None]
    info = _write_clip(tmp_path, "c", frames, 20.0)
    assert info == {"mp4": "c.mp4", "gif": "c.gif", "gif_step": 2}
    assert probe_video(tmp_path / "c.mp4").n_frames == n
    gif = read_video(tmp_path / "c.gif")
    assert gif.n_frames == len(range(0, n, 2))
    assert abs(gif.fps - 10.0) < 0.5
