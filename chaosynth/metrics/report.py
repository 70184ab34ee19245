"""texture_report: every long-synthesis figure for an output that starts with its source."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.jsonsafe import jsonable
from chaosynth.metrics._common import _ratio, _same_frame_shape, _video
from chaosynth.metrics.copies import near_copies
from chaosynth.metrics.distributions import histogram_distance, self_reference, spectrum_distance
from chaosynth.metrics.jumps import jump_excess
from chaosynth.metrics.seams import seam_ratio
from chaosynth.metrics.variability import saturation_excess, windowed_mean_drift, windowed_std_ratio
from chaosynth.validation import positive_int

__all__ = ["texture_report"]


def _borders_arg(patch_borders):
    if patch_borders is None:
        return None
    if isinstance(patch_borders, dict):
        return dict(patch_borders)
    try:
        xs, ys = patch_borders
    except (TypeError, ValueError):
        raise ParameterError(
            f"patch_borders: expected (xs, ys), or a dict of seam_ratio arguments (xs/ys or patch/stride/offset), got {patch_borders!r}"
        ) from None
    return {"xs": xs, "ys": ys}


def texture_report(
    source: ArrayLike,
    synth_full: ArrayLike,
    *,
    n_source: int,
    patch_borders: tuple[Sequence[int], Sequence[int]] | Mapping[str, Any] | None = None,
    window: int | None = None,
    near_copy_threshold: float | None = None,
) -> dict:
    """All long-synthesis figures for an output that starts with the source.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
        The input clip (at least 4 frames).
    synth_full : np.ndarray [shape=(T_full, H, W[, C])]
        The output: ``synth_full[:n_source]`` is (a copy of) the source and
        ``synth_full[n_source:]`` the synthesized continuation.
    n_source : int
        Where the synthesized part starts.
    patch_borders : (xs, ys) or dict or None
        Patch-grid border lines (see :func:`seam_ratio`); a dict may hold
        ``patch``/``stride``/``offset`` instead.  Without it no seam figures.
    window : int or None
        Window for the std ratio and mean drift; default
        ``max(2, min(50, T // 2, T_synth))``.
    near_copy_threshold : float or None
        See :func:`near_copies`.

    Returns
    -------
    dict
        JSON-ready (plain ints/floats/lists; non-finite values as None):
        ``n_source``, ``n_synth``, ``window``, ``saturation_excess``,
        ``std_ratios``, ``std_ratio_min``, ``std_ratio_max``, ``mean_drifts``,
        ``mean_drift_max``, ``jump_threshold``, ``jump_count``,
        ``jump_expected_count``, ``jump_count_above_max``, ``jump_max_ratio``
        (jumps over ``synth_full[n_source-1:]``, so the source-to-synthesis
        transition counts), ``near_copy_fraction``, ``near_copy_longest_run``,
        ``near_copy_threshold``, ``spectrum_distance``, ``spectrum_self``,
        ``spectrum_ratio``, ``histogram_distance``, ``histogram_self``,
        ``histogram_ratio`` (ratios: distance over the source-halves distance),
        and with ``patch_borders`` ``seam_ratio_source``, ``seam_ratio_synth``,
        ``seam_ratio_change``.
    """
    s = _video(source, "source", min_frames=4)
    full = _video(synth_full, "synth_full", min_frames=2)
    _same_frame_shape(s, full, "source", "synth_full")
    n0 = positive_int(n_source, "n_source")
    if n0 >= full.shape[0] - 1:
        raise ParameterError(
            f"n_source: {n0} leaves fewer than 2 synthesized frames in synth_full of shape {full.shape}"
        )
    y = full[n0:]
    ts, ty = s.shape[0], y.shape[0]
    if window is None:
        window = max(2, min(50, ts // 2, ty))
    window = positive_int(window, "window", minimum=2)

    ratios = windowed_std_ratio(s, y, window)
    drifts = windowed_mean_drift(s, y, window)
    jumps = jump_excess(s, full[n0 - 1 :])
    copies = near_copies(s, y, near_copy_threshold)
    nper = max(4, min(32, ts // 2, ty))
    spec = spectrum_distance(s, y, nperseg=nper)
    spec_self = self_reference(s, spectrum_distance, nperseg=nper)
    hist = histogram_distance(s, y)
    hist_self = self_reference(s, histogram_distance)
    report = {
        "n_source": ts,
        "n_synth": ty,
        "window": window,
        "saturation_excess": saturation_excess(s, y),
        "std_ratios": ratios,
        "std_ratio_min": float(ratios.min()),
        "std_ratio_max": float(ratios.max()),
        "mean_drifts": drifts,
        "mean_drift_max": float(drifts.max()),
        "jump_threshold": jumps["threshold"],
        "jump_count": jumps["count"],
        "jump_expected_count": jumps["expected_count"],
        "jump_count_above_max": jumps["count_above_max"],
        "jump_max_ratio": jumps["max_ratio"],
        "near_copy_fraction": copies["fraction"],
        "near_copy_longest_run": copies["longest_run"],
        "near_copy_threshold": copies["threshold"],
        "spectrum_distance": spec,
        "spectrum_self": spec_self,
        "spectrum_ratio": _ratio(spec, spec_self),
        "histogram_distance": hist,
        "histogram_self": hist_self,
        "histogram_ratio": _ratio(hist, hist_self),
    }
    borders = _borders_arg(patch_borders)
    if borders is not None:
        r_src = seam_ratio(s, **borders)
        r_syn = seam_ratio(y, **borders)
        report["seam_ratio_source"] = r_src
        report["seam_ratio_synth"] = r_syn
        report["seam_ratio_change"] = r_syn / r_src - 1.0
    return jsonable(report)
