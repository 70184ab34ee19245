"""chaosynth side by side with the peers a nonlinear-dynamics user would pick instead (the "Peers" section
of BENCHMARKS.md).

Run: `make bench-peers` (creates .venv-peers with pyEDM, teaspoon and nolds, never touching .venv), or
`.venv/bin/python benchmarks/bench_peers.py --peers-python .venv-peers/bin/python`.
chaosynth runs in this process, each peer task in its own process of the peers' environment
(benchmarks/peers_worker.py); one BLAS thread everywhere, kd-tree and pool workers pinned to 1; best of
several runs. Every figure is given with its ratio to the peer's in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from chaosynth.embedding import estimate_embedding  # noqa: E402
from chaosynth.embedding.fnn import false_nearest_neighbours  # noqa: E402
from chaosynth.embedding.mutual_info import choose_lag, delayed_mutual_information  # noqa: E402
from chaosynth.predict import make_predictor  # noqa: E402
from series_data import benchmarks, lorenz, score  # noqa: E402
from timing import best_of  # noqa: E402

ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def peer(python: str, *args) -> dict:
    env = {**os.environ, **ONE_THREAD}
    env.pop("PYTHONPATH", None)
    r = subprocess.run(
        [python, str(ROOT / "benchmarks" / "peers_worker.py"), *map(str, args)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(r.stdout.strip().splitlines()[-1])


def nolds_status(python: str) -> str:
    env = {**os.environ, **ONE_THREAD}
    env.pop("PYTHONPATH", None)
    r = subprocess.run(
        [python, "-c", "import nolds; print(nolds.__version__ if hasattr(nolds, '__version__') else 'ok')"],
        env=env,
        capture_output=True,
        text=True,
    )
    if r.returncode == 0:
        return "imports"
    return "does not import here: " + (r.stderr.strip().splitlines() or ["?"])[-1]


def fnn_alternating(python: str, x: np.ndarray, rounds: int = 9) -> list[float] | None:
    """Best times of chaosynth's FNN (default window, theiler=0) and teaspoon's, run in turn in this process.

    On a shared machine the load changes between processes; in turn, both see the same.  teaspoon's
    module file (numpy + scipy only) is loaded from the peers' environment; nothing is installed here.
    """
    import importlib.util

    r = subprocess.run(
        [python, "-c", "import teaspoon.parameter_selection.FNN_n as m; print(m.__file__)"],
        capture_output=True,
        text=True,
        env={**os.environ, **ONE_THREAD},
    )
    if r.returncode != 0:
        return None
    spec = importlib.util.spec_from_file_location("teaspoon_fnn", r.stdout.strip())
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.FNN_n(x, 17, maxDim=11, threshold=-1)
    best = [np.inf, np.inf, np.inf]
    for _ in range(rounds):
        for i, fn in enumerate(
            (
                lambda: false_nearest_neighbours(x, 17, 10),
                lambda: false_nearest_neighbours(x, 17, 10, theiler=0),
                lambda: mod.FNN_n(x, 17, maxDim=11, threshold=-1),
            )
        ):
            t0 = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def fire5_pixels() -> np.ndarray | None:
    from chaosynth.io.video import read_video

    clip = ROOT.parent / "shared" / "data" / "dynamic-textures" / "gpeyre-siims2014" / "fire5_exemplar.avi"
    if not clip.exists():
        return None
    fr = read_video(clip, gray=True).frames[..., 0]
    return fr.reshape(fr.shape[0], -1).astype(float)  # (100, 4096)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--peers-python", default=str(ROOT / ".venv-peers" / "bin" / "python"))
    args = ap.parse_args()
    py = args.peers_python
    if not Path(py).exists():
        print(f"(peers not measured: {py} does not exist; `make bench-peers` creates it)")
        return
    x = lorenz(10_000)
    print("Lorenz x (RK4, dt 0.01), 10,000 samples unless said; one BLAS thread; times best of runs.\n")

    # --- MI
    t_mi, mi = best_of(lambda: delayed_mutual_information(x, 100), 7)
    lag = int(choose_lag(mi, n_samples=x.size).lags[0])
    p = peer(py, "mi")
    print("| mutual information | chaosynth s | teaspoon s | ratio (chaosynth / teaspoon) |\n|---|---|---|---|")
    print(
        f"| lags 1..100 (chaosynth: all series at once, 16 boxes; teaspoon: `MI_basic` per lag, Sturges bins on ranks) "
        f"| {t_mi:.4f} | {p['mi_lags_1_100_s']:.4f} | {t_mi / p['mi_lags_1_100_s']:.3f} |"
    )
    print(
        f"| the lag each picks (chaosynth: flat-bottom first minimum over 100 lags; teaspoon: `MI_for_delay`, "
        f"stops at the first rise) | {lag} ({t_mi:.4f} s) | {p['mi_for_delay_tau']} ({p['mi_for_delay_s']:.4f} s) "
        f"| {t_mi / p['mi_for_delay_s']:.3f} |"
    )

    # --- FNN
    t_def, f_def = best_of(lambda: false_nearest_neighbours(x, 17, 10), 7)
    t_0, _ = best_of(lambda: false_nearest_neighbours(x, 17, 10, theiler=0), 7)
    f15 = false_nearest_neighbours(x, 17, 10, rtol=15.0, theiler=0)[0]
    p = peer(py, "fnn")
    tf = p["fnn_d1_10_s"]
    diff = np.nanmax(np.abs(np.asarray(p["fnn_fractions"]) - f15[: len(p["fnn_fractions"])]))
    print("\n| FNN, d 1..10 at lag 17 | chaosynth s | teaspoon `FNN_n` s | ratio |\n|---|---|---|---|")
    print(
        f"| default Theiler window (the lag) / teaspoon (none: nearest other point) | {t_def:.3f} | {tf:.3f} | {t_def / tf:.2f} |"
    )
    print(f"| `theiler=0` | {t_0:.3f} | {tf:.3f} | {t_0 / tf:.2f} |")
    print(f"| teaspoon's own stop (10% threshold: d 1..2) | - | {p['fnn_own_stop_s']:.3f} | - |")
    ab = fnn_alternating(py, x)
    if ab is not None:
        print(
            f"| alternating in one process, 9 rounds (teaspoon's `FNN_n.py` read from the peers' environment): "
            f"default Theiler window | {ab[0]:.3f} | {ab[2]:.3f} | {ab[0] / ab[2]:.2f} |"
        )
        print(f"| same, `theiler=0` | {ab[1]:.3f} | {ab[2]:.3f} | {ab[1] / ab[2]:.2f} |")
    print(
        f"\nFNN fractions at Rtol 15, theiler 0, against teaspoon's: largest difference {diff:.4f} "
        f"(d 1..3: chaosynth {np.round(f15[:3], 4).tolist()}, teaspoon {np.round(p['fnn_fractions'][:3], 4).tolist()})."
    )

    # --- 4,096 pixel series
    px = fire5_pixels()
    if px is not None:
        t_px, est = best_of(lambda: estimate_embedding(px, keep_curves=False), 5)
        with tempfile.TemporaryDirectory() as tmp:
            f = Path(tmp) / "px.npy"
            np.save(f, np.ascontiguousarray(px.T))
            p = peer(py, "pixels", f)
        tl, td = np.asarray(p["lags"]), np.asarray(p["dims"])
        print(
            "\n| lag + dimension of the 4,096 fire5 pixels (64x64, 100 frames) | chaosynth s | teaspoon s | ratio |"
            "\n|---|---|---|---|"
        )
        print(
            f"| chaosynth batched `estimate_embedding` / teaspoon `MI_for_delay` + `FNN_n` looped | {t_px:.3f} | "
            f"{p['pixels_s']:.3f} | {t_px / p['pixels_s']:.3f} |"
        )
        print(
            f"\nMedian lag {np.median(est.lags):.0f} / {np.median(tl):.0f}, median dimension {np.median(est.dims):.0f} / "
            f"{np.median(td):.0f} (chaosynth / teaspoon); per pixel they agree on {np.mean(est.lags == tl):.0%} of "
            f"the lags and {np.mean(est.dims == td):.0%} of the dimensions."
        )

    # --- forecasts
    xs, ntr, orig = benchmarks(["lorenz"])["lorenz"]
    tr = xs[:ntr, None]
    rows = []
    for label, kw in [
        ("chaosynth kernel, MI+FNN choice (`--select mi-fnn`)", dict(local_linear=True)),
        (
            "chaosynth kernel, skill choice with N_n, h (`series` default)",
            dict(local_linear=True, select="skill", select_options={"tune_kh": True}),
        ),
    ]:
        t0 = time.perf_counter()
        m = make_predictor("kernel", **kw).fit(tr)
        t_fit = time.perf_counter() - t0
        t0 = time.perf_counter()
        r = score(lambda h, s: m.forecast_from(h[:, None], s)[:, 0], xs, ntr, orig)
        ms = m.summary()
        detail = f"lag {ms.layout.lags[0]}, dim {ms.layout.dims[0]}, N_n {ms.neighbours}, h {ms.bandwidth:g}"
        rows.append((label, detail, r, t_fit + time.perf_counter() - t0))
    r = score(lambda h, s: np.repeat(h[-1], s), xs, ntr, orig)
    rows.append(("persistence", "-", r, 0.0))
    p = peer(py, "forecast", 17)
    edm = [
        (f"pyEDM Simplex (E {p['E']} by `EmbedDimension`, tau {p['tau']})", p["simplex"]),
        (f"pyEDM S-map (theta {p['theta']:g} by `PredictNonlinear`, E {p['E']})", p["smap"]),
    ]
    smap = p["smap"]["nrmse"]
    print(
        f"\n| forecast, train 0..{ntr - 1}, {len(orig)} origins in {orig[0]}..{orig[-1]}, iterated | setting | NRMSE @1 / @10 / @50 "
        "| ratio to S-map @1 / @10 / @50 | seconds (fit + forecasts) |\n|---|---|---|---|---|"
    )
    for label, detail, r, t in rows:
        ratio = " / ".join(f"{r[h] / smap[str(h)]:.2f}" for h in r)
        print(f"| {label} | {detail} | " + " / ".join(f"{v:.4f}" for v in r.values()) + f" | {ratio} | {t:.1f} |")
    for label, res in edm:
        n = res["nrmse"]
        ratio = " / ".join(f"{n[h] / smap[h]:.2f}" for h in n)
        extra = p["embed_dimension_s"] + (p["predict_nonlinear_s"] if "S-map" in label else 0.0)
        print(
            f"| {label} | library = training rows | "
            + " / ".join(f"{v:.4f}" for v in n.values())
            + f" | {ratio} | {res['seconds'] + extra:.1f} |"
        )
    print(f"\nnolds: {nolds_status(py)}; it has no mutual information or FNN to compare.")


if __name__ == "__main__":
    with threadpool_limits(1):
        main()
