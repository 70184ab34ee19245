"""chaosynth.contact_sheet: which frames it shows, its layout, and the PNG it writes."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest

from chaosynth.contact_sheet import MIN_SIDE, contact_frames, contact_sheet, write_contact_sheet
from chaosynth.errors import ParameterError
from chaosynth.report import LABEL_H


def numbered(t, h=16, w=20, start=0):
    """Frames whose grey level is their index in the output (0-based), so tiles can be identified."""
    return np.stack([np.full((h, w), start + i, np.uint8) for i in range(t)])


def test_contact_frames_are_the_junction_and_the_multiples():
    picks = contact_frames(100, 200)
    assert [i for i, _ in picks] == [99, 100, 101, 102, 149, 299]
    assert [lb for _, lb in picks] == [
        "frame 100 (src)",
        "frame 101",
        "frame 102",
        "frame 103",
        "frame 150 (1.5x)",
        "frame 300 (3x)",
    ]
    short = contact_frames(40, 20)  # a 1.5x output: the 3x frame is its last one
    assert short[-2:] == [(59, "frame 60 (1.5x)"), (59, "frame 60 (end)")]
    assert [i for i, _ in contact_frames(10, 2)] == [9, 10, 11, 11, 11]


def test_sheet_tiles_show_the_chosen_frames():
    src, syn = numbered(40), numbered(80, start=40)
    img = contact_sheet(src, syn)
    side = MIN_SIDE // 20 * 20  # 20-pixel-wide frames enlarged by whole repeats
    tile_h = 16 * (MIN_SIDE // 20)
    assert img.shape[0] == LABEL_H + tile_h and img.dtype == np.uint8 and img.shape[2] == 3
    centres = [img[LABEL_H + tile_h // 2, k * (side + 2) + side // 2, 0] for k in range(6)]
    assert centres == [39, 40, 41, 42, 59, 119]
    # label strips: light grey over the source tile, orange over synthesized ones
    assert tuple(img[2, 2]) == (235, 235, 235) and tuple(img[2, side + 4]) == (255, 200, 120)


def test_sheet_has_one_row_per_method():
    src = numbered(30, h=8, w=8)
    one = contact_sheet(src, numbered(60, h=8, w=8, start=30))
    two = contact_sheet(src, {"kernel": numbered(60, h=8, w=8, start=30), "video-texture": numbered(60, h=8, w=8)})
    assert two.shape[1] == one.shape[1]
    assert two.shape[0] == 2 * (one.shape[0] + LABEL_H) + 4  # each row headed by its method's name
    colour = contact_sheet(np.repeat(src[..., None], 3, axis=-1), np.zeros((60, 8, 8, 3)))
    assert colour.shape == one.shape


def test_large_frames_are_shrunk():
    img = contact_sheet(np.zeros((4, 300, 900), np.uint8), np.zeros((8, 300, 900), np.uint8), max_side=300)
    assert img.shape[0] == LABEL_H + 100


def test_write_contact_sheet_png(tmp_path):
    out = write_contact_sheet(tmp_path / "sheet.png", numbered(10), numbered(20, start=10))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert np.array_equal(iio.imread(out), contact_sheet(numbered(10), numbered(20, start=10)))
    assert [p.name for p in tmp_path.iterdir()] == ["sheet.png"]  # no temporary left
    with pytest.raises(ParameterError):
        write_contact_sheet(tmp_path / "sheet.jpg", numbered(10), numbered(20))
    with pytest.raises(ParameterError):
        contact_sheet(numbered(10), numbered(20, w=12))
    with pytest.raises(ParameterError):
        contact_sheet(numbered(10), {})
