"""Time-aligned multivariate delay embedding (paper eq. 2-3, Cao-Mees-Judd) and its inverse.

Layout.  Channel i with delay ``tau_i`` and dimension ``d_i`` spans
``s_i = tau_i (d_i - 1)`` samples.  Row r of the embedding is the state at time
``t = S + r`` where ``S = max_i s_i``; channel i contributes the block

    [x_i(t - (d_i - 1) tau_i), ..., x_i(t - tau_i), x_i(t)]

(oldest first, as in the paper's ``[x_t, x_{t+tau}, ...]`` read backwards).
Aligning every block on its *newest* sample makes each row one state at one
time step, whatever the spans: row r+1 is exactly one step after row r, and a
predicted row yields exactly one new sample of every channel (the last entry of
each block).  With the paper's forward indexing and unequal spans, the blocks of
one row would belong to different times.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.validation import as_series


@dataclass(frozen=True)
class DelayLayout:
    """Column layout of a multivariate delay matrix.

    Attributes
    ----------
    lags, dims : np.ndarray [shape=(C,)] of int
        Per-channel delay tau_i >= 1 and dimension d_i >= 1.
    """

    lags: np.ndarray
    dims: np.ndarray

    def __post_init__(self) -> None:
        lags = np.atleast_1d(np.asarray(self.lags, dtype=np.int64))
        dims = np.atleast_1d(np.asarray(self.dims, dtype=np.int64))
        if lags.shape != dims.shape or lags.ndim != 1:
            raise ParameterError(f"lags/dims: need equal 1-D shapes, got {lags.shape} and {dims.shape}")
        if (lags < 1).any() or (dims < 1).any():
            raise ParameterError("lags/dims: every lag and dimension must be >= 1")
        object.__setattr__(self, "lags", lags)
        object.__setattr__(self, "dims", dims)

    @property
    def n_channels(self) -> int:
        """Number of channels ``C``."""
        return int(self.lags.size)

    @property
    def spans(self) -> np.ndarray:
        """``tau_i (d_i - 1)`` per channel."""
        spans: np.ndarray = self.lags * (self.dims - 1)
        return spans

    @property
    def span(self) -> int:
        """``S``: rows start at time S."""
        return int(self.spans.max())

    @property
    def width(self) -> int:
        """Number of columns, ``sum_i d_i``."""
        return int(self.dims.sum())

    @property
    def column_channel(self) -> np.ndarray:
        """Channel of every column, [shape=(width,)]."""
        return np.repeat(np.arange(self.n_channels), self.dims)

    @property
    def column_offset(self) -> np.ndarray:
        """Time offset (<= 0) of every column relative to the row's time."""
        offs = [-(self.lags[i] * np.arange(self.dims[i] - 1, -1, -1)) for i in range(self.n_channels)]
        return np.concatenate(offs).astype(np.int64)

    @property
    def newest_columns(self) -> np.ndarray:
        """Column holding x_i(t) for every channel, [shape=(C,)]."""
        return np.cumsum(self.dims) - 1

    @property
    def block_starts(self) -> np.ndarray:
        """First column of every channel's block, [shape=(C,)]."""
        return np.concatenate([[0], np.cumsum(self.dims)[:-1]]).astype(np.int64)

    def n_rows(self, n_samples: int) -> int:
        """Number of delay vectors (rows) from ``n_samples`` samples: ``n_samples - S``."""
        return int(n_samples) - self.span


@dataclass(frozen=True)
class CapReport:
    """What :func:`cap_layout` changed."""

    max_span: int
    n_capped: int
    original_span: int


