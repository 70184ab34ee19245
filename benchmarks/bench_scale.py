"""Scale benchmark: wall time and peak memory of ``chaosynth texture`` against pixels and frames.

Prints the markdown of the "Scale" section of BENCHMARKS.md:

* a pixel sweep (64x64 up to 1280x720, 100 grey input frames extended to 300)
  and a frame sweep (50 up to 500 input frames at 160x120, extended to 3x);
* the fitted growth ``time ~ pixels^a * frames^b`` (least squares on logs);
* the goal run, 1280x720x100 grey to 300 frames, with 1 worker, 2 pool
  workers and a two-worker dask LocalCluster (and whether their outputs are
  bit-identical);
* the memory of the stitch alone, whole-frame float32 accumulator against the
  band-by-band uint8 one;
* a cProfile of single patches: where the time goes (MI, FNN, rest of the fit,
  forecast loop).

Test clips are made from the DynTex flag clip (352x288x250, shared data):
converted to grey, centre-cropped for small sizes and mirror-tiled for large
ones (so every patch sees real flag texture); clips longer than 250 frames
play the clip forwards then backwards.  Each run is a fresh
``python -m chaosynth.cli.main texture ... --json`` subprocess; its peak memory
is the largest sum of resident set sizes over its process tree (workers
included), sampled every 0.1 s.

Run: ``.venv/bin/python benchmarks/bench_scale.py`` (about an hour on two
cores), or ``--quick`` (a few minutes: small sizes and frame counts, no goal
run).
"""

from __future__ import annotations

import argparse
import cProfile
import hashlib
import json
import os
import platform
import pstats
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SHARED = Path(os.environ.get("CHAOSYNTH_SHARED_DATA", ROOT.parent / "shared" / "data"))
FLAG = SHARED / "dynamic-textures" / "dyntex-clips" / "571c110_flag.avi"
TREE = ROOT / "samples" / "tree.avi"

SIZES = [(64, 64), (160, 120), (320, 240), (640, 360), (1280, 720)]  # (width, height)
SIZES_QUICK = [(64, 64), (160, 120), (320, 240)]
FRAMES = [50, 100, 200, 350, 500]
FRAMES_QUICK = [50, 100, 200]
SWEEP_FRAMES = 100  # input frames of the pixel sweep
SWEEP_SIZE = (160, 120)  # frame size of the frame sweep
FACTOR = 3  # output length / input length
GOAL = dict(size=(1280, 720), frames=100, output=300, seconds=300, gigabytes=4.0, speedup=1.7)


# --------------------------------------------------------------------------- clips


def source_frames() -> np.ndarray:
    """Grey (T, H, W) uint8 frames of the flag clip (or the bundled tree clip without shared data)."""
    from chaosynth.io.video import read_video

    path = FLAG if FLAG.exists() else TREE
    return read_video(path, gray=True).frames[..., 0]


