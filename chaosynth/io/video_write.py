"""Write video clips from uint8 arrays; the format follows the extension.

=============  ==============================================================
``.avi``       FFV1, lossless; colour stored as ``bgr0``, grey as ``gray``, so
``.mkv``       both read back bit-exact (FFV1's default yuv420p would not).
``.mp4``       H.264 (libx264, yuv420p, ``crf``); odd sizes are padded by one
               edge pixel to even.  Lossy.
``.gif``       Pillow, one frame duration of 1/fps (rounded to 10 ms, the GIF
               unit), looping forever.  Colour is quantised to 256 colours;
               Pillow merges consecutive identical frames into one longer frame.
folder         ``frame_00000.png``, ... (a path with no extension or ending in
               ``/``); lossless.
=============  ==============================================================

Every format is byte-deterministic (same frames, same bytes, whatever ran in the
process before): containers are written with ``fflags +bitexact`` (no random
Matroska segment UID, no library version string), and libx264 runs without
macroblock-tree rate control (``mbtree=0``).  With mbtree, this libx264 gave
different bytes for the same frames from one encode to the next inside a
process (decoded pixels up to 32 levels apart; a fresh process was stable, so
it depends on the process's earlier history, e.g. a worker pool); without it
the output is stable.  On the first 50 frames of ``samples/tree.avi`` at crf
18 this costs 0.9 dB PSNR (34.7 -> 33.8 dB) for a 14 % smaller file.

Every output is written to a temporary sibling and renamed on success
(:func:`chaosynth.io.atomic.atomic_path`): a failure leaves no partial file and an
existing target untouched.
"""

from __future__ import annotations

import gc
import os
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import InputError, ParameterError
from chaosynth.io._pyav import _AVBackend, _short
from chaosynth.io.atomic import atomic_path
from chaosynth.validation import positive_float

__all__ = ["SUPPORTED_OUTPUTS", "VideoWriter", "output_kind", "write_video"]

SUPPORTED_OUTPUTS = (".avi", ".mkv", ".mp4", ".gif", "folder of PNGs (no extension or trailing '/')")


def _output_kind(path) -> str:
    text = os.fspath(path)
    p = Path(text)
    if text.endswith(("/", os.sep)) or p.is_dir() or p.suffix == "":
        return "png"
    ext = p.suffix.lower()
    kinds = {".avi": "ffv1", ".mkv": "ffv1", ".mp4": "h264", ".gif": "gif"}
    if ext not in kinds:
        raise ParameterError(
            f"path: unsupported output extension {ext!r} in {text}; supported: {', '.join(SUPPORTED_OUTPUTS)}"
        )
    return kinds[ext]


def output_kind(path: str | os.PathLike[str]) -> str:
    """Writer chosen for ``path``: "ffv1", "h264", "gif" or "png" (a folder).

    Raises
    ------
    ParameterError
        For an unsupported extension, so callers can check before any work.

    Examples
    --------
    >>> from chaosynth.io.video import output_kind
    >>> output_kind("out.mkv"), output_kind("out.mp4"), output_kind("frames/")
    ('ffv1', 'h264', 'png')
    """
    return _output_kind(path)


def _frame_to_uint8(frame, shape: tuple[int, int, int], index: int) -> np.ndarray:
    """Validate one frame; return uint8 (H, W) for grey or (H, W, 3)."""
    try:
        arr = np.asarray(frame)
    except Exception:
        raise ParameterError(f"frame {index}: expected a numeric array, got {type(frame).__name__}") from None
    h, w, c = shape
    if arr.ndim == 2 and c == 1:
        arr = arr[:, :, None]
    if arr.shape != (h, w, c):
        raise ParameterError(f"frame {index}: expected shape {(h, w, c)}, got {arr.shape}")
    if arr.dtype != np.uint8:
        if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
            raise ParameterError(f"frame {index}: expected uint8, integer or float values, got dtype {arr.dtype}")
        if np.issubdtype(arr.dtype, np.floating):
            if not np.all(np.isfinite(arr)):
                raise ParameterError(f"frame {index}: contains NaN or infinite values, shape {arr.shape}")
            arr = np.rint(arr)
        arr = np.clip(arr, 0, 255).astype(np.uint8)
    arr = np.ascontiguousarray(arr)
    return arr[:, :, 0] if c == 1 else arr


class _Backend(Protocol):
    """What :class:`VideoWriter` needs of an encoder: one per format."""

    def write(self, arr: np.ndarray) -> None: ...

    def finish(self) -> None: ...

    def abort(self) -> None: ...


