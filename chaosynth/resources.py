"""Memory a run will need, what the machine can give, and a refusal before any work.

The estimates are linear models fitted to measured peaks (summed resident
memory of the process and its workers; BENCHMARKS.md "Reliability"): output
frames are streamed to the file, but the synthesized frames and each worker's
patch model grow with the number of new frames, so those terms dominate.  The
coefficients are rounded up; the check refuses only what clearly cannot fit.
"""

from __future__ import annotations

import os
import resource
from pathlib import Path

from chaosynth.errors import InputError

#: Bytes per new frame and per output sample (pixel x channel) in the parent:
#: the uint8 result, the float32 stitching band and the results in flight
#: (measured 9.3 on 64x64x3 and 32x32x1 clips; kernel method).
TEXTURE_BYTES_PER_SAMPLE = 12
#: Bytes per new frame and per patch sample (patch^2 x channels) in each worker:
#: the patch model's trajectory and forecast (measured 44).
TEXTURE_BYTES_PER_PATCH_SAMPLE = 50
#: Whole-frame baselines (lds, pca-ar, ...) forecast float64 frames: per new sample.
BASELINE_BYTES_PER_SAMPLE = 24
#: Mocap / series: bytes per new frame (row) and per channel (measured ~120 for mocap).
MOTION_BYTES_PER_SAMPLE = 200
#: Resident memory of a Python process with numpy, scipy and PyAV loaded.
PROCESS_BASE_BYTES = 150 * 1024**2


def _meminfo_available() -> int | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _cgroup_available() -> int | None:
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if limit == "max":
            return None
        used = int(Path("/sys/fs/cgroup/memory.current").read_text().strip())
        return max(0, int(limit) - used)
    except (OSError, ValueError):
        return None


def _vm_kb(field: str) -> int:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return 0


def _rlimit_available() -> int | None:
    out = None
    for lim, field in ((resource.RLIMIT_AS, "VmSize"), (getattr(resource, "RLIMIT_DATA", None), "VmData")):
        if lim is None:
            continue
        try:
            soft, _ = resource.getrlimit(lim)
        except (OSError, ValueError):
            continue
        if soft != resource.RLIM_INFINITY:
            free = max(0, soft - _vm_kb(field))
            out = free if out is None else min(out, free)
    return out


def available_memory() -> int | None:
    """Bytes this process can still use: the least of free RAM, the cgroup limit and the rlimits (None: unknown)."""
    vals = [v for v in (_meminfo_available(), _cgroup_available(), _rlimit_available()) if v is not None]
    return min(vals) if vals else None


def format_bytes(n: float) -> str:
    """``1.2 GB`` style (powers of 1024), for any size."""
    n = float(n)
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if abs(n) < 1024 or unit == "TB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.3g} TB"  # pragma: no cover