def cap_layout(
    layout: DelayLayout, n_samples: int, *, min_rows: int | None = None, max_span_fraction: float = 0.34
) -> tuple[DelayLayout, CapReport]:
    """Shorten spans so that enough rows remain for a short input.

    The span S is capped at ``floor(max_span_fraction * T)`` (and so that at
    least ``min_rows`` rows remain).  A channel whose span exceeds the cap first
    has its delay reduced (keeping its dimension, which unfolds the attractor),
    down to 1, and only then its dimension.

    Returns
    -------
    layout : DelayLayout
    report : CapReport
        ``n_capped`` counts the channels that were changed.
    """
    t = int(n_samples)
    cap = int(np.floor(max_span_fraction * t))
    if min_rows is not None:
        cap = min(cap, t - int(min_rows))
    cap = max(cap, 0)
    lags = layout.lags.copy()
    dims = layout.dims.copy()
    over = layout.spans > cap
    if over.any():
        d1 = np.maximum(dims[over] - 1, 1)
        new_lag = np.maximum(cap // d1, 1)
        lags[over] = np.minimum(lags[over], new_lag)
        still = lags * (dims - 1) > cap
        dims[still] = cap // lags[still] + 1
    new = DelayLayout(lags, dims)
    return new, CapReport(max_span=cap, n_capped=int(over.sum()), original_span=layout.span)


def embed(x: ArrayLike, layout: DelayLayout) -> np.ndarray:
    """Delay matrix of a multivariate series.

    Parameters
    ----------
    x : np.ndarray [shape=(T, C)]
    layout : DelayLayout
        With ``C`` channels and span ``S < T``.

    Returns
    -------
    rows : np.ndarray [shape=(T - S, sum(d_i))]
        Row r is the state at time ``S + r`` (see the module docstring).
    """
    x = as_series(x, "x", min_length=1)
    t, c = x.shape
    if c != layout.n_channels:
        raise ParameterError(f"x: layout has {layout.n_channels} channels, x has shape {x.shape}")
    s = layout.span
    if t <= s:
        raise ParameterError(
            f"x: {t} time steps are too short for an embedding span of {s} "
            f"(lag x (dim - 1)); use smaller lags/dimensions or a longer input"
        )
    times = np.arange(s, t)[:, None] + layout.column_offset[None, :]
    rows: np.ndarray = x[times, layout.column_channel[None, :]]
    return rows


def state_at(history: np.ndarray, t: int, layout: DelayLayout) -> np.ndarray:
    """The embedding row of time ``t`` built from ``history [shape=(>t, C)]``."""
    row: np.ndarray = history[t + layout.column_offset, layout.column_channel]
    return row


def reconstruct(
    rows: np.ndarray, layout: DelayLayout, *, head: np.ndarray | None = None, mode: str = "newest"
) -> np.ndarray:
    """Series back from delay rows (paper section 2.3).

    Parameters
    ----------
    rows : np.ndarray [shape=(R, sum(d_i))]
        Rows for times ``S .. S + R - 1``.
    layout : DelayLayout
    head : np.ndarray [shape=(S, C)], optional
        Samples of times ``0 .. S-1`` that no row holds (every channel whose span
        is shorter than S misses some).  Where given, they fill those times;
        elsewhere missing samples are NaN.
    mode : {"newest", "mean"}
        ``newest`` takes each sample from the newest column that holds it (for
        predicted rows: the sample predicted when it was new); ``mean`` averages
        every copy of it across rows.

    Returns
    -------
    x : np.ndarray [shape=(S + R, C)]
        ``reconstruct(embed(x), layout, head=x[:S])`` returns ``x`` exactly.
    """
    rows = np.asarray(rows, dtype=np.float64)
    if rows.ndim != 2 or rows.shape[1] != layout.width:
        raise ParameterError(f"rows: expected shape (R, {layout.width}), got {rows.shape}")
    if mode not in ("newest", "mean"):
        raise ParameterError(f"mode: must be 'newest' or 'mean', got {mode!r}")
    r = rows.shape[0]
    s = layout.span
    c = layout.n_channels
    n = s + r
    chan = layout.column_channel
    offs = layout.column_offset
    times = (s + np.arange(r))[:, None] + offs[None, :]  # (R, width)
    flat = times * c + chan[None, :]
    out = np.full(n * c, np.nan)
    if mode == "mean":
        tot = np.bincount(flat.ravel(), weights=rows.ravel(), minlength=n * c)
        cnt = np.bincount(flat.ravel(), minlength=n * c)
        have = cnt > 0
        out[have] = tot[have] / cnt[have]
    else:
        # For every (time, channel) keep the copy from the newest column (offset
        # closest to 0): sort entries by target, then by offset descending.
        tgt = flat.ravel()
        off = np.broadcast_to(offs[None, :], flat.shape).ravel()
        order = np.lexsort((-off, tgt))
        tgt_sorted = tgt[order]
        first = np.ones(tgt_sorted.size, dtype=bool)
        first[1:] = tgt_sorted[1:] != tgt_sorted[:-1]
        out[tgt_sorted[first]] = rows.ravel()[order[first]]
    out = out.reshape(n, c)
    if head is not None:
        head = np.asarray(head, dtype=np.float64)
        if head.shape != (s, c):
            raise ParameterError(f"head: expected shape ({s}, {c}), got {head.shape}")
        miss = np.isnan(out[:s])
        out[:s][miss] = head[miss]
    return out
