"""Read video clips as uint8 arrays (PyAV, or a folder of PNG frames), with no system ffmpeg.

Reading decodes with PyAV (the library behind imageio's ``pyav`` plugin) frame by
frame, which is what ``imageio.v3.imiter(path, plugin="pyav")`` does: it reads the
raw BGR, MPEG-4 and Cinepak AVIs of the shared data, MP4, MKV and GIF.  Frame
indexing (``imread``) is avoided because on variable-frame-rate files such as
``tree.avi`` it pads the 68 real frames out to 444.  ``cv2.VideoCapture`` is not
used: it crashes the process on the raw AVIs.  A folder is read as its PNG
frames sorted by name (numbers compared as numbers).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, NamedTuple

import numpy as np

from chaosynth.errors import InputError, ParameterError
from chaosynth.io._pyav import DEFAULT_FPS, _AVSource, _short
from chaosynth.io.paths import input_file
from chaosynth.validation import positive_int

__all__ = ["Clip", "VideoInfo", "iter_video_frames", "probe_video", "read_video"]

_PNG_SUFFIXES = {".png"}


# --------------------------------------------------------------------------- types


@dataclass(frozen=True, eq=False)
class Clip:
    """A decoded clip.

    Attributes
    ----------
    frames : np.ndarray [shape=(T, H, W, C), dtype=uint8]
        C = 1 for grey, 3 for RGB.
    fps : float
        Frame rate from the stream metadata (25 when the file has none).
    source : pathlib.Path
        The file or folder read.
    timestamps : np.ndarray [shape=(T,)] or None
        Presentation time of each frame in seconds, when the container has them.
        On variable-frame-rate files (``tree.avi``) they are irregular.
    notes : tuple of str
        What the reader found and worked round, one line each (a last frame
        that does not decode); the commands print them unless ``--quiet``.
    """

    frames: np.ndarray
    fps: float
    source: Path
    timestamps: np.ndarray | None = None
    notes: tuple[str, ...] = ()

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.frames.shape[0])

    @property
    def height(self) -> int:
        """Frame height in pixels."""
        return int(self.frames.shape[1])

    @property
    def width(self) -> int:
        """Frame width in pixels."""
        return int(self.frames.shape[2])

    @property
    def channels(self) -> int:
        """Channels per pixel (1 for gray, 3 for colour)."""
        return int(self.frames.shape[3])

    @property
    def is_gray(self) -> bool:
        """Whether the clip has one channel."""
        return self.channels == 1


class VideoInfo(NamedTuple):
    """What :func:`probe_video` returns (a plain tuple is fine to unpack)."""

    n_frames: int | None
    height: int
    width: int
    channels: int
    fps: float


# --------------------------------------------------------------------------- helpers


def _natural_key(name: str):
    return [int(tok) if tok.isdigit() else tok.lower() for tok in re.split(r"(\d+)", name)]


def _rgb_to_gray(frame: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.cvtColor(np.ascontiguousarray(frame), cv2.COLOR_RGB2GRAY)


# --------------------------------------------------------------------------- PNG folders


class _PNGSource:
    """A folder of PNG frames, sorted by name (numbers compared as numbers; hidden files skipped)."""

    notes: tuple[str, ...] = ()  # nothing a folder's reader works round (the video source's notes: _AVSource)

    def __init__(self, path: Path):
        self.path = path
        try:
            entries = [
                p
                for p in path.iterdir()
                if p.suffix.lower() in _PNG_SUFFIXES and not p.name.startswith(".") and p.is_file()
            ]
        except OSError as exc:
            raise InputError(f"{path}: cannot list folder ({_short(exc)})") from None
        if not entries:
            raise InputError(f"{path}: folder contains no PNG frames")
        self.files = sorted(entries, key=lambda p: _natural_key(p.name))
        from PIL import Image

        try:
            with Image.open(self.files[0]) as im:
                self.width, self.height = im.size
                self.gray = im.mode in ("1", "L", "LA", "I", "I;16", "I;16B", "I;16L", "F")
        except Exception as exc:
            raise InputError(f"{self.files[0]}: not a readable PNG ({_short(exc)})") from None
        self.fps = DEFAULT_FPS

    def close(self) -> None:
        pass

    def count_packets(self) -> int:
        return len(self.files)

    def _load(self, file: Path) -> np.ndarray:
        import imageio.v3 as iio

        try:
            img = np.asarray(iio.imread(file, plugin="pillow"))
        except Exception as exc:
            raise InputError(f"{file}: not a readable PNG ({_short(exc)})") from None
        if img.dtype == np.uint16 or img.dtype == np.int32:
            img = np.clip(np.rint(img.astype(np.float64) / 257.0), 0, 255).astype(np.uint8)
        elif img.dtype == bool:
            img = img.astype(np.uint8) * 255
        elif img.dtype != np.uint8:
            raise InputError(f"{file}: unsupported PNG sample type {img.dtype}")
        if img.ndim == 3 and img.shape[2] in (2, 4):  # drop alpha
            img = img[..., :-1]
        if img.ndim == 3 and img.shape[2] == 1:
            img = img[..., 0]
        if img.ndim not in (2, 3) or (img.ndim == 3 and img.shape[2] != 3):
            raise InputError(f"{file}: unsupported PNG layout {img.shape}")
        return img

    def frames(self, *, as_gray: bool, max_frames: int | None = None):
        for i, file in enumerate(self.files):
            if max_frames is not None and i >= max_frames:
                return
            img = self._load(file)
            if as_gray and img.ndim == 3:
                if self.gray and np.array_equal(img[..., 0], img[..., 1]) and np.array_equal(img[..., 1], img[..., 2]):
                    img = img[..., 0]
                elif self.gray:
                    raise InputError(f"{file}: colour frame in a folder of grey frames")
                else:
                    img = _rgb_to_gray(img)
            elif not as_gray and img.ndim == 2:
                img = np.repeat(img[:, :, None], 3, axis=2)
            yield img, i / self.fps


def _open_source(path) -> _AVSource | _PNGSource:
    try:
        p = Path(path)
    except TypeError:
        raise ParameterError(f"path: expected a file or folder path, got {type(path).__name__}") from None
    if input_file(p, folder_ok=True).is_dir():
        return _PNGSource(p)
    return _AVSource(p)


def _check_size(path, index: int, arr: np.ndarray, first: tuple) -> None:
    if arr.shape[:2] != first:
        raise InputError(f"{path}: frame {index} is {arr.shape[1]}x{arr.shape[0]} but frame 0 is {first[1]}x{first[0]}")


# --------------------------------------------------------------------------- reading


def iter_video_frames(
    path: str | os.PathLike[str], *, gray: bool = False, max_frames: int | None = None
) -> Iterator[np.ndarray]:
    """Yield the frames of a video or PNG folder one at a time.

    Parameters
    ----------
    path : str or os.PathLike
        Video file (anything PyAV decodes) or folder of PNG frames.
    gray : bool
        Convert colour frames to grey (``cv2.cvtColor`` RGB2GRAY).
    max_frames : int or None
        Stop after this many frames.

    Yields
    ------
    frame : np.ndarray [shape=(H, W, C), dtype=uint8]
        C = 1 when ``gray`` or when the stream's pixel format is grey (or the first
        PNG is grey), else C = 3.  Unlike :func:`read_video`, a colour-coded stream
        whose content happens to be grey is yielded with C = 3: a stream cannot be
        judged before its end.

    Raises
    ------
    InputError
        Missing, unreadable, corrupt or truncated file, no frames, or frames of
        different sizes (raised when reached; earlier frames have been yielded).
        A last frame that does not decode is skipped as in :func:`read_video`
        (which reports it in ``Clip.notes``).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from chaosynth.io.video import iter_video_frames, write_video
    >>> tmp = tempfile.TemporaryDirectory()
    >>> frames = np.random.default_rng(0).integers(0, 256, (5, 16, 24, 3), dtype=np.uint8)
    >>> write_video(f"{tmp.name}/clip.mkv", frames, 25)
    >>> [f.shape for f in iter_video_frames(f"{tmp.name}/clip.mkv", gray=True, max_frames=2)]
    [(16, 24, 1), (16, 24, 1)]
    >>> tmp.cleanup()
    """
    if max_frames is not None:
        max_frames = positive_int(max_frames, "max_frames")
    src = _open_source(path)
    try:
        first = None
        for i, (arr, _t) in enumerate(src.frames(as_gray=src.gray, max_frames=max_frames)):
            if gray and arr.ndim == 3:
                arr = _rgb_to_gray(arr)
            if first is None:
                first = arr.shape[:2]
            _check_size(src.path, i, arr, first)
            yield arr[:, :, None] if arr.ndim == 2 else arr
    finally:
        src.close()


def read_video(path: str | os.PathLike[str], *, gray: bool = False, max_frames: int | None = None) -> Clip:
    """Read a whole clip into memory.

    Parameters
    ----------
    path : str or os.PathLike
        Video file (AVI rawvideo/MPEG-4/Cinepak/FFV1, MP4, MKV, GIF, ...) or a
        folder of PNG frames sorted by name.
    gray : bool
        Convert colour to grey with ``cv2.cvtColor`` (RGB2GRAY).
    max_frames : int or None
        Read at most this many frames (the truncation check is then skipped).

    Returns
    -------
    Clip
        ``frames`` uint8 [shape=(T, H, W, C)]: C = 1 when ``gray``, when the
        stream's pixel format is grey, or when all three channels are equal in
        every frame (grey content in a colour container, e.g. an H.264 or GIF
        file written from grey frames); C = 3 otherwise.  ``fps`` from the
        stream metadata, 25 when absent (and for PNG folders).

    Raises
    ------
    InputError
        Missing file, unreadable or corrupt file, truncated file (fewer frames
        than the header announces; a stream of 10 frames or more whose only
        missing frame is the last is read, with a line in ``Clip.notes``),
        zero frames, frames of different sizes.
    ParameterError
        ``max_frames`` not a positive integer.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from chaosynth.io.video import read_video, write_video
    >>> tmp = tempfile.TemporaryDirectory()
    >>> frames = np.random.default_rng(0).integers(0, 256, (5, 16, 24, 3), dtype=np.uint8)
    >>> write_video(f"{tmp.name}/clip.mkv", frames, 25)
    >>> clip = read_video(f"{tmp.name}/clip.mkv")
    >>> clip.frames.shape, clip.fps
    ((5, 16, 24, 3), 25.0)
    >>> bool(np.array_equal(clip.frames, frames))  # FFV1 is lossless
    True
    >>> read_video(f"{tmp.name}/clip.mkv", gray=True, max_frames=2).frames.shape
    (2, 16, 24, 1)
    >>> tmp.cleanup()
    """
    if max_frames is not None:
        max_frames = positive_int(max_frames, "max_frames")
    src = _open_source(path)
    frames: list[np.ndarray] = []
    times: list[float | None] = []
    try:
        first = None
        all_equal = not src.gray and not gray
        for i, (arr, t) in enumerate(src.frames(as_gray=src.gray, max_frames=max_frames)):
            if first is None:
                first = arr.shape[:2]
            _check_size(src.path, i, arr, first)
            if arr.ndim == 3:
                if gray:
                    arr = _rgb_to_gray(arr)
                elif all_equal:
                    all_equal = bool(
                        np.array_equal(arr[..., 0], arr[..., 1]) and np.array_equal(arr[..., 1], arr[..., 2])
                    )
            frames.append(arr)
            times.append(t)
        fps = float(src.fps)
    finally:
        src.close()
    if not frames:  # pragma: no cover - sources raise before this
        raise InputError(f"{src.path}: contains no frames")
    if frames[0].ndim == 3 and all_equal:
        frames = [f[..., 0] for f in frames]
    video = np.stack(frames)
    del frames
    if video.ndim == 3:
        video = video[..., None]
    stamps = None if any(t is None for t in times) else np.asarray(times, dtype=np.float64)
    return Clip(frames=video, fps=fps, source=Path(path), timestamps=stamps, notes=tuple(src.notes))


def probe_video(path: str | os.PathLike[str]) -> VideoInfo:
    """Frame count, size, channels and frame rate without decoding.

    Parameters
    ----------
    path : str or os.PathLike
        Video file or PNG folder.

    Returns
    -------
    VideoInfo
        ``(n_frames, height, width, channels, fps)``.  ``n_frames`` counts the
        container's non-empty packets (exact for the shared clips, including
        variable-frame-rate ``tree.avi`` whose header says 444 for 68 frames),
        None when the container cannot be walked.  ``channels`` is 1 only for a
        grey pixel format (or a grey first PNG): grey content in a colour stream
        reports 3 here while :func:`read_video` returns C = 1.

    Raises
    ------
    InputError
        Missing or unreadable file.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from chaosynth.io.video import probe_video, write_video
    >>> tmp = tempfile.TemporaryDirectory()
    >>> write_video(f"{tmp.name}/clip.avi", np.zeros((7, 16, 24), np.uint8), 12.5)
    >>> probe_video(f"{tmp.name}/clip.avi")
    VideoInfo(n_frames=7, height=16, width=24, channels=1, fps=12.5)
    >>> tmp.cleanup()
    """
    src = _open_source(path)
    try:
        n = src.count_packets()
        if n == 0:
            raise InputError(f"{src.path}: contains no frames")
        return VideoInfo(n, int(src.height), int(src.width), 1 if src.gray else 3, float(src.fps))
    finally:
        src.close()