def make_clip(src: np.ndarray, width: int, height: int, frames: int) -> np.ndarray:
    """``frames`` x ``height`` x ``width``: centre crop, or mirror tiling past the source size."""
    t = src.shape[0]
    if frames > t:
        loop = np.concatenate([src, src[-2:0:-1]])  # forwards, then backwards
        reps = -(-frames // loop.shape[0])
        src = np.concatenate([loop] * reps)
    clip = src[:frames]
    h0, w0 = clip.shape[1:]
    py, px = max(0, height - h0), max(0, width - w0)
    if py or px:
        clip = np.pad(clip, ((0, 0), (0, py), (0, px)), mode="symmetric")
    h0, w0 = clip.shape[1:]
    y, x = (h0 - height) // 2, (w0 - width) // 2
    return np.ascontiguousarray(clip[:, y : y + height, x : x + width])


def clip_file(cache: Path, src: np.ndarray, width: int, height: int, frames: int) -> Path:
    from chaosynth.io.video import write_video

    p = cache / f"flag_{width}x{height}x{frames}.avi"
    if not p.exists():
        write_video(p, make_clip(src, width, height, frames), 25)
    return p


# --------------------------------------------------------------------------- runs


class TreeMemory:
    """Peak summed RSS of a process and its descendants, sampled in a thread."""

    def __init__(self, pid: int, interval: float = 0.1):
        import psutil

        self.proc = psutil.Process(pid)
        self.interval = interval
        self.peak = 0
        self.peak_single = 0
        self.loads: list[float] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        import psutil

        while not self._stop.is_set():
            try:
                procs = [self.proc] + self.proc.children(recursive=True)
            except psutil.Error:
                break
            total = 0
            for p in procs:
                try:
                    rss = p.memory_info().rss
                except psutil.Error:
                    continue
                total += rss
                self.peak_single = max(self.peak_single, rss)
            self.peak = max(self.peak, total)
            self.loads.append(os.getloadavg()[0])
            self._stop.wait(self.interval)

    def stop(self):
        self._stop.set()
        self._thread.join()


def run_texture(
    inp: Path, out: Path, frames: int, *, jobs: int | None = None, scheduler: str | None = None, pin: bool = False
) -> dict:
    cmd = [
        sys.executable,
        "-m",
        "chaosynth.cli.main",
        "texture",
        str(inp),
        "--frames",
        str(frames),
        "--gray",
        "-o",
        str(out),
        "--force",
        "--json",
        "-q",
    ]
    if jobs is not None:
        cmd += ["--jobs", str(jobs)]
    if scheduler:
        cmd += ["--scheduler", scheduler]
    env = dict(os.environ)
    if pin:  # one worker = one core: no BLAS threads in the serial run either
        env.update(OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    mem = TreeMemory(proc.pid)
    stdout, stderr = proc.communicate()
    wall = time.perf_counter() - t0
    mem.stop()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {stderr.strip()[-500:]}")
    stats = json.loads(stdout)
    return {
        "wall": wall,
        "cpu": cpu,
        "peak_mb": mem.peak / 2**20,
        "peak_single_mb": mem.peak_single / 2**20,
        "stats": stats,
        "load": float(np.mean(mem.loads)) if mem.loads else os.getloadavg()[0],
    }


def frames_digest(path: Path) -> str:
    from chaosynth.io.video import iter_video_frames

    h = hashlib.sha256()
    for f in iter_video_frames(path):
        h.update(f.tobytes())
    return h.hexdigest()[:16]


def fit_growth(rows: list[dict], key: str) -> tuple[float, float, float]:
    """``log t = a log pixels + b log frames + c`` by least squares; returns (a, b, r2)."""
    p = np.log([r["pixels"] for r in rows])
    f = np.log([r["frames"] for r in rows])
    t = np.log([r[key] for r in rows])
    a_mat = np.column_stack([p, f, np.ones_like(p)])
    coef, *_ = np.linalg.lstsq(a_mat, t, rcond=None)
    pred = a_mat @ coef
    r2 = 1 - np.sum((t - pred) ** 2) / max(np.sum((t - t.mean()) ** 2), 1e-300)
    return float(coef[0]), float(coef[1]), float(r2)


def slope(xs, ys) -> float:
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def sweep_row(kind: str, width: int, height: int, frames: int, res: dict) -> dict:
    st = res["stats"]
    return {
        "kind": kind,
        "size": f"{width}x{height}",
        "pixels": width * height,
        "frames": frames,
        "output": st["output_frames"],
        "patches": st["patches"],
        "wall": res["wall"],
        "wall_synth": st["timing"]["synthesize"],
        "per_patch": st["patch_seconds_total"] / st["patches"],
        "cpu": res["cpu"],
        "estimate": st.get("estimate_seconds", 0.0),
        "peak_mb": res["peak_mb"],
        "peak_single_mb": res["peak_single_mb"],
        "load": res["load"],
    }


TABLE_HEAD = (
    "| clip | pixels | input → output frames | patches | wall s | synth s | of which estimate s | "
    "CPU s (all processes) | CPU s/patch | peak MB (tree) | largest process MB | load |\n"
    "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
)


def table_row(r: dict) -> str:
    return (
        f"| {r['size']}x{r['frames']} | {r['pixels']:,} | {r['frames']} → {r['output']} | {r['patches']:,} | "
        f"{r['wall']:.1f} | {r['wall_synth']:.1f} | {r['estimate']:.1f} | {r['cpu']:.1f} | {r['cpu'] / r['patches']:.3f} | "
        f"{r['peak_mb']:.0f} | {r['peak_single_mb']:.0f} | {r['load']:.1f} |"
    )


# --------------------------------------------------------------------------- stitch memory


STITCH_CODE = r"""
import sys, time, numpy as np
sys.path.insert(0, {root!r})
from chaosynth.texture.patches import PatchGrid, Stitcher, StreamingStitcher
from chaosynth.texture.pipeline import to_uint8
mode, n, h, w = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
grid = PatchGrid(h, w, patch=25, overlap=10)
rng = np.random.default_rng(0)
base = rng.normal(128, 30, (n, 25, 25, 1)).astype(np.float32)
def hwm():  # peak RSS of this process in MB (ru_maxrss would include the forking parent's)
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
before = hwm()
t0 = time.perf_counter()
st = Stitcher(grid, n, 1) if mode == "whole" else StreamingStitcher(grid, n, 1)
for i, (y0, y1, x0, x1) in enumerate(grid.boxes()):
    st.add(i, base[:, : y1 - y0, : x1 - x0] + np.float32(i % 7))
out = to_uint8(st.result()) if mode == "whole" else st.result()
print(hwm(), before, time.perf_counter() - t0)
"""


def stitch_memory(n_new: int, width: int, height: int) -> dict:
    code = STITCH_CODE.format(root=str(ROOT))
    res = {}
    for mode in ("whole", "band"):
        out = subprocess.run(
            [sys.executable, "-c", code, mode, str(n_new), str(height), str(width)],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.split()
        peak, base, secs = map(float, out)
        res[mode] = (peak, peak - base, secs)
    return res


# --------------------------------------------------------------------------- profile


def texture_params():
    """The PredictParams ``chaosynth texture`` builds from its default options."""
    from chaosynth.cli.options import predict_params
    from chaosynth.cli.texture import command

    ctx = command.make_context("texture", ["clip.avi", "--frames", "10"])
    kw = dict(ctx.params)
    return predict_params(kw, standardize="none")


def _profiled(fn, items, repeat_plain: bool = True):
    """(plain seconds, profiled seconds, pstats.Stats) of ``fn`` over ``items``, one BLAS thread."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        fn(items[0])  # warm-up (imports, caches)
        t0 = time.perf_counter()
        for it in items:
            fn(it)
        plain = time.perf_counter() - t0
        prof = cProfile.Profile()
        t0 = time.perf_counter()
        prof.enable()
        for it in items:
            fn(it)
        prof.disable()
        profiled = time.perf_counter() - t0
    return plain, profiled, pstats.Stats(prof)


def _cum(st: pstats.Stats, name: str, file_part: str | None = None) -> float:
    return sum(
        ct
        for (file, _l, fn), (_cc, _nc, _tt, ct, _c) in st.stats.items()
        if fn == name and (file_part is None or file_part in file)
    )


def _top(st: pstats.Stats, per: float, unit: str, n: int = 10) -> list[str]:
    lines = [f"| function | own s/{unit} | calls/{unit} |", "|---|---:|---:|"]
    for (file, line, name), (_cc, nc, tt, _ct, _callers) in sorted(st.stats.items(), key=lambda kv: -kv[1][2])[:n]:
        where = f"{Path(file).parent.name}/{Path(file).name}:{line}" if file != "~" else "builtin"
        lines.append(f"| `{name}` ({where}) | {tt / per:.4f} | {nc / per:.0f} |")
    return lines


def profile_patches(src: np.ndarray, frames: int, n_patches: int = 8) -> tuple[list[str], float]:
    """Where the time goes: the per-pixel estimate (MI, FNN) and the per-patch fit and forecast."""
    from chaosynth.texture.estimate import PixelEstimateTask, estimate_chunk, estimate_pixel_maps
    from chaosynth.texture.pipeline import PatchTask, synthesize_patch

    params = texture_params()
    opts = dict(
        lags=params.lags,
        dims=params.dims,
        max_lag=params.max_lag,
        max_dim=params.max_dim,
        dim_method=params.dim_method,
        fnn_threshold=params.fnn_threshold,
    )
    clip = make_clip(src, 100, 100, frames)[..., None]  # a 100x100 window of the flag
    t = clip.shape[0]
    flat = clip.reshape(t, -1)
    step = 2048
    chunks = [
        PixelEstimateTask(i, flat[:, a : a + step].astype(np.float64), opts)
        for i, a in enumerate(range(0, flat.shape[1], step))
    ]
    e_plain, e_prof, e_st = _profiled(estimate_chunk, chunks)
    n_px = flat.shape[1]
    mi = _cum(e_st, "delayed_mutual_information") + _cum(e_st, "choose_lag")
    fnn = _cum(e_st, "false_nearest_neighbours")

    maps = estimate_pixel_maps(clip, options=opts)
    rng = np.random.default_rng(0)
    boxes = [(int(y), int(y) + 25, int(x), int(x) + 25) for y, x in rng.integers(0, 100 - 25, (n_patches, 2))]
    tasks = [
        PatchTask(
            i,
            np.ascontiguousarray(clip[:, y0:y1, x0:x1]),
            2 * frames,
            frames - 1,
            params,
            maps.for_box((y0, y1, x0, x1)),
        )
        for i, (y0, y1, x0, x1) in enumerate(boxes)
    ]
    p_plain, p_prof, p_st = _profiled(synthesize_patch, tasks)
    fit = _cum(p_st, "fit", "predict/kernel.py")
    fc = _cum(p_st, "forecast", "predict/kernel.py")
    nbr = _cum(p_st, "_neighbours", "predict/kernel.py")
    per_px = e_plain / n_px
    per_patch = p_plain / n_patches
    hd_px, hd_patches = 1280 * 720, 4080
    lines = [
        f"cProfile, one BLAS thread, 25x25 grey patches of the flag, {frames} input frames → {2 * frames} new "
        f"(cProfile inflates the many small calls; shares are of the profiled time, seconds are unprofiled).",
        "",
        "| stage | unprofiled | share of its stage |",
        "|---|---:|---:|",
        f"| **per-pixel estimate** (`texture.estimate`, once per clip, {len(chunks)} chunks of ≤{step} series) | "
        f"{1e6 * per_px:.0f} µs/pixel | 100% |",
        f"| · mutual information (`delayed_mutual_information`, `choose_lag`) | | {100 * mi / e_prof:.0f}% |",
        f"| · false nearest neighbours (`false_nearest_neighbours`) | | {100 * fnn / e_prof:.0f}% |",
        f"| **per patch** (`synthesize_patch` with its slice of the maps, mean of {n_patches}) | "
        f"{per_patch:.3f} s/patch | 100% |",
        f"| · `KernelPredictor.fit` (embedding, attractor scale) | | {100 * fit / p_prof:.0f}% |",
        f"| · forecast loop (`KernelPredictor.forecast`) | | {100 * fc / p_prof:.0f}% |",
        f"| · · of which neighbour search (`_neighbours`) | | {100 * nbr / p_prof:.0f}% |",
        "",
        f"For the 1280x720x100 goal clip this predicts {per_px * hd_px:.0f} CPU s of estimate "
        f"({hd_px:,} pixels) and {per_patch * hd_patches:.0f} CPU s of patches ({hd_patches:,} patches): "
        f"{(per_px * hd_px + per_patch * hd_patches) / 2:.0f} s on two idle cores.",
        "",
        "Top functions of the estimate (per 1000 pixels):",
        "",
        *_top(e_st, n_px / 1000, "1000 px"),
        "",
        "Top functions of a patch:",
        "",
        *_top(p_st, n_patches, "patch"),
    ]
    return lines, per_patch


# --------------------------------------------------------------------------- main


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes and frame counts only, no goal run")
    ap.add_argument("--jobs", type=int, default=2, help="workers of the sweeps (default 2)")
    ap.add_argument(
        "--cache",
        type=Path,
        default=Path(tempfile.gettempdir()) / "chaosynth-bench-scale",
        help="folder of the generated clips and outputs",
    )
    ap.add_argument("--no-goal", action="store_true", help="skip the 1280x720 goal runs")
    ap.add_argument("--no-profile", action="store_true")
    args = ap.parse_args(argv)
    args.cache.mkdir(parents=True, exist_ok=True)
    src = source_frames()
    sizes = SIZES_QUICK if args.quick else SIZES
    frame_counts = FRAMES_QUICK if args.quick else FRAMES
    goal = not (args.quick or args.no_goal)

    import numpy
    import psutil

    params = texture_params()

    def out(*lines):
        print(*lines, sep="\n", flush=True)

    out(
        "## Scale",
        "",
        f"`benchmarks/bench_scale.py{' --quick' if args.quick else ''}` on {platform.machine()}, "
        f"{psutil.cpu_count()} cores, {psutil.virtual_memory().total / 2**30:.0f} GB RAM, Python "
        f"{platform.python_version()}, numpy {numpy.__version__}; `chaosynth texture --gray` defaults "
        f"(patch 25, overlap 10; model: neighbours {params.neighbours}, bandwidth {params.bandwidth}, "
        f"pull {params.pull}, consistent {params.consistent}); sweeps with `--jobs {args.jobs}`. Clips: the "
        f"DynTex flag in grey, centre-cropped or mirror-tiled to size, played forwards and backwards past its "
        f"250 frames; every output is {FACTOR}x its input. Wall and synth(esis) times are as measured; CPU is "
        f"user + system time of the command and all its workers (it does not grow when other jobs share the "
        f"cores, wall time does: *load* is the mean 1-minute load average during the run). Peak memory: "
        f"largest sum of RSS over the process tree (parent and workers), sampled every 0.1 s.",
        "",
    )

    rows = []
    out(f"### Against pixels ({SWEEP_FRAMES} input frames → {FACTOR * SWEEP_FRAMES})", "", TABLE_HEAD)
    px_rows = []
    for w, h in sizes:
        if goal and (w, h) == GOAL["size"]:
            continue  # measured below as the goal run
        inp = clip_file(args.cache, src, w, h, SWEEP_FRAMES)
        res = run_texture(inp, args.cache / "out.avi", FACTOR * SWEEP_FRAMES, jobs=args.jobs)
        px_rows.append(sweep_row("pixels", w, h, SWEEP_FRAMES, res))
        out(table_row(px_rows[-1]))
    if goal:
        out(f"| {GOAL['size'][0]}x{GOAL['size'][1]}x{GOAL['frames']} | see the goal run below |")

    out("", f"### Against input frames ({SWEEP_SIZE[0]}x{SWEEP_SIZE[1]}, output {FACTOR}x input)", "", TABLE_HEAD)
    fr_rows = []
    for n in frame_counts:
        w, h = SWEEP_SIZE
        inp = clip_file(args.cache, src, w, h, n)
        res = run_texture(inp, args.cache / "out.avi", FACTOR * n, jobs=args.jobs)
        fr_rows.append(sweep_row("frames", w, h, n, res))
        out(table_row(fr_rows[-1]))

    goal_rows = {}
    if goal:
        w, h = GOAL["size"]
        inp = clip_file(args.cache, src, w, h, GOAL["frames"])
        out(
            "",
            f"### Goal: {w}x{h}x{GOAL['frames']} grey → {GOAL['output']} frames",
            "",
            "| executor | wall s | synth s | CPU s | peak MB (tree) | largest process MB | load | output sha256 |",
            "|---|---:|---:|---:|---:|---:|---:|---|",
        )
        for name, kw in [
            ("pool, 2 workers", dict(jobs=2)),
            ("dask LocalCluster, 2 workers", dict(jobs=2, scheduler="local")),
            ("1 worker (serial, BLAS 1 thread)", dict(jobs=1, pin=True)),
        ]:
            path = args.cache / f"goal_{len(goal_rows)}.avi"
            res = run_texture(inp, path, GOAL["output"], **kw)
            res["digest"] = frames_digest(path)
            goal_rows[name] = res
            out(
                f"| {name} | {res['wall']:.1f} | {res['stats']['timing']['synthesize']:.1f} | {res['cpu']:.0f} | "
                f"{res['peak_mb']:.0f} | {res['peak_single_mb']:.0f} | {res['load']:.1f} | `{res['digest']}` |"
            )
        pool = goal_rows["pool, 2 workers"]
        one = goal_rows["1 worker (serial, BLAS 1 thread)"]
        px_rows.append(sweep_row("pixels", w, h, GOAL["frames"], pool))
        speed = one["stats"]["timing"]["synthesize"] / pool["stats"]["timing"]["synthesize"]
        ideal = pool["cpu"] / 2
        same = len({r["digest"] for r in goal_rows.values()}) == 1
        out(
            "",
            f"Speed-up 1 → 2 workers (synthesis wall time): **{speed:.2f}x** (goal {GOAL['speedup']}x); "
            f"CPU time 1 worker {one['cpu']:.0f} s, 2 workers {pool['cpu']:.0f} s. "
            f"Wall time with 2 workers: **{pool['wall']:.0f} s** (goal {GOAL['seconds']} s; "
            f"CPU/2 = {ideal:.0f} s is what two otherwise idle cores would give); peak memory "
            f"**{pool['peak_mb'] / 1024:.2f} GB** (goal {GOAL['gigabytes']:g} GB). "
            f"Outputs bit-identical across executors: **{'yes' if same else 'NO'}**. "
            f"{pool['stats']['patches']:,} patches.",
        )
    rows = px_rows + [r for r in fr_rows if r["frames"] != SWEEP_FRAMES or r["size"] != "x".join(map(str, SWEEP_SIZE))]

    # Growth.  The smallest clips are dominated by start-up (a pool, imports), so the fits use runs
    # of at least 50 patches.
    big = [r for r in rows if r["patches"] >= 50]
    pxs = sorted((r for r in px_rows if r["patches"] >= 50), key=lambda r: r["pixels"])
    out("", "### Growth", "")
    if len({r["pixels"] for r in big}) >= 2 and len({r["frames"] for r in big}) >= 2:
        a, b, r2 = fit_growth(big, "cpu")
        aw, bw, r2w = fit_growth(big, "wall_synth")
        out(
            f"Least squares on logs over the {len(big)} runs of at least 50 patches: "
            f"**CPU time ∝ pixels^{a:.2f} · frames^{b:.2f}** (R² {r2:.3f}); synthesis wall time ∝ "
            f"pixels^{aw:.2f} · frames^{bw:.2f} (R² {r2w:.3f}, noisier: shared cores)."
        )
    else:
        out("Too few runs of at least 50 patches for a fit.")
    if len(pxs) >= 2:
        out(
            "",
            f"Pixel sweep alone: CPU exponent {slope([r['pixels'] for r in pxs], [r['cpu'] for r in pxs]):.2f}; "
            f"frame sweep alone: CPU exponent {slope([r['frames'] for r in fr_rows], [r['cpu'] for r in fr_rows]):.2f}. "
            f"Peak memory ∝ pixels^{slope([r['pixels'] for r in px_rows], [r['peak_mb'] for r in px_rows]):.2f} "
            f"over the pixel sweep, above a fixed ~{min(r['peak_mb'] for r in px_rows):.0f} MB of three "
            f"interpreters (parent and two workers) with numpy, scipy and OpenCV.",
        )

    w, h = (1280, 720) if not args.quick else (320, 240)
    n_new = 200 if not args.quick else 100
    sm = stitch_memory(n_new, w, h)
    out(
        "",
        f"### Stitch memory ({w}x{h}, {n_new} new frames, synthetic patches, no model)",
        "",
        "| stitcher | peak RSS MB | growth over start MB | seconds |",
        "|---|---:|---:|---:|",
        f"| whole-frame float32 accumulator (`Stitcher` + `to_uint8`, before) | {sm['whole'][0]:.0f} | "
        f"{sm['whole'][1]:.0f} | {sm['whole'][2]:.1f} |",
        f"| band by band into uint8 (`StreamingStitcher`, now) | {sm['band'][0]:.0f} | {sm['band'][1]:.0f} | "
        f"{sm['band'][2]:.1f} |",
    )

    if not args.no_profile:
        lines, _ = profile_patches(src, SWEEP_FRAMES, n_patches=4 if args.quick else 8)
        out("", "### Where the time goes", "", *lines)
    return 0


if __name__ == "__main__":
    sys.exit(main())
