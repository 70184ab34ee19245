"""Coherent texture synthesis: the chaotic model chooses source moments, patches show them.

The per-patch kernel forecast (:mod:`chaosynth.texture.pipeline`, the paper)
averages the successors of a patch's nearest neighbours on its attractor.  On
fast textures adjacent patches follow different neighbours, so the output
becomes a checkerboard of unrelated blocks, and the average of several
moments is grainy and off-palette (BENCHMARKS.md, "Texture appearance").
Here the same ingredients choose *which source moment* each patch shows:

1. **state** — each patch's block-averaged pixels at every source moment
   (:func:`chaosynth.texture.moments.patch_distance_tables`), delay-embedded
   with the clip's own lag and dimension (mutual information and false
   nearest neighbours on its leading principal components);
2. **neighbours** — for every output frame and patch, the ``widen *
   neighbours`` source moments whose delay vectors are nearest to the patch's
   own history (what it has shown so far): twice the Nadaraya-Watson
   neighbour set by default;
3. **choice** — among their successors, the patch's own next moment and the
   moments its left and upper neighbours just took, the one of least
   ``w_pred * transition + w_seam * mismatch + w_switch * [not continuing]
   + w_share * [too much of the frame already shows it] + w_jump * [the
   frame's change above its cap] + w_cover * [the patch has shown it more
   often than its share] + w_drift * [its brightness, while the recent
   output frames drift from the clip's mean]`` less a seeded Gumbel draw
   (``temperature``): the transition term is the delay-space distance of the
   candidate's predecessor to the history (zero when the patch continues its
   track), the mismatch is the squared difference with what is already
   placed in the overlap, the frame's change is predicted from the previous
   output frame (every patch continuing, corrected by each choice made), so
   that a group of patches on one track does not all change moment in the
   same frame.  No stalls or short back-steps; a track leaves the clip's end
   early enough to fade;
4. **render** — the chosen moment's pixels, joined to the placed ones along a
   low-error cut and corrected by the low frequencies of a feathered
   composite (:mod:`chaosynth.texture.seams`), or, on strips, rebuilt in the
   gradient domain so that a join's step is spread over tens of pixels
   (``poisson``); a patch that changes moment
   cross-fades from its old track for a frame where a cut would
   take the frame's change over the cap (the other changes are cut, which
   keeps the source's grain), only where the two moments are alike (an
   edge at two places is not blended into a ghost: ``fade_structure``), unless blending moments leaves the clip's
   palette or the clip is rendered in strips (flames, in colour or grey: there the cuts feather where no cut
   fits instead, and the junction is not forecast);
   straight steps left at a patch's end are blended into the feathered
   composite (:func:`chaosynth.texture.seams.mend_lines`).  Where the
   structures run up and down (flames) the patches are strips of the
   frame's full height, so no join cuts across them.  The grid drifts
   by a pixel a frame, back and forth over one stride, so that no cut stays
   on one line; pixels no source moment changes are kept exactly;
5. **limit** — a frame that still changes from the one before by more than
   the source's 99th-percentile change is chosen again with every track
   held (each patch shows its own next moment; on flames after two tries
   with the budget stiffer) and, if still above it, dissolved from the frame
   before at no less than half weight (:func:`limit_change`; not on flames).

Every output pixel is a source pixel except near cuts, during fades and in
the rare dissolved frame, so
the grain, palette and structure are the source's; the share terms keep the
output from collapsing into a replay of whole frames.  Serial and
deterministic: the same input and settings give the same bytes, whatever
``--jobs`` or executor.  Every rule and default was chosen by a measurement
recorded in BENCHMARKS.md ("Texture appearance": how the design was chosen).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from typing import Callable

import numpy as np

from chaosynth.errors import ParameterError
from chaosynth.pixels import to_uint8
from chaosynth.texture.channels import channel_max
from chaosynth.texture.junction import MIN_KEEP, forecast_mismatch, junction
from chaosynth.texture.moments import (
    auto_patch,
    blend_off_palette,
    clip_lag_dim,
    default_overlap,
    patch_distance_tables,
    strip_size,
    use_strips,
)
from chaosynth.texture.patches import PatchGrid
from chaosynth.texture.seams import cut_mask, feather_weights, mend_lines, piece_gradients, screened_poisson

__all__ = ["CoherentParams", "synthesize_coherent"]


def _bounce(n: int, period: int) -> int:
    """0, 1, ..., period, period - 1, ..., 0, 1, ...: a grid offset that moves a pixel a frame."""
    m = n % (2 * period)
    return m if m <= period else 2 * period - m


def _strip_spans(starts: list[int], patch: int, offset: int, width: int) -> list[tuple[int, int]]:
    """Columns ``[a, b)`` of strips starting at ``starts`` shifted left by ``offset``, edge slivers merged.

    A first (last) strip that adds less than half a stride of its own beyond
    the next (previous) one is dropped (an empty span) and that one stretched
    to the frame's edge: a thin strip of another moment at the edge showed as
    a straight-sided notch (flame 320x180 at 3x, seeds 0-2: seam score
    1.19-1.32 with the slivers, 1.14-1.20 without them).
    """
    spans = [(max(0, a - offset), min(width, a + patch - offset)) for a in starts]
    if len(spans) >= 2:
        least = (starts[1] - starts[0]) // 2
        if spans[1][0] - spans[0][0] < least:
            spans[0], spans[1] = (0, 0), (0, spans[1][1])
        if spans[-1][1] - spans[-2][1] < least and spans[-1][1] > spans[-1][0]:
            spans[-2], spans[-1] = (spans[-2][0], width), (width, width)
    return spans


@dataclass(frozen=True)
class CoherentParams:
    """Settings of the coherent renderer; the defaults are the measured ones (BENCHMARKS.md).

    Attributes
    ----------
    patch, overlap : int or None
        Patch size and overlap in pixels; ``None``: from the content
        (:func:`chaosynth.texture.moments.auto_patch`; strips are wider,
        :func:`chaosynth.texture.moments.strip_size`).
    factor : int or None
        Block size of the patch states; ``None``: ``max(4, patch // 8)``, so a
        state holds at most about 8 x 8 blocks whatever the patch size.
    neighbours : int
        The kernel model's neighbour count N_n (the texture command's
        ``--neighbours``); ``widen`` times as many nearest source moments
        are proposed per patch and frame.
    widen : int
        Proposals per neighbour.  The proposals are the successors of the
        patch's nearest moments in delay space, and more of them give more
        ways to agree with the patches already placed: at 3x, seed 0, 16
        proposals instead of 8 took the seam score of goldenlines 1.21 ->
        1.14 (seeds 1 and 2: 1.19 / 1.21 -> 1.12 / 1.13), the flame crop 1.33
        -> 1.25 (1.34 / 1.34 -> 1.23 / 1.29), the flame 320x180 1.16 -> 1.10
        and the tree 1.16 -> 1.10 (BENCHMARKS.md, "Twice the proposals").
    w_pred, w_seam, w_switch, w_share : float
        Weights of the transition, overlap-mismatch, leaving-the-track and
        over-shared-moment costs (each term is divided by its typical size).
    share_cap : float
        Fraction of the frame's area that may show (nearly, within a frame)
        the same moment before ``w_share`` applies.
    share_limit, w_limit : float
        Beyond ``share_limit`` the steeper ``w_limit`` applies: without it a
        fast, noisy clip (waterfall3) becomes a replay, 92% of its frames
        near-copies of source frames (0% with it), while a stiffer
        ``w_share`` everywhere breaks the HD flame into patchwork (grain of
        the 4th frame 1.41).
    margin : int
        A new track starts at least this many frames before the clip's end.
    lag, dim : int or None
        Delay embedding of the patch histories; ``None``: estimated.
    soften : float
        Softening of the cuts: Gaussian sigma as a fraction of the overlap
        (at least one pixel; 0 = hard cuts).
    lowpass : float
        Sigma of the brightness correction, as a fraction of the overlap,
        where ``poisson`` is 0 (the low frequencies of the feathered
        composite: it mends the brightness across a cut, not its step).
    poisson : float or None
        How far the step of a join is spread, as a fraction of the overlap
        (:func:`chaosynth.texture.seams.screened_poisson`: each frame is
        rebuilt from the gradients of the moments it shows, blended as the
        cuts blend them, and kept near the composite); 0 = the brightness
        correction ``lowpass`` instead.  ``None``: 1 where the clip is
        rendered in strips (flames), 0 elsewhere.  Measured at 3x
        (BENCHMARKS.md, "Joins in the gradient domain"): the flame crop's
        seam score 1.22-1.33 over seeds 0-7 (mean 1.26) -> 1.13-1.24 (mean
        1.18), the table's 1.25 -> 1.15 (an experiment that kept the
        lowpass correction as well: 1.14-1.20 at seeds 0-3; here a
        ``poisson`` above 0 turns ``lowpass`` off); on squares it spread the flag
        crop's stripe edges (1.14 -> 1.26) and lowered the boiling water
        crop's grain (0.94 -> 0.91).
    jitter : bool
        Shift the grid every frame.
    exact_cuts : bool
        Minimum-error cuts by dynamic programming, or the faster smoothed
        per-row minimum (:func:`chaosynth.texture.seams.smooth_cut`).
    temperature : float
        Each patch draws its moment from ``exp(-cost / temperature)`` (by
        the Gumbel-max rule, seeded by ``seed``, the frame and the patch), not
        always the cheapest: without it the whole output falls into a cycle
        (ocean: every patch repeated with a period of 52 frames, switching in
        step) and patches that started together keep switching together.
        0 = always the cheapest.
    seed : int
        Seed of those draws: the same seed gives the same bytes.
    hold, handover, w_junction : int, int, float
        The junction (:mod:`chaosynth.texture.junction`): when no track can
        continue past ``start`` (the clip's end), the first ``hold`` frames are
        the local increment forecast of the last frames (its low frequencies,
        the last frame's detail), and over the next ``handover`` frames the
        output goes over to the patches' moments, chosen meanwhile to agree
        with the forecast (weight ``w_junction``, like ``w_seam``), each
        frame's gradient brought from the last frame's to the clip's.
        Measured: held-out MSE at 1 and 5 frames below persistence on 4 of
        the 5 64x64 clips (none before).  ``hold=0, handover=0``: the
        renderer's moments from the first frame.  Where blending two of the
        clip's moments leaves its palette (flames, as for ``fade``) the
        forecast is not shown, only the gradient is brought to the clip's:
        the forecast's haze and the hand-over's double exposure showed
        (flame 320x180: pale halos and a ghost flame over the first 5
        frames).
    fade : int
        Frames over which a patch that changes moment cross-fades from its
        old track (still running) to the new one; 0 = cut at once.  A track
        that reaches the clip's end is cut (no frozen frame is blended in).
        ``None``: 1, unless blending two of the clip's moments leaves its
        palette (:func:`chaosynth.texture.moments.blend_off_palette` above
        0.1%: flames) — there a fade makes colours the flame never shows
        (off-palette share on the HD flame crop 0.03% -> 2.1%), while
        elsewhere it removes the frame jumps of switching patches (flag crop:
        23 frames above the source's 99th percentile -> 0 with 2 frames).
        One frame, not 2, since the change limit (``change_limit``) catches
        the frames a shorter fade lets through: each fade is a double
        exposure of two moments, and with 2 frames the full flag's flying
        end showed one in most late frames (checks at 3x unchanged on every
        clip; BENCHMARKS.md, "One-frame fades").
    fade_structure : float
        A fade blends the two moments only where they are alike: where a
        pixel of the old and the new moment differ by more than
        ``fade_structure`` times the clip's typical frame step (root mean
        square), the old moment's weight falls linearly to nothing at twice
        that (:func:`_fade_mix`).  A fade of two moments whose structures
        differ (the full flag's flying end at two places) showed as a
        ghost; a difference in brightness or grain still fades.  Measured at
        3x, seed 0 (BENCHMARKS.md, "Fades only where the moments are
        alike"): the old moment's part in the shown pixels, full flag 2.0 ->
        0.9 grey levels per pixel (with the dissolves of the change limit),
        flag crop 0.70 -> 0.61.  0 = plain fades.
    w_jump, jump_cap : float
        The frame-change budget: while a frame is built, its change from the
        previous output frame (mean absolute difference, the measure of
        :func:`chaosynth.metrics.frame_jumps`) is predicted from every patch
        continuing its track, corrected by each choice made (on about 24 x 24
        sampled pixels of a patch); a candidate that would take it above the
        cap — the source's median change plus ``jump_cap`` times the way from
        there to its 99th percentile — costs ``w_jump`` per cap of excess, so a
        group of patches on one track does not all change moment in one
        frame (goldenlines: 12 frames above the source's 99th percentile ->
        the junction only, with the fades; BENCHMARKS.md, "How the frame
        jumps were removed").  Not higher: at 100 the coverage cost's jumps
        on goldenlines go (5 frames above the source's 99th percentile -> the
        junction's only), but a travelling wave, whose every frame changes
        by the cap, is pushed onto wrong phases to stay under it.
    fade_needed : bool
        Cross-fade a change of moment only where a cut would take the frame's
        predicted change above the cap (the rest are cut, keeping the
        source's grain); ``False``: fade every change.
    feather : float or None
        Where the error on a cut (per pixel and channel) stays above
        ``feather`` times the clip's typical frame step (mean squared), the cut
        goes over to a linear ramp across the whole overlap band (fully at
        twice it); a band over the whole of a sliver patch at the frame's edge
        keeps what is placed.  Where no moment fits its neighbours the cut
        had nowhere good to go and left a straight edge between a bright and
        a dark moment (HD flame crop); a spatial blend of two flame colours
        stays on the palette (off-palette 0.007% -> 0.014%), unlike a blend
        in time.  0 = cuts only.  ``None``: 0.01 where the clip gets no
        fade (flames), 0 elsewhere: on a structured texture the ramp is a
        lasting double exposure of two moments (the full flag's flying end
        ghosted in every late frame; sharp without it), where the fade of a
        changing patch lasts two frames.
    w_cover, cover_radius, cover_track : float, int, bool or None
        Even use of the clip: each patch counts the moments it has shown; a
        candidate whose moments (within ``cover_radius`` frames, for a
        switch; that moment itself, for the track going on, with
        ``cover_track``) it has shown more often than their share so far
        costs ``w_cover`` per extra showing.  Without it a patch keeps
        coming back to the same stretch of the clip, and a line where those
        moments happen to have an edge stands out in the average (seam
        score: flag crop 1.39 -> 1.17, tree 1.33 -> 1.15, goldenlines 1.39 ->
        1.21, at the price of goldenlines' frame jumps 1 -> 5; BENCHMARKS.md).
        0 = off.  ``cover_track`` ``None``: on where the clip gets no fade
        (flames), off elsewhere.  Counting the track going on makes a patch
        leave a track that comes back into moments it has shown, and on a
        clip with fades every such switch of a structured texture can show as
        a double exposure: the full flag's patches switched in 39% of frames
        (14% without), its flying end ghosted in most late frames, with 6
        frame jumps (2 without).  On flames, whose switches are cuts, it keeps
        the seams down (over seeds 0-2: flame crop 1.45-1.53 -> 1.30-1.39,
        flame 320x180 1.93-2.03 -> 1.71-1.77).
    mend : bool
        Blend straight steps left along the patches' edges into the
        feathered composite (:func:`chaosynth.texture.seams.mend_lines`):
        where a later patch keeps what was placed beside an earlier patch's
        end, in the corner of two overlaps, a short straight edge between
        two moments stayed (HD flame crop).
    change_limit : float or None
        No output frame should change from the one before it (mean absolute
        difference, :func:`chaosynth.metrics.frame_jumps`) by more than this
        percentile of the source's own frame changes.  The frame-change
        budget (``w_jump``) keeps most frames under it by its choices; a frame
        it lets through is chosen again with every patch going on along its
        track (``hold_tracks``; without it, with the budget :data:`RETRY_JUMP`
        times stiffer), and if it is still above, it becomes a one-frame
        dissolve from the frame before (:func:`limit_change`, the new frame's
        weight at least 0.5) — except where blending two of the clip's
        moments leaves its palette (flames, as for ``fade``): a dissolve of
        two flame moments showed as a grey haze (flame 320x180, weight 0.76);
        there the tries are the stiffer budgets, then the hold.
        Measured at 3x, seed 0 (BENCHMARKS.md): frames above the source's
        99th percentile 25 over 5 clips -> 0.  ``None``: no limit.
    hold_tracks : bool
        The second try of a frame above the change limit holds every track:
        each patch shows its own next moment (one at the clip's end still
        changes).  A dissolve is a double exposure of two frames, and one
        dissolve makes the next frame's change larger, so they came in runs:
        on the full flag at 3x, 50 of 500 frames were dissolved, in runs of up
        to 9 frames at weights down to 0.69, showing two flags at once; with
        the hold, 17 (13 in grey; BENCHMARKS.md, "Holding the tracks instead
        of a dissolve").  ``False``: the stiffer budget, as before.
    w_drift, drift_tol : float
        Holds the output's slow brightness near the clip's.  The mean
        brightness of the output's last frames (at most ``T // 4``, the
        appearance bench's drift window), this one included as predicted
        (every patch going on along its track, corrected by each choice
        made), differs from the clip's mean by ``dev`` source sigmas
        (:func:`chaosynth.metrics.temporal_sigma`), eased in over the first
        window: the frames' summed deviation over the window, times the
        share of the window shown.  Beyond ``drift_tol`` a candidate whose
        moment changes its patch's mean brightness by ``dm`` sigmas from
        its track's next moment costs ``w_drift * dev * dm``: a darker
        moment is cheaper while the recent frames are too bright, and the
        reverse.  Without it the tracks wander through the clip's bright and
        dark stretches together (windowed mean drift at 3x, the bar 0.25:
        fire5 0.42-0.48 over seeds 0-5, its source's own windows 0.45; the
        boiling-water crop 0.24-0.39 over seeds 0-2, its source's 0.26);
        with it 0.14-0.24 over seeds 0-7 and 0.15-0.17, fire5's seam score
        1.06-1.09 -> 1.13-1.16 (with 8 proposals, before ``widen``;
        BENCHMARKS.md, "Holding the slow brightness").  Within ``drift_tol`` nothing: with no band the term
        biased every choice towards moments of middling brightness, and on
        the flag crop, whose brightness follows where its stripe's edge is,
        it held the edge near its middle row (seam score at seed 0 1.09 ->
        1.27, all of it from the moments shown, none from the joins).
        ``w_drift`` 0 = off.
    strips : bool or None
        Patches of the frame's full height (vertical strips, ``patch`` wide;
        the grid drifts across only), joined by vertical cuts alone.
        ``None``: where the clip's structures run up and down and do not move
        sideways (:func:`chaosynth.texture.moments.use_strips`: the flames).
        A horizontal join cuts across a tongue of flame and left straight
        horizontal edges (:func:`chaosynth.metrics.straight_edges` on the HD
        flame crop at 3x, seeds 0-2: 1.44-1.48 of the source's -> 1.18-1.19);
        with the slivers at the frame's edges merged into their neighbours
        (:func:`_strip_spans`) the flame 320x180's seam score went 1.56-1.70
        -> 1.14-1.20 (BENCHMARKS.md, "Strips of the frame's height on
        flames").  A strip is cut along its left band only.
    """

    patch: int | None = None
    overlap: int | None = None
    factor: int | None = None
    neighbours: int = 8
    widen: int = 2
    w_pred: float = 1.0
    w_seam: float = 6.0
    w_switch: float = 0.3
    w_share: float = 10.0
    share_cap: float = 0.35
    share_limit: float = 0.55
    w_limit: float = 40.0
    margin: int = 4
    lag: int | None = None
    dim: int | None = None
    soften: float = 0.15
    lowpass: float = 0.5
    jitter: bool = True
    exact_cuts: bool = False
    fade: int | None = None
    temperature: float = 0.1
    seed: int = 0
    hold: int = 3
    handover: int = 3
    w_junction: float = 6.0
    w_jump: float = 30.0
    jump_cap: float = 0.5
    fade_needed: bool = True
    feather: float | None = None
    w_cover: float = 5.0
    cover_radius: int = 5
    cover_track: bool | None = None
    mend: bool = True
    change_limit: float | None = 99.0
    strips: bool | None = None
    fade_structure: float = 2.0
    hold_tracks: bool = True
    w_drift: float = 20.0
    drift_tol: float = 0.15
    poisson: float | None = None

    def __post_init__(self) -> None:
        for name in ("patch", "lag", "dim"):
            v = getattr(self, name)
            if v is not None and (not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 1):
                raise ParameterError(f"{name}: expected an integer >= 1 or None, got {v!r}")
        if self.overlap is not None and (not isinstance(self.overlap, (int, np.integer)) or self.overlap < 0):
            raise ParameterError(f"overlap: expected an integer >= 0 or None, got {self.overlap!r}")
        if self.patch is not None and self.overlap is not None and self.overlap >= self.patch:
            raise ParameterError(f"overlap: must be smaller than patch {self.patch}, got {self.overlap}")
        for name in ("factor", "neighbours", "widen"):
            v = getattr(self, name)
            if name == "factor" and v is None:
                continue
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 1:
                raise ParameterError(f"{name}: expected an integer >= 1, got {v!r}")
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool):
            raise ParameterError(f"seed: expected an integer, got {self.seed!r}")
        for name in (
            "w_pred",
            "w_seam",
            "w_switch",
            "w_share",
            "w_limit",
            "soften",
            "lowpass",
            "temperature",
            "w_junction",
            "w_jump",
            "jump_cap",
            "feather",
            "w_cover",
            "fade_structure",
            "w_drift",
            "drift_tol",
            "poisson",
        ):
            v = getattr(self, name)
            if v is None and name in ("feather", "poisson"):
                continue
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not np.isfinite(v) or v < 0:
                raise ParameterError(f"{name}: expected a finite number >= 0, got {v!r}")
        for name in ("fade_needed", "cover_track", "mend", "strips", "hold_tracks"):
            if name in ("cover_track", "strips") and getattr(self, name) is None:
                continue
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ParameterError(f"{name}: expected a boolean, got {getattr(self, name)!r}")
        if self.change_limit is not None and (
            not isinstance(self.change_limit, (int, float))
            or isinstance(self.change_limit, bool)
            or not 0 < self.change_limit <= 100
        ):
            raise ParameterError(f"change_limit: expected a percentile in (0, 100] or None, got {self.change_limit!r}")
        if not 0 <= self.share_cap < 1:
            raise ParameterError(f"share_cap: must be in [0, 1), got {self.share_cap!r}")
        if not self.share_cap <= self.share_limit < 1:
            raise ParameterError(f"share_limit: must be in [share_cap, 1), got {self.share_limit!r}")
        if self.fade is not None and (
            not isinstance(self.fade, (int, np.integer)) or isinstance(self.fade, bool) or self.fade < 0
        ):
            raise ParameterError(f"fade: expected an integer >= 0, got {self.fade!r}")
        for name in ("margin", "hold", "handover", "cover_radius"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0:
                raise ParameterError(f"{name}: expected an integer >= 0, got {v!r}")


#: the frame-change budget's weight, as a multiple of ``w_jump``, each time a frame above the change
#: limit is chosen again (flame 320x180, 2x, seeds 0 and 1: frames above the source's 99th
#: percentile 7 and 14 -> 3 and 1).  Not a second try at 100x (0 and 1): like ``w_jump`` 100 it
#: pushes a travelling wave onto wrong phases (a frame 1043 mean squared levels from every phase)
RETRY_JUMP = (10.0,)
#: a further try where no dissolve may follow (blends leave the palette: flames).  Flame 320x180 at 3x,
#: seed 0: frames above the 99th percentile 3 with one try at 10x; with this one, seeds 0-2: 0 / 1 / 0 on
#: it and on the flame crop, the ones left at the junction's first frame; with the budget on that frame
#: too, 0 / 0 / 0 on both
RETRY_JUMP_NO_DISSOLVE = (100.0,)


def _change(a: np.ndarray, b: np.ndarray) -> float:
    """Mean absolute difference of two uint8 frames (:func:`chaosynth.metrics.frame_jumps`'s measure)."""
    d = np.abs(a.astype(np.float32) - b)
    return float(d.sum(dtype=np.float64) / d.size)


def limit_change(frame: np.ndarray, exact: np.ndarray, prev: np.ndarray, limit: float, *, least: float = 0.5) -> float:
    """Bring ``frame``'s change from ``prev`` to at most ``limit``, in place; returns the new frame's weight.

    The change is :func:`chaosynth.metrics.frame_jumps`'s (mean absolute
    difference over pixels and channels).  Above ``limit`` the frame becomes
    ``prev + w * (exact - prev)`` (``exact``: the frame before rounding), a
    one-frame dissolve with the weight ``w < 1`` that just meets the limit
    after rounding, but never below ``least``: on a clip whose frames barely
    change (a field sliding a pixel a frame), every change of moment is far
    above its largest step, and unbounded dissolves would hold the output
    nearly still (weights down to 0.24 in 77 of 80 frames); an even dissolve
    is as much as a fade shows.  At or below the limit nothing changes and 1.0
    is returned.

    Parameters
    ----------
    frame : np.ndarray [shape=(H, W, C)] uint8
        The rendered frame (``exact`` rounded), changed in place.
    exact : np.ndarray [shape=(H, W, C)] float32
    prev : np.ndarray [shape=(H, W, C)] uint8
        The frame before it.
    limit : float
    least : float
        The least weight of the new frame.
    """
    if _change(frame, prev) <= limit:
        return 1.0
    p32 = prev.astype(np.float32)
    step = exact - p32
    full = float(np.abs(step).sum(dtype=np.float64) / step.size)
    w = max(least, min(1.0, limit / max(full, 1e-12)))
    cand = to_uint8(p32 + w * step)
    while w > least and _change(cand, prev) > limit:  # rounding can leave the mean a little above the limit
        w = max(least, w * 0.995)
        cand = to_uint8(p32 + w * step)
    frame[...] = cand
    return float(w)


def _fade_mix(new: np.ndarray, old: np.ndarray, a: float, tau: float) -> np.ndarray:
    """A fade ``(1 - a) * new + a * old`` where the two moments are alike, the new one alone where they differ.

    Parameters
    ----------
    new, old : np.ndarray [shape=(..., C)] float32
        The moment faded to and the old track's moment.
    a : float
        The old moment's weight in the fade.
    tau : float
        Where a pixel's largest channel difference ``d`` exceeds ``tau`` the
        old moment's weight is ``a * (2 - d / tau)``, none from ``2 tau`` on;
        ``tau <= 0``: the plain fade everywhere.

    Returns
    -------
    np.ndarray [shape=new.shape]
        float32, or float64 where ``a`` or ``tau`` is a numpy float64 (as in
        the renderer, whose callers cast back where they store it).
    """
    if tau > 0:
        diff = old - new
        t = channel_max(np.abs(diff)) / tau  # float64 (tau is): then 2 - d / tau, clipped and scaled by a, in place
        np.subtract(2.0, t, out=t)
        np.minimum(np.maximum(t, 0.0, out=t), 1.0, out=t)
        t *= a
        if t.shape[-1] != diff.shape[-1]:  # over the channels: a broadcast over 3 channels is 2x slower
            t = np.repeat(t, diff.shape[-1], axis=-1)
        out = t * diff
        out += new
        return out
    return (1 - a) * new + a * old


def _row_mean(x: np.ndarray) -> np.ndarray:
    """Mean over all but the first axis (``x.mean(axis=(1, ...))`` without its per-call overhead)."""
    return x.reshape(x.shape[0], -1).sum(axis=1) / (x.size // max(1, x.shape[0]))


def _neighbour_index(
    base: list[tuple[int, int, int, int]], ys: list[int], xs: list[int]
) -> tuple[np.ndarray, np.ndarray]:
    by_pos = {(y0, x0): i for i, (y0, _, x0, _) in enumerate(base)}
    left = np.full(len(base), -1)
    top = np.full(len(base), -1)
    for i, (y0, _, x0, _) in enumerate(base):
        a, b = ys.index(y0), xs.index(x0)
        if b > 0:
            left[i] = by_pos[(y0, xs[b - 1])]
        if a > 0:
            top[i] = by_pos[(ys[a - 1], x0)]
    return left, top


def synthesize_coherent(
    frames: np.ndarray,
    n_new: int,
    *,
    params: CoherentParams | None = None,
    start: int | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    on_stage: Callable[[str], None] | None = None,
) -> tuple[np.ndarray, dict]:
    """Continue a dynamic texture by ``n_new`` frames, each patch showing a source moment.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)] uint8
        The source clip, T >= 4.
    n_new : int
        Frames to synthesize after ``start``.
    params : CoherentParams, optional
    start : int, optional
        Frame the continuation follows (default the last).
    on_progress : callable, optional
        ``on_progress(done, total)`` after every synthesized frame.
    on_stage : callable, optional
        ``on_stage(description)`` when a phase starts (the preparation, then
        the frames).

    Returns
    -------
    new : np.ndarray [shape=(n_new, H, W, C)] uint8
    stats : dict
        Patch size, lag and dimension used, how often patches left their
        track, the median number of source moments per frame, how unevenly
        a patch used the clip (``most_shown``), the frames chosen again or
        dissolved under the change limit (``retried_frames``,
        ``limited_frames``, ``limited_weight_min``), timings.

    Examples
    --------
    >>> import numpy as np
    >>> from chaosynth.texture.coherent import synthesize_coherent
    >>> t = np.arange(40)[:, None, None, None]
    >>> x = np.arange(32)[None, None, :, None]
    >>> clip = (127 + 100 * np.sin(2 * np.pi * (x - 2 * t) / 16)).astype(np.uint8).repeat(32, axis=1)
    >>> new, stats = synthesize_coherent(clip, 10)
    >>> new.shape
    (10, 32, 32, 1)
    """
    if not isinstance(frames, np.ndarray) or frames.ndim != 4 or frames.dtype != np.uint8:
        raise ParameterError(
            f"frames: expected a uint8 array (T, H, W, C), got "
            f"{getattr(frames, 'dtype', type(frames).__name__)} {getattr(frames, 'shape', '')}"
        )
    T, H, W, C = frames.shape
    if T < 4:
        raise ParameterError(f"frames: needs at least 4 frames, got shape {frames.shape}")
    if n_new < 0:
        raise ParameterError(f"n_new: must be >= 0, got {n_new}")
    start = T - 1 if start is None else int(start)
    if not 0 <= start < T:
        raise ParameterError(f"start: frame {start} is outside the clip of {T} frames")
    p = params or CoherentParams()
    t0 = time.perf_counter()
    if on_stage:
        on_stage("measuring the clip: patch size, distances between moments, lag and dimension")
    # the automatic settings, resolved once (the stats report them); a given overlap is kept where it fits
    patch, ov = auto_patch(frames) if p.patch is None else (p.patch, default_overlap(p.patch))
    strips = int(patch) < H and (use_strips(frames) if p.strips is None else bool(p.strips))
    if strips and p.patch is None:  # strips are wider than the square patches, with a wider band
        patch, ov = strip_size(int(patch), W)
    overlap = p.overlap if p.overlap is not None and p.overlap < patch else ov
    factor = max(4, int(patch) // 8) if p.factor is None else p.factor
    # blends of two moments pass for the texture (not flames): decides the fades, feathers, dissolves and the
    # junction forecast.  Colour flames are known by blends that leave the palette, grey ones by their strips:
    # on the full HD flame in grey (its black background keeps the forecast's contrast, which the crop's
    # loses) the forecast junction showed the last source frame as a ghost over the first five new frames
    on_palette = (
        (not strips and blend_off_palette(frames) <= 0.001) if (p.fade is None or p.hold + p.handover) else True
    )
    fade = (1 if on_palette else 0) if p.fade is None else p.fade
    feather = (0.01 if fade == 0 else 0.0) if p.feather is None else p.feather
    cover_track = (fade == 0) if p.cover_track is None else bool(p.cover_track)
    p = replace(p, patch=patch, overlap=overlap, factor=factor, fade=fade, feather=feather, cover_track=cover_track)
    patch, overlap, factor, fade = int(patch), int(overlap), int(factor), int(fade)
    poisson = (1.0 if strips else 0.0) if p.poisson is None else float(p.poisson)
    poisson = poisson if overlap > 0 else 0.0  # no overlap, no joins to spread
    # the settings report what runs: with the gradient-domain join, no low-frequency correction
    p = replace(p, strips=strips, poisson=poisson, lowpass=p.lowpass if poisson == 0 else 0.0)
    stride = patch - overlap
    pad = stride if (p.jitter and stride > 1) else 0
    pad_y = 0 if strips else pad  # strips span the frame's height: the grid drifts across only
    grid = PatchGrid(H + pad_y, W + pad, patch=patch, overlap=overlap)
    ys, xs = ([0] if strips else grid.ys), grid.xs
    patch_h = H if strips else patch
    base = [(y0, min(y0 + patch_h, H + pad_y), x0, min(x0 + patch, W + pad)) for y0 in ys for x0 in xs]

    def boxes_at(oy: int, ox: int, merge: bool = True) -> list[tuple[int, int, int, int]]:
        if strips and merge:
            return [(0, H, a, b) for (a, b) in _strip_spans(xs, patch, ox, W)]
        return [(max(0, y0 - oy), min(H, y1 - oy), max(0, x0 - ox), min(W, x1 - ox)) for (y0, y1, x0, x1) in base]

    home = boxes_at(pad_y // 2, pad // 2, merge=False)  # where each patch's states are measured
    n_p = len(base)
    D = patch_distance_tables(frames, [b if b[1] > b[0] and b[3] > b[2] else (0, 1, 0, 1) for b in home], factor)
    lag, dim = clip_lag_dim(frames) if (p.lag is None or p.dim is None) else (p.lag, p.dim)
    lag, dim = int(p.lag or lag), int(p.dim or dim)
    margin = int(p.margin)
    # the delay vector must fit, with a successor that has room to run
    while dim > 1 and (dim - 1) * lag > T - 3:
        dim -= 1
    span = (dim - 1) * lag
    margin = min(margin, max(0, T - 3 - span))
    lo, hi = span, T - 2 - margin  # neighbour moments n: their successor n + 1 <= T - 1 - margin
    hi = max(lo, hi)
    full = np.arange(lo, T)  # moments whose delay vector exists
    n_sel = hi - lo + 1
    t_prep = time.perf_counter() - t0

    if on_stage:
        on_stage(f"rendering {n_new} frames from {n_p} patches of {patch} px (lag {lag}, dimension {dim})")
    src = frames  # uint8; patches are converted as they are used (an HD clip in float32 would be GBs)
    steps = np.array([float(np.mean(np.diagonal(D[i], 1))) * dim for i in range(n_p)])
    steps = np.maximum(steps, 1e-6 + 1e-3 * max(float(steps.max()), 1e-6))
    # the clip's typical frame step (mean squared, on every other pixel), 16 steps at a time
    half = src[:, ::2, ::2]

    def mean_sq_steps(a: int) -> np.ndarray:
        return _row_mean((half[a + 1 : a + 17].astype(np.float32) - half[a : min(a + 16, T - 1)]) ** 2)

    pix_step = max(float(np.median(np.concatenate([mean_sq_steps(a) for a in range(0, T - 1, 16)]))), 1e-6)
    tau = float(p.fade_structure) * np.sqrt(pix_step)  # no fade where two moments differ by 2 tau
    left_of, top_of = _neighbour_index(base, ys, xs)
    drifting = p.w_drift > 0
    if drifting:  # each patch's mean brightness at every moment (on its home box), and the clip's
        from chaosynth.metrics.variability import temporal_sigma

        bright = np.zeros((n_p, T))
        for i, (y0, y1, x0, x1) in enumerate(home):
            if y1 > y0 and x1 > x0:
                bright[i] = _row_mean(src[:, y0:y1, x0:x1])
        mu_clip = float(_row_mean(src).mean())
        sigma_clip = max(temporal_sigma(src), 1e-6)
        bright /= sigma_clip
        window = max(2, T // 4)  # the frames whose mean is held (the appearance bench's drift window)
        shown_mean = np.zeros(n_new)
    labels = np.zeros((n_p, start + 1 + n_new), np.int64)
    labels[:, : start + 1] = np.arange(start + 1)
    out = np.empty((n_new, H, W, C), np.uint8)
    ramps: dict[tuple[int, int], np.ndarray] = {}
    ramps_c: dict[tuple[int, int], np.ndarray] = {}  # the same over C channels
    fade_from = np.zeros(n_p, np.int64)  # the old track's moment at the current frame
    fade_left = np.zeros(n_p, np.int64)  # frames of cross-fade still to go
    min_back = max(2, T // 8)
    still = (frames.max(axis=0) == frames.min(axis=0)).all(axis=-1)
    still_any = bool(still.any())
    still_value = frames[0][still].astype(np.float32)
    # a track leaves the clip early enough to cross-fade from its last frames
    last_run = max(lo + 1, T - 1 - int(fade))
    kk = min(p.neighbours * p.widen, n_sel)  # moments proposed per patch and frame
    budget = p.w_jump > 0 or (p.fade_needed and fade > 0)
    if budget or p.change_limit is not None:
        from chaosynth.metrics.jumps import frame_jumps

        sj = frame_jumps(frames)
    # the largest frame change allowed (the source's change_limit percentile); limited: frames brought under it
    lim = float(np.percentile(sj, p.change_limit)) if p.change_limit is not None else np.inf
    limited: list[float] = []
    retry = np.isfinite(lim) and p.w_jump > 0
    # where no dissolve may follow (flames), a second, stiffer try
    retries = (() if p.hold_tracks else RETRY_JUMP) if on_palette else RETRY_JUMP + RETRY_JUMP_NO_DISSOLVE
    retried = 0
    if budget:
        jump_typ = float(np.median(sj))
        cap = jump_typ + p.jump_cap * (float(np.percentile(sj, 99)) - jump_typ)
        sub_step = max(2, patch // 24)  # the budget samples at most about 24 x 24 pixels of a patch
        # each patch's typical change from one source frame to the next (mean |d|, on the sampled pixels)
        typ_step = np.zeros(n_p)
        for i, (y0, y1, x0, x1) in enumerate(home):
            if y1 > y0 and x1 > x0:
                r = src[:, y0:y1:sub_step, x0:x1:sub_step].astype(np.float32)
                typ_step[i] = float(np.median(np.abs(np.diff(r, axis=0)).mean(axis=(1, 2, 3))))
    switches = 0
    cover = np.zeros((n_p, T + 1), np.float64)  # how often each patch has shown each moment
    r_cov = int(p.cover_radius)
    cover_win = np.zeros((n_p, T + 1), np.float64)  # ... and the moments within cover_radius of each
    delay_cols = [full - j * lag for j in range(dim)]
    patch_ids = np.arange(n_p)
    n_valid = max(1, last_run - lo)
    moments = np.zeros(n_new, np.int64)
    sigma = max(1.0, p.lowpass * overlap)
    soft_sigma = max(1.0, p.soften * overlap) if p.soften > 0 else 0.0
    import cv2

    # the junction: no track continues past the clip's end, so the first frames are forecast
    jn = (
        junction(frames, start, p.hold, p.handover, min_keep=MIN_KEEP if on_palette else np.inf)
        if (start + 1 > last_run and p.hold + p.handover)
        else None
    )
    n_fc = min(n_new, len(jn)) if jn is not None else 0

    for k in range(n_new):
        now = start + k  # the last placed frame in the label history
        if pad:  # the grid drifts one pixel a frame, back and forth over a stride
            boxes = boxes_at(_bounce(k + pad_y // 2, pad_y) if pad_y else 0, _bounce(k, pad))
        else:
            boxes = home
        # pixels each patch adds to the frame (its box less what earlier patches cover)
        areas = np.array([max(0, y1 - y0) * max(0, x1 - x0) for (y0, y1, x0, x1) in boxes], np.float64)
        areas *= (H * W) / max(1.0, areas.sum())
        prev_frame = out[k - 1] if k else frames[start]  # the first frame's change is from the clip's last
        if budget:
            prev_out = prev_frame.astype(np.float32)
            # predicted frame change: every patch continuing its track (a patch at the clip's end at its
            # typical step); each placed patch then adds what its choice changes beyond that
            base_d = typ_step.copy()
            for j, (b0, b1, c0, c1) in enumerate(boxes):
                nxt = int(labels[j, now]) + 1
                if b1 > b0 and c1 > c0 and nxt <= last_run:
                    ys_, xs_ = slice(b0, b1, sub_step), slice(c0, c1, sub_step)
                    cp = src[nxt, ys_, xs_].astype(np.float32)
                    if fade_left[j] > 0:
                        a = fade_left[j] / (fade + 1.0)
                        cp = _fade_mix(cp, src[int(fade_from[j]) + 1, ys_, xs_].astype(np.float32), a, tau)
                    d = np.abs(cp - np.ascontiguousarray(prev_out[ys_, xs_]))  # contiguous: 4x faster
                    base_d[j] = float(d.sum() / d.size)  # = d.mean(), without its per-call overhead
            change = float(areas @ base_d) / (H * W)
        # every patch's delay distance to every source moment, and the successors of its nearest ones
        # (its own history only: nothing placed in this frame changes them)
        dq_all = np.zeros((n_p, full.size), np.float64)
        for j in range(dim):
            dq_all += D[patch_ids, labels[:, max(0, now - j * lag)]][:, delay_cols[j]]
        if kk < n_sel:
            next_all = full[np.argpartition(dq_all[:, :n_sel], kk - 1, axis=1)[:, :kk]] + 1
        else:
            next_all = np.broadcast_to(full[:n_sel] + 1, (n_p, n_sel))
        change0 = change if budget else 0.0
        if drifting:  # the output's last frames (at most window - 1), and this one with every patch going on
            trail = float(shown_mean[max(0, k - window + 1) : k].sum())
            n_trail = 1 + min(k, window - 1)
            going_on = np.minimum(labels[:, now] + 1, T - 1)
            shade0 = float(areas @ bright[patch_ids, going_on]) / (H * W)  # this frame's mean, in sigmas
        w_jump = p.w_jump
        n_attempts = 1 + len(retries) + (1 if p.hold_tracks else 0)
        for attempt in range(n_attempts):  # a frame that changes too much is chosen again (stiffer, then held)
            holding = p.hold_tracks and attempt == len(retries) + 1  # the last try: every track goes on
            rng = np.random.default_rng([int(p.seed) & 0xFFFFFFFF, k])
            canvas = np.zeros((H, W, C), np.float32)
            soft = np.zeros((H, W, C), np.float32)
            soft_w = np.zeros((H, W, 1), np.float32)
            placed = np.zeros((H, W), bool)
            if p.poisson > 0:  # the gradients of what is placed, blended as the pixels are
                grad_x = np.zeros((H, W, C), np.float32)
                grad_y = np.zeros((H, W, C), np.float32)
            if budget:
                change = change0
            if drifting:
                shade = shade0
            undo: list[tuple[int, int]] = []
            saved = (fade_from.copy(), fade_left.copy(), switches)
            for i, (y0, y1, x0, x1) in enumerate(boxes):
                hist = labels[i]
                prev = int(hist[now])
                if y1 <= y0 or x1 <= x0:  # shifted off the frame: keep its track going
                    labels[i, now + 1] = prev + 1 if prev + 1 <= T - 1 else prev
                    continue
                Di = D[i]
                dq = dq_all[i]
                if holding and prev + 1 <= last_run:  # the held try: the track goes on
                    cand = np.array([prev + 1], np.int64)
                else:
                    cands = set(next_all[i].tolist())
                    if prev + 1 <= last_run:
                        cands.add(prev + 1)
                    for q in (left_of[i], top_of[i]):
                        if q >= 0:
                            cands.add(int(labels[q, now + 1]))
                    # no stalls and no short loops: a patch never steps back by less than min_back frames
                    forward = [c for c in cands if c > prev or c < prev - min_back]
                    cand = np.array(sorted(forward or cands), np.int64)
                before = cand - 1
                trans = np.where(before >= lo, dq[np.maximum(before - lo, 0)], Di[prev, np.maximum(before, 0)] * dim)
                cost = p.w_pred * trans / steps[i] + p.w_switch * (cand != prev + 1)
                region = placed[y0:y1, x0:x1]
                g2 = None  # the candidates on every other pixel, float32 (the mismatch and the budget share it)
                if region.any():
                    # the overlap's mismatch, on every other pixel (4x cheaper, the same choice in practice)
                    sub = region[::2, ::2]
                    if not sub.any():
                        sub = region
                        old = canvas[y0:y1, x0:x1][sub]
                        cpx = src[cand, y0:y1, x0:x1][:, sub].astype(np.float32)
                    else:
                        old = canvas[y0:y1:2, x0:x1:2][sub]
                        g2 = src[cand, y0:y1:2, x0:x1:2].astype(np.float32)
                        # (take, not g2[:, sub]: a mask over the middle axes returns the candidates
                        # innermost in memory, which made the mismatch below 3x slower)
                        cpx = g2.reshape(g2.shape[0], -1, C).take(np.flatnonzero(sub), axis=1)
                    mis = _row_mean((cpx - old[None]) ** 2)
                    cost += p.w_seam * mis / pix_step
                if k < n_fc and p.w_junction > 0:  # agree with the forecast the output is handed over from
                    mis = forecast_mismatch(src, cand, (y0, y1, x0, x1), jn.forecast[k])
                    cost += p.w_junction * jn.weights[k] * mis / pix_step
                if p.w_share > 0 and i > 0:
                    # share of the frame's area already showing (nearly) this moment, this patch included
                    near = (np.abs(labels[:i, now + 1][None, :] - cand[:, None]) <= 1) @ areas[:i]
                    share = (near + areas[i]) / (H * W)
                    cost += p.w_share * np.maximum(0.0, share - p.share_cap) / (1 - p.share_cap)
                    cost += p.w_limit * np.maximum(0.0, share - p.share_limit) / (1 - p.share_limit)
                if budget:
                    ys_, xs_ = slice(y0, y1, sub_step), slice(x0, x1, sub_step)
                    cp = g2.copy() if (g2 is not None and sub_step == 2) else src[cand, ys_, xs_].astype(np.float32)
                    sw_c = cand != prev + 1
                    if fade_left[i] > 0:
                        a = fade_left[i] / (fade + 1.0)
                        cp[~sw_c] = _fade_mix(
                            cp[~sw_c], src[int(fade_from[i]) + 1, ys_, xs_].astype(np.float32), a, tau
                        )
                    can_fade = fade > 0 and prev + fade <= T - 1 and bool(sw_c.any())
                    # what the frame showed there, contiguous (a strided operand makes the differences 4x slower)
                    prev_sub = np.ascontiguousarray(prev_out[ys_, xs_])
                    d_c = _row_mean(np.abs(cp - prev_sub))
                    est = change + areas[i] / (H * W) * (d_c - base_d[i])
                    fade_c = np.zeros(cand.size, bool)
                    if can_fade:
                        # fade only where a cut would take the frame's change over the cap (or always);
                        # the faded pixels only for those candidates (often none)
                        fade_c[sw_c] = (est[sw_c] > cap) if p.fade_needed else True
                        if fade_c.any():
                            a = fade / (fade + 1.0)
                            cf = _fade_mix(cp[fade_c], src[prev + 1, ys_, xs_].astype(np.float32), a, tau)
                            d_f = _row_mean(np.abs(cf - prev_sub))
                            est[fade_c] = change + areas[i] / (H * W) * (d_f - base_d[i])
                            d_c[fade_c] = d_f
                    cost += w_jump * np.maximum(0.0, est - cap) / max(cap, 1e-6)
                if p.w_cover > 0:
                    # how much more often than its share this patch has shown the candidate's moments
                    win = cover_win[i, cand] / (2 * r_cov + 1)
                    own = cover[i, np.minimum(cand, T)] if p.cover_track else 0.0
                    win = np.where(cand == prev + 1, own, win)  # its own track: that moment
                    cost += p.w_cover * np.maximum(0.0, win - (k + 1) / n_valid)
                if drifting:  # darker while the recent frames are too bright, and the reverse
                    # their summed deviation from the clip's mean over the window, eased in over the first
                    # window (a junction whose last source frames are bright is not darkened at once)
                    dev = (trail / sigma_clip + shade - n_trail * mu_clip / sigma_clip) * n_trail / window**2
                    if abs(dev) > p.drift_tol:  # (within it the term would bias every choice: see w_drift)
                        cost += p.w_drift * dev * (bright[i, cand] - bright[i, going_on[i]])
                if p.temperature > 0:
                    cost -= p.temperature * rng.gumbel(size=cost.size)
                ci = int(np.argmin(cost))
                c = int(cand[ci])  # ties: the earliest moment
                if budget:
                    change += areas[i] / (H * W) * (float(d_c[ci]) - base_d[i])
                    do_fade = bool(fade_c[ci])
                else:
                    do_fade = True
                labels[i, now + 1] = c
                if drifting:
                    shade += areas[i] / (H * W) * (bright[i, c] - bright[i, going_on[i]])
                undo.append((i, c))
                cover[i, c] += 1
                cover_win[i, max(0, c - r_cov) : c + r_cov + 1] += 1
                if c != prev + 1:
                    switches += 1
                    # cross-fade from the old track while it still runs; an old track at the
                    # clip's end has no next frame, so that switch (e.g. at the junction) is a cut
                    if do_fade and fade > 0 and prev + fade <= T - 1:
                        fade_from[i], fade_left[i] = prev + 1, fade
                    else:
                        fade_left[i] = 0
                else:
                    fade_from[i] += 1
                # (with the gradient-domain blend, one more row and column where the frame has them)
                ye, xe = (min(y1 + 1, H), min(x1 + 1, W)) if p.poisson > 0 else (y1, x1)
                piece = src[c, y0:ye, x0:xe].astype(np.float32)
                if fade_left[i] > 0:  # the old track, still running (held at the clip's last frame)
                    a = fade_left[i] / (fade + 1.0)
                    piece = _fade_mix(piece, src[int(fade_from[i]), y0:ye, x0:xe].astype(np.float32), a, tau)
                    fade_left[i] -= 1
                if p.poisson > 0:
                    gx_p, gy_p = piece_gradients(piece, y1 - y0, x1 - x0)
                    piece = np.ascontiguousarray(piece[: y1 - y0, : x1 - x0], np.float32)
                alpha = cut_mask(
                    piece,
                    canvas[y0:y1, x0:x1],
                    region,
                    soften=soft_sigma,
                    exact=p.exact_cuts,
                    feather_err=feather * pix_step,
                    above=not strips,
                )[..., None]
                if C > 1:  # the weight repeated over the channels: a broadcast over 3 channels is 2x slower
                    alpha = np.repeat(alpha, C, axis=-1)
                canvas[y0:y1, x0:x1] = alpha * piece + (1 - alpha) * canvas[y0:y1, x0:x1]
                if p.poisson > 0:
                    grad_x[y0:y1, x0:x1] = alpha * gx_p + (1 - alpha) * grad_x[y0:y1, x0:x1]
                    grad_y[y0:y1, x0:x1] = alpha * gy_p + (1 - alpha) * grad_y[y0:y1, x0:x1]
                placed[y0:y1, x0:x1] = True
                key = (y1 - y0, x1 - x0)
                if key not in ramps:
                    ramps[key] = feather_weights(key[0], key[1], overlap)
                    ramps_c[key] = np.repeat(ramps[key], C, axis=-1)
                soft[y0:y1, x0:x1] += ramps_c[key] * piece
                soft_w[y0:y1, x0:x1] += ramps[key]
            feathered = soft / np.maximum(soft_w, 1e-6) if overlap > 0 and (p.mend or p.lowpass > 0) else None
            if p.mend and feathered is not None:  # straight steps left at the patches' far ends
                shown = [b for b in boxes if b[3] > b[2] and b[1] > b[0]]
                mend_lines(canvas, feathered, [x for b in shown for x in b[2:]], [y for b in shown for y in b[:2]])
            if p.lowpass > 0 and feathered is not None:
                diff = feathered - canvas
                canvas += cv2.GaussianBlur(diff, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE).reshape(canvas.shape)
            if p.poisson > 0:  # the joins' steps spread in the gradient domain
                canvas = screened_poisson(canvas, grad_x, grad_y, length=p.poisson * overlap)
            if k < n_fc:
                canvas = jn.blend(k, canvas)
            if still_any:  # pixels no source moment changes stay exactly as they are (no blend reaches them)
                canvas[still] = still_value
            frame = to_uint8(canvas)
            over = bool(np.isfinite(lim)) and _change(frame, prev_frame) > lim
            if over and retry and attempt < n_attempts - 1:
                for i, c in undo:  # the frame's choices are taken back
                    cover[i, c] -= 1
                    cover_win[i, max(0, c - r_cov) : c + r_cov + 1] -= 1
                fade_from, fade_left, switches = saved
                w_jump = p.w_jump * retries[attempt] if attempt < len(retries) else p.w_jump
                retried += attempt == 0
                continue
            break
        out[k] = frame
        if over and on_palette:  # a dissolve of two flame moments leaves the palette
            w = limit_change(out[k], canvas, prev_frame, lim)
            if w < 1.0:
                limited.append(w)
        if drifting:  # the frame as shown (dissolved or not)
            shown_mean[k] = _row_mean(out[k][None])[0]
        moments[k] = np.unique(labels[:, now + 1]).size
        if on_progress:
            on_progress(k + 1, n_new)
    settings = asdict(p)
    settings.update(lag=lag, dim=dim)
    return out, {
        "method": "coherent",
        "patch": patch,
        "patch_height": patch_h,
        "strips": strips,
        "overlap": overlap,
        "patches": n_p,
        "lag": lag,
        "dim": dim,
        "switch_rate": round(switches / max(1, n_p * n_new), 4),
        "moments_per_frame": float(np.median(moments)) if n_new else 0.0,
        # the most often a patch showed one moment, over the even share n_new / (moments it could show)
        "most_shown": round(float(cover.max()) * n_valid / n_new, 3) if n_new else 0.0,
        # frames whose change was brought under the limit, and the least weight of the new frame among them
        "retried_frames": retried,
        "limited_frames": len(limited),
        "limited_weight_min": round(min(limited), 4) if limited else 1.0,
        "settings": settings,
        "prepare_seconds": round(t_prep, 3),
        "seconds": round(time.perf_counter() - t0, 3),
    }
