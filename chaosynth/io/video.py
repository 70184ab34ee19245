"""Read and write video clips as uint8 arrays, with no system ffmpeg.

The reader (:mod:`chaosynth.io.video_read`: PyAV frame by frame, or a folder of
PNG frames) and the writer (:mod:`chaosynth.io.video_write`: FFV1, H.264, GIF
or PNGs by extension, byte-deterministic, atomic) live in their own modules,
with the PyAV container and codec details they share in
:mod:`chaosynth.io._pyav`.  This module keeps every name it has always had.
"""

from __future__ import annotations

from chaosynth.io._pyav import (
    _GRAY_FORMATS as _GRAY_FORMATS,
    DEFAULT_FPS as DEFAULT_FPS,
    _AVBackend as _AVBackend,
    _AVSource as _AVSource,
    _fps_of as _fps_of,
    _is_gray_format as _is_gray_format,
    _name as _name,
    _release_av_thread_state as _release_av_thread_state,
    _short as _short,
)
from chaosynth.io.video_read import (
    _PNG_SUFFIXES as _PNG_SUFFIXES,
    Clip,
    VideoInfo,
    _check_size as _check_size,
    _natural_key as _natural_key,
    _open_source as _open_source,
    _PNGSource as _PNGSource,
    _rgb_to_gray as _rgb_to_gray,
    iter_video_frames,
    probe_video,
    read_video,
)
from chaosynth.io.video_write import (
    SUPPORTED_OUTPUTS,
    VideoWriter,
    _frame_to_uint8 as _frame_to_uint8,
    _GIFBackend as _GIFBackend,
    _output_kind as _output_kind,
    _PNGBackend as _PNGBackend,
    output_kind,
    write_video,
)

# The private names above (``X as X``) are kept for code that imported them from here.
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