class _GIFBackend:
    """Pillow needs every frame at once: frames are buffered until close."""

    def __init__(self, tmp: Path, fps: float):
        self.tmp = tmp
        self.duration = max(10, int(round(100.0 / fps)) * 10)  # ms, GIF unit is 10 ms
        self.frames: list[np.ndarray] = []

    def write(self, arr: np.ndarray) -> None:
        self.frames.append(arr)

    def finish(self) -> None:
        import imageio.v3 as iio

        iio.imwrite(
            self.tmp,
            np.stack(self.frames),
            plugin="pillow",
            extension=".gif",
            is_batch=True,
            duration=self.duration,
            loop=0,
        )
        self.frames = []

    def abort(self) -> None:
        self.frames = []


class _PNGBackend:
    def __init__(self, tmp: Path):
        self.tmp = tmp
        self.n = 0

    def write(self, arr: np.ndarray) -> None:
        import imageio.v3 as iio

        iio.imwrite(self.tmp / f"frame_{self.n:05d}.png", arr, plugin="pillow", extension=".png")
        self.n += 1

    def finish(self) -> None:
        pass

    def abort(self) -> None:
        pass


class VideoWriter:
    """Streaming, atomic video writer; formats as :func:`write_video`.

    Parameters
    ----------
    path : str or os.PathLike
        Output: ``.avi``/``.mkv`` (FFV1, lossless), ``.mp4`` (H.264), ``.gif``, or a
        folder (no extension or trailing ``/``) of ``frame_00000.png`` files.
    fps : float
        Frame rate (> 0).
    shape : tuple
        Frame shape ``(H, W)`` or ``(H, W, 1)`` for grey, ``(H, W, 3)`` for RGB.
    crf : int
        H.264 quality (0-51, lower is better); ignored by other formats.
    preset : str
        libx264 speed preset.

    Notes
    -----
    Use as a context manager::

        with VideoWriter("out.avi", 25, (64, 64, 3)) as w:
            for frame in frames:
                w.write(frame)

    The file appears under ``path`` only when the block ends without error.
    GIF output buffers the frames in memory (Pillow writes them in one go).
    Frames may be uint8, or integer/float on the 0-255 scale (rounded and clipped).

    Raises
    ------
    ParameterError
        Unknown extension, bad ``fps``, ``shape`` or ``crf``; a frame of the wrong
        shape or with NaN; no frame written before closing.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from chaosynth.io.video import VideoWriter, read_video
    >>> tmp = tempfile.TemporaryDirectory()
    >>> with VideoWriter(f"{tmp.name}/ramp.avi", 25, (8, 8)) as writer:
    ...     for level in range(0, 250, 50):
    ...         writer.write(np.full((8, 8), level, np.uint8))
    >>> writer.n_written, read_video(f"{tmp.name}/ramp.avi").frames[:, 0, 0, 0].tolist()
    (5, [0, 50, 100, 150, 200])
    >>> tmp.cleanup()
    """

    def __init__(self, path, fps, shape, *, crf: int = 18, preset: str = "medium"):
        self.path = Path(path)
        self.kind = _output_kind(path)
        self.fps = positive_float(fps, "fps")
        try:
            shp = tuple(int(s) for s in shape)
        except (TypeError, ValueError):
            raise ParameterError(f"shape: expected (H, W) or (H, W, C), got {shape!r}") from None
        if len(shp) == 2:
            shp = shp + (1,)
        if len(shp) != 3 or shp[2] not in (1, 3) or shp[0] < 1 or shp[1] < 1:
            raise ParameterError(f"shape: expected (H, W), (H, W, 1) or (H, W, 3), got {tuple(shape)}")
        self.shape = shp
        crf_ok = isinstance(crf, (int, np.integer)) and not isinstance(crf, bool) and 0 <= int(crf) <= 51
        if not crf_ok:
            raise ParameterError(f"crf: expected an integer in 0..51, got {crf!r}")
        self.crf = int(crf)
        self.preset = str(preset)
        self.n_written = 0
        self._atomic: AbstractContextManager[Path] | None = None
        self._backend: _Backend | None = None

    # context management -------------------------------------------------------
    def __enter__(self) -> VideoWriter:
        self.open()
        return self

    def __exit__(self, exc_type, exc, tb) -> Literal[False]:
        if self._atomic is None:
            return False
        if exc_type is None:
            self.close()
        else:
            self._abort(exc_type, exc, tb)
        return False

    def open(self) -> None:
        """Create the temporary output (called by ``with``)."""
        if self._atomic is not None:
            raise ParameterError(f"VideoWriter for {self.path}: already open")
        atomic = atomic_path(self.path, directory=self.kind == "png")
        try:
            tmp = atomic.__enter__()
        except OSError as exc:
            raise InputError(f"{self.path}: cannot create output ({_short(exc)})") from None
        try:
            if self.kind == "png":
                self._backend = _PNGBackend(tmp)
            elif self.kind == "gif":
                self._backend = _GIFBackend(tmp, self.fps)
            else:
                self._backend = _AVBackend(tmp, self.kind, self.fps, self.shape, self.crf, self.preset)
        except BaseException as exc:
            atomic.__exit__(type(exc), exc, exc.__traceback__)
            if isinstance(exc, Exception):
                raise InputError(f"{self.path}: cannot open encoder ({_short(exc)})") from None
            raise
        self._atomic = atomic

    def write(self, frame: ArrayLike) -> None:
        """Append one frame.

        Parameters
        ----------
        frame : np.ndarray [shape=(H, W, C)] or [shape=(H, W)] for grey
        """
        if self._backend is None:
            raise ParameterError(f"VideoWriter for {self.path}: write() called before open() / with")
        arr = _frame_to_uint8(frame, self.shape, self.n_written)
        self._backend.write(arr)
        self.n_written += 1

    def close(self) -> None:
        """Finish encoding and rename the temporary output onto ``path``."""
        if self._atomic is None:
            return
        try:
            if self.n_written == 0:
                raise ParameterError(f"frames: no frame was written to {self.path}")
            self._backend.finish()
        except BaseException as exc:
            self._abort(type(exc), exc, exc.__traceback__)
            raise
        atomic, self._atomic, self._backend = self._atomic, None, None
        atomic.__exit__(None, None, None)

    def _abort(self, exc_type, exc, tb) -> None:
        atomic, backend = self._atomic, self._backend
        self._atomic = self._backend = None
        if backend is not None:
            backend.abort()
        if atomic is not None:
            try:
                atomic.__exit__(exc_type, exc, tb)
            except BaseException:
                pass
        gc.collect()


