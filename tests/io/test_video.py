"""Tests of chaosynth.io.video: real clips, round trips, atomic output, bad inputs."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

from chaosynth.errors import InputError, ParameterError
from chaosynth.io.atomic import MARKER
from chaosynth.io.video import (
    Clip,
    VideoWriter,
    iter_video_frames,
    probe_video,
    read_video,
    write_video,
)
from signals import packet_offsets

SHARED_CLIPS = {
    # relative path: (frames, height, width)
    "dynamic-textures/gpeyre-siims2014/fire5_exemplar.avi": (100, 64, 64),
    "dynamic-textures/gpeyre-siims2014/goldenlines_exemplar.avi": (100, 64, 64),
    "dynamic-textures/gpeyre-siims2014/ocean_De_exemplar.avi": (100, 64, 64),
    "dynamic-textures/gpeyre-siims2014/waterfall1_exemplar.avi": (89, 64, 64),
    "dynamic-textures/gpeyre-siims2014/waterfall3_exemplar.avi": (100, 64, 64),
    "dynamic-textures/dyntex-clips/55fa210_boiling_water.avi": (250, 288, 352),
    "dynamic-textures/dyntex-clips/571c110_flag.avi": (250, 288, 352),
    "dynamic-textures/opencv-samples/tree.avi": (68, 240, 320),
}


def _colour(rng, t=6, h=17, w=23):
    return rng.integers(0, 256, size=(t, h, w, 3), dtype=np.uint8)


def _grey(rng, t=6, h=17, w=23):
    return rng.integers(0, 256, size=(t, h, w, 1), dtype=np.uint8)


def _smooth(t=10, h=32, w=48, colour=True):
    """A moving smooth pattern that lossy codecs keep well."""
    tt, yy, xx = np.meshgrid(np.arange(t), np.arange(h), np.arange(w), indexing="ij")
    base = 128 + 60 * np.sin(2 * np.pi * (xx - 2 * tt) / 24) * np.cos(2 * np.pi * yy / 32)
    if not colour:
        return np.clip(base, 0, 255).astype(np.uint8)[..., None]
    rgb = np.stack([base, 255 - base, 0.5 * base + 60], axis=-1)
    return np.clip(rgb, 0, 255).astype(np.uint8)


def _no_temporaries(folder, keep):
    left = sorted(p.name for p in folder.iterdir() if p.name not in keep)
    assert left == [], f"temporary files left behind: {left}"


# --------------------------------------------------------------------------- real clips


@pytest.mark.parametrize("rel", sorted(SHARED_CLIPS))
def test_read_shared_clip(shared_data, rel):
    path = shared_data / rel
    if not path.exists():
        pytest.skip(f"{path} absent")
    n, h, w = SHARED_CLIPS[rel]
    clip = read_video(path)
    assert isinstance(clip, Clip)
    assert clip.frames.shape == (n, h, w, 3)
    assert clip.frames.dtype == np.uint8
    assert clip.fps > 0
    assert clip.source == path
    assert clip.timestamps is not None and clip.timestamps.shape == (n,)
    assert np.all(np.diff(clip.timestamps) > 0)
    info = probe_video(path)
    assert info == (n, h, w, 3, pytest.approx(clip.fps))


def test_bundled_tree_is_variable_rate_but_68_frames(samples):
    clip = read_video(samples / "tree.avi")
    assert clip.frames.shape == (68, 240, 320, 3)
    assert clip.fps == pytest.approx(15.0, rel=1e-4)
    gaps = np.diff(clip.timestamps) * clip.fps
    assert gaps.max() > 2  # frames were dropped: irregular timestamps
    assert probe_video(samples / "tree.avi").n_frames == 68


def test_gray_and_max_frames(samples):
    clip = read_video(samples / "tree.avi", gray=True, max_frames=5)
    assert clip.frames.shape == (5, 240, 320, 1)
    colour = read_video(samples / "tree.avi", max_frames=5)
    import cv2

    expected = cv2.cvtColor(colour.frames[2], cv2.COLOR_RGB2GRAY)
    assert np.array_equal(clip.frames[2, :, :, 0], expected)


def test_iter_video_frames_matches_read(samples):
    clip = read_video(samples / "tree.avi")
    frames = list(iter_video_frames(samples / "tree.avi"))
    assert len(frames) == 68
    assert np.array_equal(np.stack(frames), clip.frames)
    grey = next(iter(iter_video_frames(samples / "tree.avi", gray=True)))
    assert grey.shape == (240, 320, 1)


# --------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("ext", [".avi", ".mkv"])
@pytest.mark.parametrize("kind", ["colour", "grey"])
def test_ffv1_round_trip_bit_exact(tmp_path, rng, ext, kind):
    frames = _colour(rng) if kind == "colour" else _grey(rng)
    out = tmp_path / f"clip{ext}"
    write_video(out, frames, 12.5)
    clip = read_video(out)
    assert clip.frames.shape == frames.shape
    assert np.array_equal(clip.frames, frames)
    assert clip.fps == pytest.approx(12.5)
    assert probe_video(out) == (frames.shape[0], 17, 23, frames.shape[3], pytest.approx(12.5))
    _no_temporaries(tmp_path, {out.name})


def test_grey_content_in_colour_frames_reads_back_grey(tmp_path, rng):
    g = _grey(rng)
    out = tmp_path / "g.avi"
    write_video(out, np.repeat(g, 3, axis=3), 25)  # stored as bgr0
    clip = read_video(out)
    assert clip.frames.shape == g.shape
    assert np.array_equal(clip.frames, g)


def test_grey_frames_given_as_3d(tmp_path, rng):
    g = _grey(rng)[..., 0]
    out = tmp_path / "g.mkv"
    write_video(out, g, 25)
    assert np.array_equal(read_video(out).frames[..., 0], g)


@pytest.mark.parametrize("colour", [True, False])
def test_mp4_round_trip_close(tmp_path, colour):
    frames = _smooth(colour=colour)
    out = tmp_path / "clip.mp4"
    write_video(out, frames, 25, crf=12)
    clip = read_video(out)
    assert clip.n_frames == frames.shape[0]
    assert clip.channels == frames.shape[3]
    assert clip.fps == pytest.approx(25)
    err = np.abs(clip.frames.astype(int) - frames).mean()
    # yuv420p: chroma subsampling of this strongly coloured pattern costs ~4 levels
    # even at crf 0; grey content loses ~0.5 (limited-range rounding)
    assert err < (6.0 if colour else 2.5)


def test_mp4_odd_size_is_padded_to_even(tmp_path):
    frames = _smooth(t=4, h=31, w=45)
    out = tmp_path / "odd.mp4"
    write_video(out, frames, 25)
    clip = read_video(out)
    assert clip.frames.shape == (4, 32, 46, 3)
    assert np.abs(clip.frames[:, :31, :45].astype(int) - frames).mean() < 6.0


def test_gif_round_trip(tmp_path, rng):
    frames = _colour(rng, t=7)
    out = tmp_path / "clip.gif"
    write_video(out, frames, 20)
    clip = read_video(out)
    assert clip.frames.shape == frames.shape
    assert clip.fps == pytest.approx(20)
    grey = _grey(rng, t=5)
    write_video(tmp_path / "grey.gif", grey, 25)
    back = read_video(tmp_path / "grey.gif")
    assert np.array_equal(back.frames, grey)  # 256 greys fit a GIF palette


def test_png_folder_round_trip(tmp_path, rng):
    for kind, frames in (("c", _colour(rng)), ("g", _grey(rng))):
        out = tmp_path / f"frames_{kind}"
        write_video(out, frames, 25)
        names = sorted(n for n in os.listdir(out) if n != MARKER)
        assert names[0] == "frame_00000.png" and len(names) == frames.shape[0]
        assert (out / MARKER).is_file()  # the folder is marked as chaosynth's, so --force may replace it
        clip = read_video(out)
        assert np.array_equal(clip.frames, frames)
    # trailing slash form, and the folder is replaced as a whole
    write_video(str(tmp_path / "frames_c") + "/", _grey(rng, t=2), 25)
    assert sorted(os.listdir(tmp_path / "frames_c")) == [MARKER, "frame_00000.png", "frame_00001.png"]


def test_png_folder_sorted_numerically(tmp_path, rng):
    import imageio.v3 as iio

    folder = tmp_path / "pngs"
    folder.mkdir()
    frames = _colour(rng, t=12)
    for i, f in enumerate(frames):
        iio.imwrite(folder / f"f{i}.png", f)
    assert np.array_equal(read_video(folder).frames, frames)


def test_float_frames_are_rounded_and_clipped(tmp_path):
    frames = np.array([[[-5.0, 3.4], [254.6, 300.0]]] * 2)[..., None]
    out = tmp_path / "f.mkv"
    write_video(out, frames, 25)
    assert read_video(out).frames[0, :, :, 0].tolist() == [[0, 3], [255, 255]]


def test_streaming_writer(tmp_path, rng):
    frames = _colour(rng, t=9)
    out = tmp_path / "s.mkv"
    with VideoWriter(out, 25, frames.shape[1:]) as w:
        for f in frames:
            w.write(f)
        assert not out.exists()
    assert w.n_written == 9
    assert np.array_equal(read_video(out).frames, frames)


# --------------------------------------------------------------------------- atomic writes


@pytest.mark.parametrize("name", ["a.avi", "a.mp4", "a.gif", "frames"])
def test_failure_leaves_no_file(tmp_path, rng, name):
    out = tmp_path / name
    with pytest.raises(RuntimeError):
        with VideoWriter(out, 25, (16, 16, 3)) as w:
            w.write(_colour(rng, t=1, h=16, w=16)[0])
            raise RuntimeError("boom")
    assert not out.exists()
    _no_temporaries(tmp_path, set())


@pytest.mark.parametrize("name", ["a.mkv", "frames"])
def test_failure_keeps_existing_target(tmp_path, rng, name):
    out = tmp_path / name
    old = _colour(rng, t=3, h=16, w=16)
    write_video(out, old, 25)
    bad = _colour(rng, t=4, h=16, w=16).astype(np.float64)
    bad[2, 0, 0, 0] = np.nan
    with pytest.raises(ParameterError, match="frame 2"):
        write_video(out, bad, 25)
    assert np.array_equal(read_video(out).frames, old)
    _no_temporaries(tmp_path, {name})


def test_wrong_frame_shape_in_writer(tmp_path, rng):
    out = tmp_path / "w.avi"
    with pytest.raises(ParameterError, match="shape"):
        with VideoWriter(out, 25, (16, 16, 3)) as w:
            w.write(np.zeros((16, 15, 3), np.uint8))
    assert not out.exists()


def test_writer_without_frames_refused(tmp_path):
    out = tmp_path / "empty.avi"
    with pytest.raises(ParameterError, match="no frame"):
        with VideoWriter(out, 25, (8, 8)):
            pass
    assert not out.exists()
    _no_temporaries(tmp_path, set())


# --------------------------------------------------------------------------- bad arguments and inputs


def test_bad_write_arguments(tmp_path, rng):
    frames = _colour(rng)
    with pytest.raises(ParameterError, match=r"\.mov.*\.avi"):
        write_video(tmp_path / "x.mov", frames, 25)
    with pytest.raises(ParameterError, match="fps"):
        write_video(tmp_path / "x.avi", frames, 0)
    with pytest.raises(ParameterError, match="frames"):
        write_video(tmp_path / "x.avi", frames[..., :2], 25)
    with pytest.raises(ParameterError, match="crf"):
        write_video(tmp_path / "x.mp4", frames, 25, crf=99)
    with pytest.raises(ParameterError, match="max_frames"):
        read_video(tmp_path / "x.avi", max_frames=0)
    assert list(tmp_path.iterdir()) == []


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="nope.avi"):
        read_video(tmp_path / "nope.avi")
    with pytest.raises(InputError, match="nope.avi"):
        probe_video(tmp_path / "nope.avi")


def test_text_file_renamed_avi(tmp_path):
    bad = tmp_path / "notes.avi"
    bad.write_text("this is not a video\n" * 50)
    for fn in (read_video, probe_video, lambda p: list(iter_video_frames(p))):
        with pytest.raises(InputError, match="notes.avi") as err:
            fn(bad)
        assert "\n" not in str(err.value)


def test_empty_file(tmp_path):
    bad = tmp_path / "empty.mkv"
    bad.write_bytes(b"")
    with pytest.raises(InputError, match="empty.mkv"):
        read_video(bad)


@pytest.mark.parametrize("name", ["t.avi", "t.mkv", "t.mp4", "t.gif"])
def test_truncated_written_file(tmp_path, rng, name):
    full = tmp_path / name
    write_video(full, _smooth(t=20, h=32, w=32), 25)
    data = full.read_bytes()
    cut = tmp_path / f"cut_{name}"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    with pytest.raises(InputError, match=f"cut_{name}"):
        read_video(cut)


def test_last_frame_lost_is_a_note(tmp_path, rng):
    # a stream whose last frame does not decode (the shared HD flame: 117 packets, 116 frames) is read
    # with a note; two or more frames short is still refused as truncated
    frames = _colour(rng, t=20, h=32, w=32)
    full = tmp_path / "full.mkv"
    write_video(full, frames, 25)
    data = full.read_bytes()
    one = tmp_path / "one_short.mkv"
    one.write_bytes(data[: packet_offsets(full)[-1] + 16])  # into the last frame's data
    clip = read_video(one)
    assert clip.n_frames == 19
    assert np.array_equal(clip.frames, frames[:19])
    assert len(clip.notes) == 1 and "one_short.mkv" in clip.notes[0] and "last frame" in clip.notes[0]
    assert sum(1 for _ in iter_video_frames(one)) == 19
    assert read_video(full).notes == ()
    three = tmp_path / "three_short.mkv"
    three.write_bytes(data[: packet_offsets(full)[-3] + 16])
    with pytest.raises(InputError, match="three_short.mkv: truncated"):
        read_video(three)
    # a short clip one frame short is not guessed at: refused
    small = tmp_path / "small.mkv"
    write_video(small, frames[:5], 25)
    cut = tmp_path / "small_cut.mkv"
    cut.write_bytes(small.read_bytes()[: packet_offsets(small)[-1] + 16])
    with pytest.raises(InputError, match="small_cut.mkv: truncated"):
        read_video(cut)


def test_truncated_real_clips(tmp_path, samples, shared_data):
    sources = [samples / "tree.avi"]
    for rel in (
        "dynamic-textures/gpeyre-siims2014/fire5_exemplar.avi",
        "dynamic-textures/dyntex-clips/571c110_flag.avi",
    ):
        if (shared_data / rel).exists():
            sources.append(shared_data / rel)
    for src in sources:
        data = src.read_bytes()
        cut = tmp_path / f"cut_{src.name}"
        cut.write_bytes(data[: int(len(data) * 0.9)])
        with pytest.raises(InputError, match=f"cut_{src.name}"):
            read_video(cut)
        # streaming raises too, once the end is reached
        with pytest.raises(InputError, match=f"cut_{src.name}"):
            for _ in iter_video_frames(cut):
                pass


def test_png_folder_errors(tmp_path, rng):
    import imageio.v3 as iio

    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(InputError, match="no PNG"):
        read_video(empty)
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    iio.imwrite(mixed / "a0.png", _colour(rng, t=1, h=8, w=8)[0])
    iio.imwrite(mixed / "a1.png", _colour(rng, t=1, h=8, w=9)[0])
    with pytest.raises(InputError, match="frame 1 is 9x8"):
        read_video(mixed)
    (mixed / "a1.png").write_text("junk")
    with pytest.raises(InputError, match="a1.png"):
        read_video(mixed)


def test_does_not_touch_shared_clip_copy(tmp_path, samples):
    # reading must not modify the file (and works on a copy under another name)
    copy = tmp_path / "tree copy.avi"
    shutil.copy(samples / "tree.avi", copy)
    before = copy.read_bytes()
    read_video(copy, max_frames=3)
    assert copy.read_bytes() == before


@pytest.mark.parametrize("ext", [".avi", ".mkv", ".mp4"])
def test_same_frames_give_the_same_bytes(tmp_path, ext):
    """Byte-deterministic output, also for encodes repeated inside one process (libx264 mbtree was not)."""
    rng = np.random.default_rng(0)
    t = np.arange(40)[:, None, None, None]
    x = np.arange(160)[None, None, :, None]
    frames = (128 + 80 * np.sin(t / 5 + x / 9) + rng.normal(0, 20, (40, 120, 160, 3))).clip(0, 255).astype(np.uint8)
    blobs = set()
    for i in range(5):
        write_video(tmp_path / f"v{i}{ext}", frames, 15)
        blobs.add((tmp_path / f"v{i}{ext}").read_bytes())
    assert len(blobs) == 1
