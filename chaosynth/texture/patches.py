"""Patch grid with overlap: split frames into neighbourhoods and stitch them back.

Each patch's pixels form one multivariate series (paper section 3.2: 25x25
neighbourhoods).  With ``overlap > 0`` neighbouring patches share a band of
pixels and are blended with feathered (linear ramp) weights, which hides the
grid; ``overlap = 0`` is the paper's exact tiling.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chaosynth.errors import ParameterError


def _starts(size: int, patch: int, stride: int) -> list[int]:
    if size <= patch:
        return [0]
    starts = list(range(0, size - patch + 1, stride))
    if stride == patch:  # exact tiling: a smaller last tile covers the remainder
        if starts[-1] + patch < size:
            starts.append(starts[-1] + patch)
    elif starts[-1] + patch < size:  # overlapping: the last patch ends at the border
        starts.append(size - patch)
    return starts


@dataclass(frozen=True)
class PatchGrid:
    """Patch positions for frames of ``height x width``.

    Attributes
    ----------
    height, width, patch, overlap : int
    """

    height: int
    width: int
    patch: int = 25
    overlap: int = 6

    def __post_init__(self):
        if self.patch < 1:
            raise ParameterError(f"patch: must be >= 1, got {self.patch}")
        if not 0 <= self.overlap < self.patch:
            raise ParameterError(f"overlap: must be in [0, patch), got {self.overlap} for patch {self.patch}")
        if self.height < 1 or self.width < 1:
            raise ParameterError(f"frame size: must be positive, got {self.height}x{self.width}")

    @property
    def stride(self) -> int:
        """Step between patch starts: ``patch - overlap``."""
        return self.patch - self.overlap

    @property
    def ys(self) -> list[int]:
        """Top row of every patch, top to bottom."""
        return _starts(self.height, self.patch, self.stride)

    @property
    def xs(self) -> list[int]:
        """Left column of every patch, left to right."""
        return _starts(self.width, self.patch, self.stride)

    def boxes(self) -> list[tuple[int, int, int, int]]:
        """``(y0, y1, x0, x1)`` of every patch, row-major."""
        out = []
        for y0 in self.ys:
            for x0 in self.xs:
                out.append((y0, min(y0 + self.patch, self.height), x0, min(x0 + self.patch, self.width)))
        return out

    def __len__(self) -> int:
        return len(self.ys) * len(self.xs)

    def border_lines(self) -> tuple[list[int], list[int]]:
        """Pixel columns and rows where a patch's own region ends (for seam metrics).

        For a tiling these are the tile borders; with overlap, the middle of
        each overlap band (where the blend is 50/50).  A value b means the
        border lies between pixel b-1 and b.
        """

        def lines(starts, size):
            out = []
            for a, b in zip(starts[:-1], starts[1:]):
                end_a = min(a + self.patch, size)
                out.append((b + end_a) // 2 if end_a > b else b)
            return out

        return lines(self.xs, self.width), lines(self.ys, self.height)

    def weight(self, box: tuple[int, int, int, int]) -> np.ndarray:
        """Feathering weights of one patch, [shape=(h, w)], > 0 everywhere.

        A linear ramp across the overlap on each side that has a neighbour;
        flat (1) on image borders.
        """
        y0, y1, x0, x1 = box

        def ramp(lo, hi, size, starts):
            n = hi - lo
            r = np.ones(n)
            if self.overlap == 0:
                return r
            i = np.arange(n) + 0.5
            # overlap actually shared with the neighbour (the last patch may overlap more)
            idx = starts.index(lo)
            if idx > 0:
                prev_end = min(starts[idx - 1] + self.patch, size)
                ov = max(prev_end - lo, 1)
                r = np.minimum(r, i / ov)
            if idx < len(starts) - 1:
                ov = max(hi - starts[idx + 1], 1)
                r = np.minimum(r, (n - i) / ov)
            return np.clip(r, 1e-3, 1.0)

        wy = ramp(y0, y1, self.height, self.ys)
        wx = ramp(x0, x1, self.width, self.xs)
        return np.outer(wy, wx)


def split(frames: np.ndarray, grid: PatchGrid) -> list[np.ndarray]:
    """Views of every patch of ``frames [shape=(T, H, W, C)]``, row-major."""
    if frames.ndim != 4 or frames.shape[1:3] != (grid.height, grid.width):
        raise ParameterError(f"frames: expected shape (T, {grid.height}, {grid.width}, C), got {frames.shape}")
    return [frames[:, y0:y1, x0:x1] for (y0, y1, x0, x1) in grid.boxes()]


class Stitcher:
    """Accumulates patch predictions with feathered weights, in patch order.

    Patches must be added in the grid's order (index 0, 1, ...) so that the
    floating-point sums, and so the output bytes, do not depend on how many
    workers computed them.

    Variance-preserving blend (``preserve_variance=True``).  Averaging two
    patches whose trajectories have drifted apart lowers the temporal variance
    in the overlap (two independent signals blended 50/50 keep only 71% of
    their standard deviation), which shows as a calm, blurred band along the
    grid.  The stitcher therefore also accumulates each patch's own per-pixel
    temporal standard deviation; after blending, every pixel's deviation from
    its temporal mean is scaled by ``target / actual`` (between 1 and
    ``max_gain``), where ``target`` is the weighted mean of the contributing
    patches' standard deviations.  Where overlapping patches agree the gain
    is 1 and nothing changes.
    """

    def __init__(
        self, grid: PatchGrid, n_frames: int, channels: int, *, preserve_variance: bool = True, max_gain: float = 2.0
    ):
        self.grid = grid
        self.acc = np.zeros((n_frames, grid.height, grid.width, channels), dtype=np.float32)
        self.wsum = np.zeros((grid.height, grid.width), dtype=np.float64)
        self.preserve_variance = preserve_variance
        self.max_gain = float(max_gain)
        if preserve_variance:
            self.sdsum = np.zeros((grid.height, grid.width, channels), dtype=np.float64)
        self._boxes = grid.boxes()
        self._next = 0

    def add(self, index: int, patch: np.ndarray) -> None:
        """Add patch ``index`` [shape=(n_frames, h, w, C)]."""
        if index != self._next:
            raise ParameterError(f"index: patches must be added in order; expected {self._next}, got {index}")
        box = self._boxes[index]
        y0, y1, x0, x1 = box
        w = self.grid.weight(box)
        self.acc[:, y0:y1, x0:x1] += (patch * w[None, :, :, None]).astype(np.float32)
        self.wsum[y0:y1, x0:x1] += w
        if self.preserve_variance and patch.shape[0] > 1:
            self.sdsum[y0:y1, x0:x1] += w[:, :, None] * patch.astype(np.float64).std(axis=0)
        self._next += 1

    def result(self) -> np.ndarray:
        """The blended frames, float32 [shape=(n_frames, H, W, C)] (in place of the accumulator)."""
        if self._next != len(self._boxes):
            raise ParameterError(f"stitch: {len(self._boxes) - self._next} patches missing")
        _finish(self.acc, self.wsum, self.sdsum if self.preserve_variance else None, self.max_gain)
        return self.acc


def _finish(acc: np.ndarray, wsum: np.ndarray, sdsum: np.ndarray | None, max_gain: float) -> None:
    """Normalise an accumulator block in place and apply the variance-preserving gain.

    Every operation is per pixel (means and deviations run over time only), so
    applying it to a band of rows gives the same bytes as applying it to the
    whole frame.
    """
    acc /= wsum[None, :, :, None].astype(np.float32)
    if sdsum is not None and acc.shape[0] > 1:
        target = sdsum / wsum[:, :, None]
        mean = acc.mean(axis=0, dtype=np.float64)
        actual = acc.std(axis=0, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            gain = np.where(actual > 1e-6, target / actual, 1.0)
        gain = np.clip(gain, 1.0, max_gain).astype(np.float32)
        mean32 = mean.astype(np.float32)
        acc -= mean32
        acc *= gain
        acc += mean32


def _to_uint8(block: np.ndarray, out: np.ndarray) -> None:
    """``out[...] = clip(rint(block), 0, 255)`` as uint8, in place of ``block``."""
    np.rint(block, out=block)
    np.clip(block, 0, 255, out=block)
    out[...] = block


class StreamingStitcher:
    """The blend of :class:`Stitcher`, finished band by band into uint8 frames.

    Patches are added in the grid's row-major order.  Once the last patch of a
    patch row is in, no later patch touches the image rows above the next
    patch row, so those rows are normalised, variance-corrected, rounded to
    uint8 and their float accumulator freed.  Only a band of about
    ``patch + stride`` rows is held in float32 at any time (the whole-frame
    :class:`Stitcher` holds all of them), and the bytes are identical to
    ``to_uint8(Stitcher(...).result())``.

    Parameters
    ----------
    grid : PatchGrid
    n_frames, channels : int
    out : np.ndarray [shape=(n_frames, H, W, C)] uint8, optional
        Where the finished rows go (a new array by default; an ``np.memmap``
        keeps even the uint8 result out of memory).
    preserve_variance, max_gain :
        As for :class:`Stitcher`.
    """

    def __init__(
        self,
        grid: PatchGrid,
        n_frames: int,
        channels: int,
        *,
        out: np.ndarray | None = None,
        preserve_variance: bool = True,
        max_gain: float = 2.0,
    ):
        self.grid = grid
        shape = (n_frames, grid.height, grid.width, channels)
        if out is None:
            out = np.empty(shape, dtype=np.uint8)
        elif out.shape != shape or out.dtype != np.uint8:
            raise ParameterError(f"out: expected uint8 {shape}, got {out.dtype} {out.shape}")
        self.out = out
        self.preserve_variance = preserve_variance
        self.max_gain = float(max_gain)
        self.wsum = np.zeros((grid.height, grid.width), dtype=np.float64)
        self.sdsum = np.zeros((grid.height, grid.width, channels), dtype=np.float64) if preserve_variance else None
        self._boxes = grid.boxes()
        self._ys = grid.ys
        self._nx = len(grid.xs)
        self._next = 0
        self._lo = 0  # first row not yet finished; the accumulator starts here
        self._acc = np.zeros((n_frames, 0, grid.width, channels), dtype=np.float32)

    @property
    def rows_done(self) -> int:
        """Image rows already finished into ``out``."""
        return self._lo

    def _extend(self, hi: int) -> None:
        have = self._lo + self._acc.shape[1]
        if hi > have:
            t, _, w, c = self._acc.shape
            self._acc = np.concatenate([self._acc, np.zeros((t, hi - have, w, c), dtype=np.float32)], axis=1)

    def _finish_rows(self, hi: int) -> None:
        lo = self._lo
        if hi <= lo:
            return
        k = hi - lo
        block = self._acc[:, :k]
        sd = self.sdsum[lo:hi] if self.sdsum is not None else None
        _finish(block, self.wsum[lo:hi], sd, self.max_gain)
        _to_uint8(block, self.out[:, lo:hi])
        self._acc = np.ascontiguousarray(self._acc[:, k:])
        self._lo = hi

    def add(self, index: int, patch: np.ndarray) -> None:
        """Add patch ``index`` [shape=(n_frames, h, w, C)]."""
        if index != self._next:
            raise ParameterError(f"index: patches must be added in order; expected {self._next}, got {index}")
        y0, y1, x0, x1 = box = self._boxes[index]
        self._extend(y1)
        w = self.grid.weight(box)
        a, b = y0 - self._lo, y1 - self._lo
        self._acc[:, a:b, x0:x1] += (patch * w[None, :, :, None]).astype(np.float32)
        self.wsum[y0:y1, x0:x1] += w
        if self.sdsum is not None and patch.shape[0] > 1:
            self.sdsum[y0:y1, x0:x1] += w[:, :, None] * patch.astype(np.float64).std(axis=0)
        self._next += 1
        if self._next % self._nx == 0:  # a patch row is complete
            row = self._next // self._nx
            self._finish_rows(self._ys[row] if row < len(self._ys) else self.grid.height)

    def result(self) -> np.ndarray:
        """The blended frames, uint8 [shape=(n_frames, H, W, C)]."""
        if self._next != len(self._boxes):
            raise ParameterError(f"stitch: {len(self._boxes) - self._next} patches missing")
        return self.out


def stitch(patches: list[np.ndarray], grid: PatchGrid) -> np.ndarray:
    """Blend patch arrays (in grid order) into frames, float32 [shape=(T, H, W, C)]."""
    if len(patches) != len(grid):
        raise ParameterError(f"patches: expected {len(grid)}, got {len(patches)}")
    st = Stitcher(grid, patches[0].shape[0], patches[0].shape[-1])
    for i, p in enumerate(patches):
        st.add(i, np.asarray(p, dtype=np.float32))
    return st.result()
