"""Read and write video clips as uint8 arrays, with no system ffmpeg.

Reading decodes with PyAV (the library behind imageio's ``pyav`` plugin) frame by
frame, which is what ``imageio.v3.imiter(path, plugin="pyav")`` does: it reads the
raw BGR, MPEG-4 and Cinepak AVIs of the shared data, MP4, MKV and GIF.  Frame
indexing (``imread``) is avoided because on variable-frame-rate files such as
``tree.avi`` it pads the 68 real frames out to 444.  ``cv2.VideoCapture`` is not
used: it crashes the process on the raw AVIs.

Writing chooses the format from the extension:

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
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Iterator, NamedTuple

import numpy as np

from chaosynth.errors import InputError, ParameterError
from chaosynth.io.atomic import atomic_path
from chaosynth.io.paths import input_file
from chaosynth.validation import positive_float, positive_int

__all__ = [
    "Clip",
    "VideoInfo",
    "VideoWriter",
    "SUPPORTED_OUTPUTS",
    "output_kind",
    "iter_video_frames",
    "probe_video",
    "read_video",
    "write_video",
]

DEFAULT_FPS = 25.0
SUPPORTED_OUTPUTS = (".avi", ".mkv", ".mp4", ".gif", "folder of PNGs (no extension or trailing '/')")

_GRAY_FORMATS = {"gray", "ya8", "monow", "monob", "ya16be", "ya16le"}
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
    """

    frames: np.ndarray
    fps: float
    source: Path
    timestamps: np.ndarray | None = None

    @property
    def n_frames(self) -> int:
        return int(self.frames.shape[0])

    @property
    def height(self) -> int:
        return int(self.frames.shape[1])

    @property
    def width(self) -> int:
        return int(self.frames.shape[2])

    @property
    def channels(self) -> int:
        return int(self.frames.shape[3])

    @property
    def is_gray(self) -> bool:
        return self.channels == 1


class VideoInfo(NamedTuple):
    """What :func:`probe_video` returns (a plain tuple is fine to unpack)."""

    n_frames: int | None
    height: int
    width: int
    channels: int
    fps: float


# --------------------------------------------------------------------------- helpers


def _name(path) -> str:
    return os.fspath(path)


def _short(exc: BaseException, path=None) -> str:
    """One-line reason from an exception, without repeating the file name."""
    msg = " ".join(str(exc).split()) or type(exc).__name__
    if path is not None:
        msg = msg.replace(f": '{os.fspath(path)}'", "").replace(os.fspath(path), "the file")
    if len(msg) > 160:
        msg = msg[:157] + "..."
    return f"{type(exc).__name__}: {msg}"


def _release_av_thread_state() -> None:
    """Drop PyAV's per-thread swscale reformatter (same workaround as imageio).

    PyAV keeps a swscale worker pool on a thread-local that survives closing the
    container and can deadlock a later ``fork`` (multiprocessing pools).
    """
    try:
        import av.video.frame as avframe

        local = getattr(avframe, "_thread_local", None)
        if getattr(local, "reformatter", None) is not None:
            del local.reformatter
    except Exception:  # pragma: no cover - best effort only
        pass


def _natural_key(name: str):
    return [int(tok) if tok.isdigit() else tok.lower() for tok in re.split(r"(\d+)", name)]