def write_video(path: str | os.PathLike[str], frames: ArrayLike, fps: float, *, crf: int = 18) -> None:
    """Write a clip; the format follows the extension (see the module notes).

    Parameters
    ----------
    path : str or os.PathLike
        ``.avi``/``.mkv`` (lossless FFV1), ``.mp4`` (H.264 yuv420p), ``.gif``, or
        a folder path (no extension or trailing ``/``) for ``frame_00000.png``...
    frames : np.ndarray [shape=(T, H, W, C)] or [shape=(T, H, W)]
        C = 1 (grey) or 3 (RGB); uint8, or numbers on the 0-255 scale (rounded
        and clipped).
    fps : float
        Frame rate (> 0).
    crf : int
        H.264 constant rate factor (mp4 only).

    Raises
    ------
    ParameterError
        Unknown extension, bad ``frames`` shape/dtype, ``fps`` or ``crf``.
    InputError
        The output cannot be created.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from chaosynth.io.video import read_video, write_video
    >>> tmp = tempfile.TemporaryDirectory()
    >>> frames = np.random.default_rng(0).integers(0, 256, (4, 16, 24, 3), dtype=np.uint8)
    >>> write_video(f"{tmp.name}/clip.mkv", frames, 25)  # lossless
    >>> bool(np.array_equal(read_video(f"{tmp.name}/clip.mkv").frames, frames))
    True
    >>> write_video(f"{tmp.name}/clip.mp4", frames, 25, crf=23)  # H.264, lossy
    >>> write_video(f"{tmp.name}/frames/", frames, 25)  # a folder of PNGs, and the marker --force looks for
    >>> sorted(p.name for p in Path(tmp.name, "frames").iterdir())
    ['.chaosynth-output', 'frame_00000.png', 'frame_00001.png', 'frame_00002.png', 'frame_00003.png']
    >>> tmp.cleanup()
    """
    kind_check = _output_kind(path)  # fail fast on the extension
    del kind_check
    if not isinstance(frames, np.ndarray):
        try:
            frames = np.asarray(frames)
        except Exception:
            raise ParameterError(
                f"frames: expected an array of shape (T, H, W[, C]), got {type(frames).__name__}"
            ) from None
    if frames.ndim == 3:
        frames = frames[..., None]
    if frames.ndim != 4 or frames.shape[3] not in (1, 3) or frames.shape[0] < 1:
        raise ParameterError(
            f"frames: expected shape (T, H, W), (T, H, W, 1) or (T, H, W, 3) with T >= 1, got {frames.shape}"
        )
    with VideoWriter(path, fps, frames.shape[1:], crf=crf) as writer:
        for frame in frames:
            writer.write(frame)
