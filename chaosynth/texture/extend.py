"""What ``chaosynth batch`` computes for one clip (pure: frames in, new frames and their summary out).

:func:`extend_clip` continues a clip from its last frame to a multiple of its
length with :func:`chaosynth.texture.pipeline.synthesize_texture`; the command
(:mod:`chaosynth.cli.batch`) reads each clip, calls it, writes the clip followed
by the new frames and prints one line.
"""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Callable
from typing import Any

import numpy as np

from chaosynth.errors import InputError
from chaosynth.params import PredictParams
from chaosynth.presets import TEXTURE_MIN_FRAMES, TEXTURE_PARAMS

__all__ = ["extend_clip", "frames_for_factor"]


def frames_for_factor(n_frames: int, factor: float) -> int:
    """Length of a clip of ``n_frames`` extended to ``factor`` times its length (rounded, never shorter).

    Examples
    --------
    >>> frames_for_factor(68, 1.5), frames_for_factor(10, 1.01)
    (102, 10)
    """
    return max(n_frames, int(round(factor * n_frames)))


def extend_clip(
    frames: np.ndarray,
    factor: float,
    *,
    name: str = "clip",
    params: PredictParams | None = None,
    patch: int | None = None,
    overlap: int | None = None,
    jobs: int | None = None,
    executor: cf.Executor | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    on_stage: Callable[[str], None] | None = None,
) -> tuple[np.ndarray, dict[str, Any]]:
    """Continue ``frames`` from its last frame to :func:`frames_for_factor` frames in all.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)] uint8
        The clip, at least :data:`chaosynth.presets.TEXTURE_MIN_FRAMES` frames.
    factor : float
        Length of the result as a multiple of the clip's.
    name : str
        The clip's name in error messages.
    params : PredictParams, optional
        Default :data:`chaosynth.presets.TEXTURE_PARAMS`.
    patch, overlap, executor, on_progress, on_stage
        As for :func:`chaosynth.texture.pipeline.synthesize_texture`.
    jobs : int, optional
        Workers of ``executor``, for the memory check
        (:func:`chaosynth.resources.check_texture_memory`).

    Returns
    -------
    new : np.ndarray [shape=(n_new, H, W, C)] uint8
        The new frames only.
    summary : dict
        ``input_frames``, ``output_frames``, ``synthesized_frames``, ``size``
        (height, width, channels) and the statistics of ``synthesize_texture``
        (without ``border_lines``).

    Raises
    ------
    InputError
        A clip too short for the embedding.
    ChaosynthError
        From the memory check or the synthesis.

    Examples
    --------
    >>> import numpy as np
    >>> from chaosynth.params import PredictParams
    >>> clip = np.random.default_rng(0).integers(0, 255, (12, 16, 16, 1), dtype=np.uint8)
    >>> new, summary = extend_clip(clip, 1.5, params=PredictParams(method="last"))
    >>> new.shape, summary["output_frames"], summary["synthesized_frames"], summary["size"]
    ((6, 16, 16, 1), 18, 6, [16, 16, 1])
    >>> bool((new == clip[-1]).all())
    True
    """
    from chaosynth.resources import check_texture_memory
    from chaosynth.texture.pipeline import synthesize_texture

    t = frames.shape[0]
    if t < TEXTURE_MIN_FRAMES:
        raise InputError(f"{name}: {t} frames are too short for the embedding; give at least {TEXTURE_MIN_FRAMES}")
    total = frames_for_factor(t, factor)
    n_new = total - t
    params = TEXTURE_PARAMS if params is None else params
    # the option named is the batch command's (the only caller that gives a factor)
    check_texture_memory(
        frames.shape, n_new, patch=patch, jobs=jobs, method=params.method, option=f"--frames-factor {factor:g}"
    )
    new, stats = synthesize_texture(
        frames,
        n_new,
        params=params,
        patch=patch,
        overlap=overlap,
        start=t - 1,
        executor=executor,
        on_progress=on_progress,
        on_stage=on_stage,
    )
    stats.pop("border_lines", None)
    _, h, w, c = frames.shape
    return new, {"input_frames": t, "output_frames": total, "synthesized_frames": n_new, "size": [h, w, c], **stats}
