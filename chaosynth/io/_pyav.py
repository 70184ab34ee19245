"""PyAV details shared by the video reader and writer.

Opening and decoding a container (:class:`_AVSource`: frame rate, grey pixel
formats, the truncation checks), encoding FFV1 and H.264 (:class:`_AVBackend`:
pixel formats, ``fflags +bitexact``, libx264 without macroblock tree), and the
release of PyAV's per-thread swscale state after each file.  Only
:mod:`chaosynth.io.video_read` and :mod:`chaosynth.io.video_write` use it.
"""

from __future__ import annotations

import os
from fractions import Fraction
from pathlib import Path
from typing import Iterator

import numpy as np

from chaosynth.errors import InputError

#: Frame rate of a stream (or PNG folder) whose metadata gives none.
DEFAULT_FPS = 25.0

_GRAY_FORMATS = {"gray", "ya8", "monow", "monob", "ya16be", "ya16le"}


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


# --------------------------------------------------------------------------- decoding


#: A stream one frame shorter than its header is read with a note when at least this many frames
#: decode (below, as truncated).  Clips trimmed from a longer H.264 stream can end in a B-frame
#: whose reference was cut away: the shared HD flame clip has 117 packets and 116 decodable frames,
#: and refusing it refused a clip every player shows.
MIN_FRAMES_FOR_LOST_LAST = 10


class _AVSource:
    """A container opened with PyAV; yields decoded frames as arrays."""

    def __init__(self, path: Path):
        import av

        self.path = path
        self.notes: list[str] = []  # what a reader should tell its user (e.g. a final frame that does not decode)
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
            short = expected - (0.75 * period + 0.001 * expected) - got  # > 0: frames missing at the end
            if short > period or (short > 0 and n < MIN_FRAMES_FOR_LOST_LAST):
                raise InputError(
                    f"{path}: truncated or damaged: decoded {n} frames covering {got:.2f} s "
                    f"of the {expected:.2f} s the header announces"
                )
            if short > 0:  # one frame short: a last frame that does not decode
                self.notes.append(
                    f"{path.name}: its last frame does not decode ({n} frames read, {got:.2f} s of the "
                    f"{expected:.2f} s the header announces); the {n} are used"
                )


# --------------------------------------------------------------------------- encoding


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