def _rgb_to_gray(frame: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.cvtColor(np.ascontiguousarray(frame), cv2.COLOR_RGB2GRAY)


def _is_gray_format(name: str | None) -> bool:
    if not name:
        return False
    return name in _GRAY_FORMATS or name.startswith("gray")


def _fps_of(stream) -> float:
    for attr in ("average_rate", "guessed_rate", "base_rate"):
        try:
            rate = getattr(stream, attr)
        except Exception:
            rate = None
        if rate:
            value = float(rate)
            if np.isfinite(value) and 0 < value < 10_000:
                return value
    return DEFAULT_FPS


# --------------------------------------------------------------------------- sources


class _AVSource:
    """A container opened with PyAV; yields decoded frames as arrays."""

    def __init__(self, path: Path):
        import av

        self.path = path
        try:
            self.container = av.open(_name(path), mode="r")
        except FileNotFoundError:
            raise InputError(f"{path}: file not found") from None
        except Exception as exc:
            raise InputError(f"{path}: not a readable video ({_short(exc, path)})") from None
        try:
            videos = self.container.streams.video
            if not videos:
                raise InputError(f"{path}: contains no video stream")
            self.stream = videos[0]
            cc = self.stream.codec_context
            self.width = int(cc.width or 0)
            self.height = int(cc.height or 0)
            self.gray = _is_gray_format(getattr(cc, "pix_fmt", None))
            self.fps = _fps_of(self.stream)
        except InputError:
            self.close()
            raise
        except Exception as exc:
            self.close()
            raise InputError(f"{path}: not a readable video ({_short(exc, path)})") from None

    def close(self) -> None:
        try:
            self.container.close()
        except Exception:
            pass
        _release_av_thread_state()

    def count_packets(self) -> int | None:
        n = 0
        try:
            for packet in self.container.demux(self.stream):
                if packet.size:
                    n += 1
        except Exception:
            return None
        return n

    def _is_gif(self) -> bool:
        try:
            return self.container.format.name == "gif"
        except Exception:
            return False

    def _gif_has_trailer(self) -> bool:
        """A complete GIF ends with the trailer byte 0x3B (trailing NULs tolerated)."""
        try:
            with open(self.path, "rb") as fh:
                fh.seek(0, os.SEEK_END)
                size = fh.tell()
                fh.seek(max(0, size - 64))
                tail = fh.read().rstrip(b"\x00")
        except OSError:
            return True
        return tail.endswith(b";")

    def _expected_end(self) -> float | None:
        """Seconds the stream should last according to the headers (None: unknown)."""
        s = self.stream
        candidates = []
        try:
            if s.frames and s.average_rate:
                candidates.append(float(s.frames / s.average_rate))
        except Exception:
            pass
        try:
            if s.duration and s.time_base:
                candidates.append(float(s.duration * s.time_base))
        except Exception:
            pass
        if not candidates:
            try:
                if self.container.duration and len(self.container.streams) == 1:
                    candidates.append(self.container.duration / 1_000_000)
            except Exception:
                pass
        return max(candidates) if candidates else None

    def frames(self, *, as_gray: bool, max_frames: int | None = None) -> Iterator[tuple[np.ndarray, float | None]]:
        """Yield ``(frame, seconds)``; frames are (H, W) grey or (H, W, 3) RGB uint8."""
        path = self.path
        fmt = "gray" if as_gray else "rgb24"
        n = 0
        end = None
        start = None
        period = 1.0 / self.fps
        try:
            if self.stream.start_time is not None and self.stream.time_base:
                start = float(self.stream.start_time * self.stream.time_base)
        except Exception:
            start = None
        decoder = self.container.decode(self.stream)
        while True:
            try:
                frame = next(decoder)
            except StopIteration:
                break
            except Exception as exc:
                raise InputError(f"{path}: corrupt video data after frame {n} ({_short(exc)})") from None
            try:
                arr = frame.to_ndarray(format=fmt)
                t = float(frame.time) if frame.time is not None else None
            except Exception as exc:
                raise InputError(f"{path}: cannot convert frame {n} ({_short(exc)})") from None
            if t is not None:
                dur = period
                try:
                    if frame.duration and frame.time_base:
                        dur = float(frame.duration * frame.time_base)
                except Exception:
                    pass
                end = t + dur if end is None else max(end, t + dur)
            yield arr, t
            n += 1
            if max_frames is not None and n >= max_frames:
                return
        if n == 0:
            raise InputError(f"{path}: contains no decodable frames")
        if self._is_gif() and not self._gif_has_trailer():
            raise InputError(f"{path}: truncated GIF (no trailer byte after {n} frames)")
        expected = self._expected_end()
        if expected is not None and end is not None:
            got = end - (start or 0.0)
            if got < expected - (0.75 * period + 0.001 * expected):
                raise InputError(
                    f"{path}: truncated or damaged: decoded {n} frames covering {got:.2f} s "
                    f"of the {expected:.2f} s the header announces"
                )


class _PNGSource:
    """A folder of PNG frames, sorted by name (numbers compared as numbers; hidden files skipped)."""

    def __init__(self, path: Path):
        self.path = path
        try:
            entries = [
                p for p in path.iterdir()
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
        raise InputError(
            f"{path}: frame {index} is {arr.shape[1]}x{arr.shape[0]} but frame 0 is {first[1]}x{first[0]}"
        )


# --------------------------------------------------------------------------- reading


def iter_video_frames(path, *, gray: bool = False, max_frames: int | None = None) -> Iterator[np.ndarray]:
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


def read_video(path, *, gray: bool = False, max_frames: int | None = None) -> Clip:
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
        than the header announces), zero frames, frames of different sizes.
    ParameterError
        ``max_frames`` not a positive integer.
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
    return Clip(frames=video, fps=fps, source=Path(path), timestamps=stamps)


def probe_video(path) -> VideoInfo:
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
    """
    src = _open_source(path)
    try:
        n = src.count_packets()
        if n == 0:
            raise InputError(f"{src.path}: contains no frames")
        return VideoInfo(n, int(src.height), int(src.width), 1 if src.gray else 3, float(src.fps))
    finally:
        src.close()


# --------------------------------------------------------------------------- writing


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


def output_kind(path) -> str:
    """Writer chosen for ``path``: "ffv1", "h264", "gif" or "png" (a folder).

    Raises
    ------
    ParameterError
        For an unsupported extension, so callers can check before any work.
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


class _AVBackend:
    def __init__(self, tmp: Path, kind: str, fps: float, shape, crf: int, preset: str):
        import av

        h, w, c = shape
        self.gray = c == 1
        self.pad = (0, 0)
        rate = Fraction(fps).limit_denominator(1001)
        self.container = av.open(_name(tmp), mode="w", options={"fflags": "+bitexact"})
        try:
            if kind == "ffv1":
                stream = self.container.add_stream("ffv1", rate=rate)
                stream.pix_fmt = "gray" if self.gray else "bgr0"
            else:
                stream = self.container.add_stream("libx264", rate=rate)
                stream.pix_fmt = "yuv420p"
                # mbtree=0: libx264's macroblock tree made the bytes depend on the process's history.
                stream.options = {"crf": str(int(crf)), "preset": preset, "x264-params": "mbtree=0"}
                self.pad = (h % 2, w % 2)
            stream.width = w + self.pad[1]
            stream.height = h + self.pad[0]
            stream.codec_context.time_base = Fraction(1, 1) / rate
        except Exception:
            self.container.close()
            raise
        self.stream = stream
        self.n = 0

    def write(self, arr: np.ndarray) -> None:
        import av

        if self.pad != (0, 0):
            widths = ((0, self.pad[0]), (0, self.pad[1])) + (((0, 0),) if arr.ndim == 3 else ())
            arr = np.pad(arr, widths, mode="edge")
        frame = av.VideoFrame.from_ndarray(arr, format="gray" if self.gray else "rgb24")
        frame.pts = self.n
        frame.time_base = self.stream.codec_context.time_base
        self.n += 1
        for packet in self.stream.encode(frame):
            self.container.mux(packet)

    def finish(self) -> None:
        try:
            for packet in self.stream.encode(None):
                self.container.mux(packet)
        finally:
            self.container.close()
            _release_av_thread_state()

    def abort(self) -> None:
        try:
            self.container.close()
        except Exception:
            pass
        _release_av_thread_state()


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
            self.tmp, np.stack(self.frames), plugin="pillow", extension=".gif", is_batch=True,
            duration=self.duration, loop=0,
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
        self._atomic = None
        self._backend = None

    # context management -------------------------------------------------------
    def __enter__(self) -> VideoWriter:
        self.open()
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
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

    def write(self, frame) -> None:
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


def write_video(path, frames, fps, *, crf: int = 18) -> None:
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
    """
    kind_check = _output_kind(path)  # fail fast on the extension
    del kind_check
    if not isinstance(frames, np.ndarray):
        try:
            frames = np.asarray(frames)
        except Exception:
            raise ParameterError(f"frames: expected an array of shape (T, H, W[, C]), got {type(frames).__name__}") from None
    if frames.ndim == 3:
        frames = frames[..., None]
    if frames.ndim != 4 or frames.shape[3] not in (1, 3) or frames.shape[0] < 1:
        raise ParameterError(f"frames: expected shape (T, H, W), (T, H, W, 1) or (T, H, W, 3) with T >= 1, got {frames.shape}")
    with VideoWriter(path, fps, frames.shape[1:], crf=crf) as writer:
        for frame in frames:
            writer.write(frame)
