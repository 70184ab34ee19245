"""The junction: the first synthesized frames forecast from the last source frames.

The coherent renderer (:mod:`chaosynth.texture.coherent`) shows source
moments.  At the clip's end the last frame has no successor, so every patch
changes moment at once: the first synthesized frame is another moment, never
the real next frame (held-out MSE at one step above persistence on every
64x64 clip).  Here the first frames continue the last ones instead, then hand
over to the renderer's moments:

* **forecast** (:class:`LocalModel`) — the increment of every pixel,
  ``x[t+1] - x[t]``, predicted from its delay vector: its 3x3 neighbourhood
  in the last two frames, by least squares over the clip's pixels and moments
  (a deterministic sample), one model per colour channel.  Forecasting is a
  few 3x3 filters per frame.
* **junction frames** (:func:`junction`) — the forecast's low frequencies
  (what it can predict), shown at the last frame's contrast, plus the last
  frame's own detail (the forecast blurs what it cannot predict).  A
  forecast that has lost half the last frame's contrast at its first step
  (motion too fast for a 3x3 neighbourhood: the HD flame crop) is not used.
* **hand-over** — the first ``hold`` output frames are the junction frames;
  over ``handover`` more the output goes over to the renderer's frame, whose
  moments meanwhile are chosen to agree with them (:func:`forecast_mismatch`
  in the renderer's cost), so the two blended images are alike; every
  junction frame's gradient is brought from the last frame's to the clip's
  mean (:func:`gradient_targets`, :func:`match_gradient`), so a blend does not
  soften it and an untypical last frame does not set the grain.

Measured (BENCHMARKS.md, "Texture appearance", the junction): a
Nadaraya-Watson average of the successors' increments of whole-frame
neighbours (PCA state, the clip's lag and dimension) never beat persistence
on the five 64x64 clips; per-pixel kernel neighbours of the same delay
vectors were 10-50x slower and worse than the least-squares fit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chaosynth.errors import ParameterError

__all__ = [
    "Junction",
    "LocalModel",
    "junction",
    "fit_local_model",
    "forecast_frames",
    "forecast_mismatch",
    "gradient",
    "gradient_targets",
    "handover_weights",
    "match_gradient",
]

#: Neighbourhood radius, delay vector length and lag of the increment model (measured: BENCHMARKS.md).
RADIUS = 1
DIM = 2
LAG = 1
MAX_SAMPLES = 200_000
BAND = 1.5  # sigma (pixels) below which a junction frame takes the forecast, above it the last frame
REACH = 2  # junction frames over which the gradient goes from the last frame's to the clip's mean
RESTORE_CAP = 2.0  # at most this gain on the forecast's low-frequency contrast
MIN_KEEP = 0.5  # a forecast keeping less of the last frame's contrast at its first step is not used
RIDGE = 1e-3
GRAIN_BAND = 0.08  # the first junction frame's gradient is within this share of the clip's mean


@dataclass(frozen=True)
class LocalModel:
    """Least-squares increment model on delay-embedded pixel neighbourhoods.

    Attributes
    ----------
    kernels : np.ndarray [shape=(C, dim, 2 r + 1, 2 r + 1)] float32
        Weights of the neighbourhood in frames t, t - lag, ..., per channel.
    bias : np.ndarray [shape=(C,)]
    radius, dim, lag : int
    residual : float
        Mean squared one-step error of the fit on its own samples (grey levels squared).
    """

    kernels: np.ndarray
    bias: np.ndarray
    radius: int
    dim: int
    lag: int
    residual: float = 0.0

    def step(self, history: list[np.ndarray]) -> np.ndarray:
        """The next frame (float32, clipped to 0..255) after ``history`` (float32 (H, W, C) frames)."""
        import cv2

        x = history[-1]
        inc = np.broadcast_to(np.asarray(self.bias, np.float32), x.shape).copy()
        for j in range(self.dim):
            f = history[-1 - j * self.lag]
            for c in range(x.shape[-1]):
                inc[..., c] += cv2.filter2D(
                    np.ascontiguousarray(f[..., c]), cv2.CV_32F, self.kernels[c, j], borderType=cv2.BORDER_REPLICATE
                )
        return np.clip(x + inc, 0.0, 255.0)


def fit_local_model(
    frames: np.ndarray,
    *,
    end: int | None = None,
    radius: int = RADIUS,
    dim: int = DIM,
    lag: int = LAG,
    max_samples: int = MAX_SAMPLES,
    ridge: float = RIDGE,
) -> LocalModel:
    """Fit :class:`LocalModel` on ``frames[: end + 1]`` (default all), each colour channel on its own.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)]
    end : int, optional
        Last frame the model may see (its increments up to ``end``).
    radius, dim, lag : int
    max_samples : int
        Pixels x moments the least squares uses at most per channel: an
        evenly strided sample of positions, the same for every call.
    ridge : float
        Tikhonov weight (towards persistence), relative to the features' mean variance.

    Returns
    -------
    LocalModel
        Zero increments (persistence) when the clip is too short for one
        delay vector with a successor.
    """
    for name, v in (("radius", radius), ("dim", dim), ("lag", lag), ("max_samples", max_samples)):
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < (0 if name == "radius" else 1):
            raise ParameterError(f"{name}: expected an integer >= {0 if name == 'radius' else 1}, got {v!r}")
    t_all, h, w, c = frames.shape
    end = t_all - 1 if end is None else int(end)
    side = 2 * radius + 1
    span = (dim - 1) * lag
    moments = np.arange(span, end)  # t with a delay vector and a successor t + 1 <= end
    n_feat = dim * side * side
    if moments.size == 0:
        return LocalModel(np.zeros((c, dim, side, side), np.float32), np.zeros(c), radius, dim, lag)
    # an even sample of positions (y, x) and moments, strided so that at most max_samples rows are used
    per = max(1, max_samples // max(1, moments.size))
    stride = max(1, int(np.ceil(np.sqrt(h * w / per))))
    ys = np.arange(radius, h - radius, stride) if h > 2 * radius else np.array([h // 2])
    xs = np.arange(radius, w - radius, stride) if w > 2 * radius else np.array([w // 2])
    offs = [(dy, dx) for dy in range(-radius, radius + 1) for dx in range(-radius, radius + 1)]
    ata = np.zeros((c, n_feat + 1, n_feat + 1))
    aty = np.zeros((c, n_feat + 1))
    yty, rows = np.zeros(c), 0
    yy, xx = np.meshgrid(ys, xs, indexing="ij")
    # every frame's values at every offset of the sampled positions, gathered once: (T, n, C, side^2)
    at = np.stack([frames[:, np.clip(yy + dy, 0, h - 1), np.clip(xx + dx, 0, w - 1)] for dy, dx in offs], axis=-1)
    at = at.reshape(t_all, -1, c, len(offs)).astype(np.float64)
    ones = np.ones(at.shape[1:3] + (1,))
    for t in moments:
        a = np.concatenate([at[t - j * lag] for j in range(dim)] + [ones], axis=2)  # (n, C, F + 1), delay-major
        y = (frames[t + 1, yy, xx].astype(np.float64) - frames[t, yy, xx]).reshape(-1, c)
        ac = np.ascontiguousarray(a.transpose(1, 0, 2))  # (C, n, F + 1)
        ata += ac.transpose(0, 2, 1) @ ac
        aty += np.einsum("ncf,nc->cf", a, y)
        yty += (y * y).sum(axis=0)
        rows += y.shape[0]
    kernels = np.zeros((c, dim, side, side), np.float32)
    bias = np.zeros(c)
    res = 0.0
    diag = np.arange(n_feat)
    for ch in range(c):
        m = ata[ch]
        # Tikhonov weight relative to the features' variance (not their mean square, which the mean level dominates)
        mean = m[-1, :-1] / rows
        lam = ridge * max(1e-6, float(np.mean(np.diag(m)[:-1] / rows - mean**2))) * rows
        m[diag, diag] += lam
        coef = np.linalg.solve(m, aty[ch])
        m[diag, diag] -= lam
        res += max(0.0, float(yty[ch] - 2 * coef @ aty[ch] + coef @ m @ coef)) / rows
        kernels[ch] = coef[:-1].reshape(dim, side, side)
        bias[ch] = coef[-1]
    return LocalModel(kernels, bias, radius, dim, lag, res / c)


def forecast_frames(frames: np.ndarray, start: int, n: int, model: LocalModel | None = None) -> np.ndarray:
    """``n`` frames after ``frames[start]``, each the previous one plus the predicted increment.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)]
    start : int
        The frame the forecast follows; the model is fitted on frames up to it.
    n : int
    model : LocalModel, optional

    Returns
    -------
    np.ndarray [shape=(n, H, W, C)] float32, within 0..255
    """
    return _forecast(frames, start, n, model or fit_local_model(frames, end=start))


def _forecast(frames: np.ndarray, start: int, n: int, model: LocalModel) -> np.ndarray:
    need = (model.dim - 1) * model.lag
    history = [frames[max(0, start - i)].astype(np.float32) for i in range(need, -1, -1)]
    out = np.empty((n,) + frames.shape[1:], np.float32)
    for k in range(n):
        history.append(model.step(history))
        history = history[-(need + 1) :]
        out[k] = history[-1]
    return out


@dataclass
class Junction:
    """The junction frames and how the output is handed over from them.

    Built by :func:`junction`; :meth:`blend` turns the renderer's frame ``k``
    into the output frame ``k`` (for ``k < len(junction)``).
    """

    forecast: np.ndarray  # (n, H, W, C) float32
    weights: np.ndarray  # (n,) weight of the forecast per frame
    targets: np.ndarray  # (n,) gradient of each output frame

    def __len__(self) -> int:
        return int(self.forecast.shape[0])

    def blend(self, k: int, canvas: np.ndarray) -> np.ndarray:
        """Output frame ``k``: the forecast blended with the renderer's ``canvas``.

        The forecast and ``canvas`` (float32 (H, W, C)) are mixed by
        :attr:`weights`, the detail then brought to :attr:`targets`
        (:func:`match_gradient`).
        """
        w = float(self.weights[k])
        return match_gradient(w * self.forecast[k] + (1 - w) * canvas, float(self.targets[k]))


def junction(
    frames: np.ndarray,
    start: int,
    hold: int,
    handover: int,
    *,
    band: float = BAND,
    reach: int = REACH,
    restore_cap: float = RESTORE_CAP,
    min_keep: float = MIN_KEEP,
) -> Junction:
    """The junction frames after ``start`` and their hand-over schedule.

    Junction frame k = the low frequencies (Gaussian, sigma ``band``) of the
    increment forecast k + 1 steps ahead (:func:`forecast_frames`, the model
    fitted on the frames up to ``start``), their spread about the frame's
    mean scaled back to the last frame's (at most ``restore_cap`` x), + the
    high frequencies of the last frame.  The forecast is a conditional mean:
    what it cannot predict it blurs into haze, and iterating a 3x3 fit grows
    a fine cross-hatch (HD flame crop: gradient 7.6x the clip's at the 5th
    step); its low frequencies carry the motion that can be predicted, the
    last frame's detail is real.  The forecast's weight is the hand-over
    schedule (:func:`handover_weights`) times the share of the last frame's
    low-frequency contrast the forecast has kept (never rising again); 0
    throughout when that share is below ``min_keep`` at the first step.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)] uint8
    start : int
        The last frame before the junction.
    hold, handover : int
    band, reach, restore_cap, min_keep
        See the module's constants.

    Returns
    -------
    Junction
    """
    import cv2

    n = int(hold) + int(handover)
    band = float(band)
    fc = forecast_frames(frames, start, n)
    keep = np.ones(n)
    if band > 0 and n:

        def low(f: np.ndarray) -> np.ndarray:
            return cv2.GaussianBlur(f, (0, 0), band, borderType=cv2.BORDER_REPLICATE).reshape(f.shape)

        last = frames[start].astype(np.float32)
        detail = last - low(last)
        spread_c = low(last).std(axis=(0, 1))
        spread = max(1e-6, float(spread_c.mean()))
        for k in range(n):
            lf = low(fc[k])
            # a forecast that has lost the last frame's contrast has regressed to the mean: hand over sooner
            sd = lf.std(axis=(0, 1))
            keep[k] = min(1.0, float(sd.mean()) / spread)
            # what it keeps is shown at the last frame's contrast (no haze)
            mu = lf.mean(axis=(0, 1))
            lf = mu + (lf - mu) * np.minimum(restore_cap, spread_c / np.maximum(sd, 1e-6))
            fc[k] = np.clip(lf + detail, 0.0, 255.0)
    keep = np.minimum.accumulate(keep)
    if n and keep[0] < min_keep:  # no skill from the first step (fast motion beyond the 3x3 model): no forecast
        keep[:] = 0.0
    weights = (handover_weights(n, hold, handover) * keep).astype(np.float32)
    return Junction(fc, weights, gradient_targets(frames, start, n, reach))


def handover_weights(n: int, hold: int, handover: int) -> np.ndarray:
    """Weight of the forecast in output frames 0..n-1.

    1 for the first ``hold`` frames, then falling linearly over ``handover``
    frames (``handover / (handover + 1)``, ..., ``1 / (handover + 1)``), then 0.

    >>> handover_weights(6, 1, 3).tolist()
    [1.0, 0.75, 0.5, 0.25, 0.0, 0.0]
    """
    k = np.arange(n)
    w = np.where(k < hold, 1.0, (handover - (k - hold)) / (handover + 1.0))
    return np.clip(w, 0.0, 1.0).astype(np.float32)


def forecast_mismatch(
    src: np.ndarray, cand: np.ndarray, box: tuple[int, int, int, int], target: np.ndarray
) -> np.ndarray:
    """Mean squared difference of each candidate moment's patch with the forecast, on every other pixel.

    Parameters
    ----------
    src : np.ndarray [shape=(T, H, W, C)] uint8
    cand : np.ndarray [shape=(n,)] int
        Candidate source moments.
    box : (y0, y1, x0, x1)
    target : np.ndarray [shape=(H, W, C)] float32
        The forecast frame.

    Returns
    -------
    np.ndarray [shape=(n,)] float
    """
    y0, y1, x0, x1 = box
    cpx = src[cand, y0:y1:2, x0:x1:2].astype(np.float32)
    return ((cpx - target[None, y0:y1:2, x0:x1:2]) ** 2).mean(axis=(1, 2, 3))


def gradient(frame: np.ndarray) -> float:
    """Mean |dx| + mean |dy| of a frame (H, W, C), over pixels and channels (the grain figure's gradient)."""
    f = frame.astype(np.float32, copy=False)
    return float(np.abs(np.diff(f, axis=1)).mean() + np.abs(np.diff(f, axis=0)).mean())


def gradient_targets(frames: np.ndarray, start: int, n: int, reach: int = REACH) -> np.ndarray:
    """Gradient each of ``n`` junction frames is brought to: from ``frames[start]``'s to the clip's mean.

    Linear in the frame index, reaching the mean (over at most 25 evenly
    spread frames) at junction frame ``reach - 1`` and staying there, so an
    untypical last frame (the HD flame crop's: half the clip's mean
    gradient) does not set the grain of the continuation, and it does not
    change at once either.  The start is the last frame's gradient brought
    within :data:`GRAIN_BAND` of the mean: the flame 320x180's last frame
    has 1.27x the clip's mean gradient and the boiling-water crop's 0.78x,
    so half-way there the first frame's grain was 1.15 and 0.89; from the
    band's edge the step at the junction (0.19 and 0.14 of the mean) stays
    below the largest frame-to-frame change of grain in those clips (99th
    percentile 0.23 and 0.17).
    """
    t = frames.shape[0]
    ref = float(np.mean([gradient(f) for f in frames[:: max(1, -(-t // 25))]]))
    last = float(np.clip(gradient(frames[start]), (1 - GRAIN_BAND) * ref, (1 + GRAIN_BAND) * ref))
    reach = max(1, int(reach))
    return (last + (ref - last) * np.minimum(1.0, np.arange(1, n + 1) / float(reach))).astype(np.float64)


def match_gradient(
    frame: np.ndarray, target: float, *, sigma: float = 1.0, iters: int = 14, widen: int = 3
) -> np.ndarray:
    """``frame`` with its detail (frame - Gaussian blur) scaled so that its gradient is ``target``.

    The scale is found by bisection in [-1, 8] (-1: the blurred frame); the
    result is clipped to 0..255.  A forecast is a conditional mean: it loses
    the detail nobody can predict (grain of a 64x64 waterfall's first forecast
    frame 0.58), and a blend of two moments loses some more; this restores
    the detail the frame has, at the strength the texture has.  Where even the
    blurred frame is sharper than ``target``, the blur is widened (sigma
    doubled, up to ``widen`` times): a junction frame of sharp moments on the
    HD flame crop kept 1.21x the clip's mean gradient at sigma 1 (the
    source's own frames range 0.67-1.34x, 5th-95th percentile), and in
    strips of the frame's height 1.15x at sigma 4 (seed 2; 0.93 at sigma 8).
    """
    import cv2

    f = frame.astype(np.float32, copy=False)
    if target <= 0:
        return f
    s = float(sigma)
    for attempt in range(int(widen) + 1):
        blur = cv2.GaussianBlur(f, (0, 0), s, borderType=cv2.BORDER_REPLICATE).reshape(f.shape)
        d = f - blur
        lo, hi = -1.0, 8.0
        for _ in range(iters):
            m = 0.5 * (lo + hi)
            if gradient(np.clip(f + m * d, 0.0, 255.0)) < target:
                lo = m
            else:
                hi = m
        if lo > -1.0 or attempt == int(widen):  # reached within this blur (or no wider one is left)
            break
        s *= 2.0
    return np.clip(f + 0.5 * (lo + hi) * d, 0.0, 255.0)