def texture_memory(
    n_frames: int,
    height: int,
    width: int,
    channels: int,
    n_new: int,
    *,
    patch: int | None,
    workers: int,
    method: str = "kernel",
) -> int:
    """Estimated peak bytes of a texture synthesis (parent and workers together).

    ``method="coherent"`` runs in the parent alone: the uint8 input and
    output, a few float32 frame canvases, and a T x T distance table per
    patch (measured: 1280x720 grey, 100 frames -> 300: 0.42 GB).
    """
    samples = height * width * channels
    if method == "coherent":
        size = max(24, int(patch or 24))
        from chaosynth.texture.moments import default_overlap

        stride = max(1, size - default_overlap(size))
        n_patches = (height // stride + 2) * (width // stride + 2)
        return (
            PROCESS_BASE_BYTES
            + 2 * n_frames * samples
            + 4 * n_frames * n_frames * n_patches
            + 24 * samples
            + n_new * (samples + 8 * n_patches + 8)
        )  # output, labels per patch
    base = PROCESS_BASE_BYTES * (1 + max(0, workers if workers > 1 else 0)) + 10 * n_frames * samples
    if patch is None:
        from chaosynth.presets import KERNEL_PATCH

        patch = KERNEL_PATCH
    if method != "kernel":
        return base + n_new * samples * BASELINE_BYTES_PER_SAMPLE
    p = min(patch, height) * min(patch, width) * channels
    return base + n_new * (samples * TEXTURE_BYTES_PER_SAMPLE + max(1, workers) * p * TEXTURE_BYTES_PER_PATCH_SAMPLE)


def motion_memory(n_rows: int, channels: int, n_new: int, *, auto: bool = False) -> int:
    """Estimated peak bytes of a mocap or series forecast (``auto``: the n^2 leave-one-out tuning)."""
    need = PROCESS_BASE_BYTES + (n_rows + n_new) * channels * MOTION_BYTES_PER_SAMPLE
    if auto:
        need += 3 * 8 * n_rows * n_rows
    return need


def check_memory(
    need: int,
    option: str,
    detail: str,
    *,
    per_unit: int | None = None,
    fixed: int = 0,
    unit: str = "frames",
    available: int | None = None,
) -> None:
    """Refuse up front when ``need`` bytes exceed what is available.

    Parameters
    ----------
    need : int
        Estimated peak bytes.
    option : str
        The option to change, e.g. ``"--frames 1000000"`` (named first in the message).
    detail : str
        What the estimate is made of (sizes, workers).
    per_unit, fixed : int, optional
        ``need = fixed + per_unit * units``: with them the message says how many
        ``unit`` would fit.
    available : int, optional
        Bytes available (default :func:`available_memory`).

    Raises
    ------
    InputError
        One line naming ``option``.
    """
    avail = available_memory() if available is None else available
    if avail is None or need <= avail:
        return
    hint = ""
    if per_unit:
        fit = max(0, (avail - fixed) // per_unit)
        hint = f"; at most about {fit} new {unit} fit" if fit else "; even the input alone does not fit"
    raise InputError(
        f"{option}: the run would need about {format_bytes(need)} of memory at once ({detail}) "
        f"but {format_bytes(avail)} is available{hint}"
    )


def check_texture_memory(
    shape: tuple[int, int, int, int],
    n_new: int,
    *,
    patch: int | None,
    jobs: int | None,
    method: str,
    option: str,
    available: int | None = None,
) -> None:
    """:func:`check_memory` for a texture run of ``n_new`` frames after a clip of ``shape`` (T, H, W, C)."""
    from chaosynth.parallel import default_jobs

    t, h, w, c = shape
    workers = min(default_jobs(), jobs) if jobs else default_jobs()
    fixed = texture_memory(t, h, w, c, 0, patch=patch, workers=workers, method=method)
    per = texture_memory(t, h, w, c, 1, patch=patch, workers=workers, method=method) - fixed
    detail = f"{w}x{h}x{c} frames, {n_new} new, --patch {patch if patch is not None else 'auto'}, {workers} worker(s)"
    check_memory(fixed + per * n_new, option, detail, per_unit=per, fixed=fixed, available=available)


def check_motion_memory(
    n_rows: int,
    channels: int,
    n_new: int,
    *,
    option: str,
    auto: bool = False,
    unit: str = "frames",
    available: int | None = None,
) -> None:
    """:func:`check_memory` for a mocap or series forecast."""
    fixed = motion_memory(n_rows, channels, 0, auto=auto)
    per = motion_memory(n_rows, channels, 1, auto=auto) - fixed
    detail = f"{n_rows} {unit} of {channels} channel(s), {n_new} new" + (", --auto" if auto else "")
    if auto:  # the leave-one-out tuning alone: name --auto, not the length
        check_memory(
            fixed, "--auto", f"its {n_rows} x {n_rows} distance table over the input's {unit}", available=available
        )
    check_memory(fixed + per * n_new, option, detail, per_unit=per, fixed=fixed, unit=unit, available=available)
