"""Every quality figure of chaosynth (numpy, plus scikit-image for SSIM and CIELAB).

Videos are uint8, integer or float arrays [shape=(T, H, W)] or [shape=(T, H, W, C)]
on the 0-255 scale; a 3-D array is one channel.  Large clips are processed in
chunks of frames converted to float64 one at a time, so a 250-frame 352x288 RGB
clip never needs a full float64 copy.

Three families of figures, one idea per module:

* **Pixel agreement** against a known truth (short horizons only),
  :mod:`~chaosynth.metrics.agreement`: :func:`mse`, :func:`psnr`, :func:`ssim`,
  :func:`horizon_errors`, :func:`per_frame_errors`, :func:`valid_prediction_time`.
  For stochastic content the MSE-optimal long-range forecast is the mean frame,
  so these say nothing past a few frames.
* **Statistics of long syntheses**, compared with the source:
  :func:`saturation_excess`, :func:`windowed_std_ratio`, :func:`windowed_mean_drift`
  (:mod:`~chaosynth.metrics.variability`), :func:`seam_ratio` /
  :func:`seam_ratio_change` (:mod:`~chaosynth.metrics.seams`), :func:`frame_jumps` /
  :func:`jump_excess` (:mod:`~chaosynth.metrics.jumps`), :func:`near_copies`
  (:mod:`~chaosynth.metrics.copies`), :func:`spectrum_distance`,
  :func:`histogram_distance` (with :func:`self_reference` for the
  source-against-itself scale, :mod:`~chaosynth.metrics.distributions`), gathered by
  :func:`texture_report` (:mod:`~chaosynth.metrics.report`).
* **Appearance** of the synthesized frames against the source's
  (:mod:`~chaosynth.metrics.appearance`): :func:`grain`, :func:`seam_score`,
  :func:`structure_ratio`, :func:`off_palette`, and straight edges in single frames
  (:func:`straight_edges`, :mod:`~chaosynth.metrics.edges`), gathered by
  :func:`appearance_report`.

Acceptance bands used by callers (from the project's evaluation notes):
windowed std ratio within 0.7-1.3, mean drift <= 0.25 source sigma, seam ratio
change within +-0.15; appearance (issue #11): grain 0.9-1.1, seam score <= 1.2,
structure ratio >= 0.9, off-palette share <= 0.5%.
"""

from __future__ import annotations

from chaosynth.metrics._common import (
    _CHUNK_ELEMS,
    _array,
    _chunk,
    _diffable,
    _f64,
    _frame_means,
    _mean_and_var_maps,
    _mean_temporal_std,
    _ratio,
    _same_frame_shape,
    _video,
    _windows,
)
from chaosynth.metrics.agreement import (
    _pair,
    _per_frame_mse,
    _per_frame_ssim,
    _psnr_from_mse,
    _truth_sigma,
    horizon_errors,
    mse,
    per_frame_errors,
    psnr,
    ssim,
    valid_prediction_time,
)
from chaosynth.metrics.appearance import appearance_report, grain, off_palette, seam_score, structure_ratio
from chaosynth.metrics.copies import _coarse, _frame_mse, _nearest_exact, _sq_distances, near_copies
from chaosynth.metrics.distributions import (
    _histograms,
    _log_shape,
    _mean_psd,
    _pixel_subset,
    histogram_distance,
    self_reference,
    spectrum_distance,
)
from chaosynth.metrics.edges import straight_edges
from chaosynth.metrics.jumps import frame_jumps, jump_excess
from chaosynth.metrics.report import _borders_arg, texture_report
from chaosynth.metrics.seams import _border_list, _seam_sums, grid_borders, seam_ratio, seam_ratio_change
from chaosynth.metrics.variability import (
    _saturated_fraction,
    saturation_excess,
    temporal_sigma,
    windowed_mean_drift,
    windowed_std_ratio,
)

__all__ = [
    "appearance_report",
    "frame_jumps",
    "grain",
    "grid_borders",
    "histogram_distance",
    "horizon_errors",
    "jump_excess",
    "mse",
    "near_copies",
    "off_palette",
    "per_frame_errors",
    "psnr",
    "saturation_excess",
    "seam_ratio",
    "seam_ratio_change",
    "seam_score",
    "straight_edges",
    "self_reference",
    "spectrum_distance",
    "ssim",
    "structure_ratio",
    "temporal_sigma",
    "texture_report",
    "valid_prediction_time",
    "windowed_mean_drift",
    "windowed_std_ratio",
]
