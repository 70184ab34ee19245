"""Core engine benchmark: speed of MI/FNN/kNN and accuracy of the kernel predictor.

Prints markdown tables (the "Core engine" section of BENCHMARKS.md).
Run: .venv/bin/python benchmarks/bench_core.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from chaosynth.embedding import estimate_embedding  # noqa: E402
from chaosynth.embedding.fnn import false_nearest_neighbours  # noqa: E402
from chaosynth.embedding.mutual_info import delayed_mutual_information  # noqa: E402
from chaosynth.neighbours import knn  # noqa: E402
from chaosynth.predict import make_predictor  # noqa: E402
from signals import lorenz_x, paper_signals  # noqa: E402
from timing import best_of  # noqa: E402


def speed() -> None:
    x = lorenz_x(10_000)
    rows = []
    t, _ = best_of(lambda: delayed_mutual_information(x, 100))
    rows.append(("MI, lags 0..100, Lorenz x 10,000 samples", t))
    t, _ = best_of(lambda: false_nearest_neighbours(x, 17, 10), repeat=7)
    rows.append(("FNN, d 1..10, Lorenz x 10,000 samples, lag 17 (kd-tree path, default Theiler window 17)", t))
    t, _ = best_of(lambda: false_nearest_neighbours(x, 17, 10, theiler=0), repeat=7)
    rows.append(("same with theiler=0", t))
    px = np.random.default_rng(0).standard_normal((4096, 100)).cumsum(axis=1)

    def pixels():
        return estimate_embedding(px.T, keep_curves=False)

    t, est = best_of(pixels, repeat=5)
    rows.append(("lag + dimension of 4,096 series x 100 samples (random walks, a 64x64 clip's pixels)", t))
    from chaosynth.io.video import read_video

    clip = ROOT.parent / "shared" / "data" / "dynamic-textures" / "gpeyre-siims2014" / "fire5_exemplar.avi"
    if clip.exists():
        fr = read_video(clip, gray=True).frames[..., 0]
        real = fr.reshape(fr.shape[0], -1).astype(float)
        t, _ = best_of(lambda: estimate_embedding(real, keep_curves=False), repeat=5)
        rows.append(("lag + dimension of the 4,096 pixels of fire5 (64x64, 100 frames)", t))
    a = np.random.default_rng(1).standard_normal((500, 3000))
    t1, _ = best_of(lambda: knn(a, a, 10))
    from scipy.spatial import cKDTree

    t2, _ = best_of(lambda: cKDTree(a).query(a, k=10), repeat=2)
    rows.append(("exact 10-NN, 500 points x 3,000 dims: centred float64 matrix product", t1))
    rows.append(("same with scipy cKDTree", t2))
    print("| task | seconds (best of runs, 1 BLAS thread) |\n|---|---|")
    for name, t in rows:
        print(f"| {name} | {t:.3f} |")


def nrmse(pred: np.ndarray, truth: np.ndarray) -> float:
    return float(np.sqrt(np.mean((pred - truth) ** 2)) / truth.std())


def fig5() -> None:
    sig = paper_signals()
    variants = [
        ("paper: consistent=False, pull=1 (eq. 5 as written)", dict(consistent=False, branch=False, no_stall=False)),
        ("consistent delays", dict(branch=False, no_stall=False)),
        ("+ branch weighting (default)", dict()),
        ("+ local linear", dict(local_linear=True)),
        ("+ auto (LOO K, h)", dict(auto=True)),
        ("+ local linear + auto", dict(local_linear=True, auto=True)),
    ]
    print("\n| variant | sine | triangle | ramp | ramp, median abs error |\n|---|---|---|---|---|")
    for label, kw in variants:
        cells = []
        med = None
        for name in ("sine", "triangle", "ramp"):
            s = sig[name]
            f = make_predictor("kernel", **kw).fit(s[:200]).forecast(400)
            cells.append(f"{nrmse(f, s[200:600]):.3f}")
            if name == "ramp":
                med = float(np.median(np.abs(f - s[200:600])))
        print(f"| {label} | " + " | ".join(cells) + f" | {med:.4f} |")


def laser() -> None:
    from chaosynth.io.series import read_series

    x = read_series(ROOT / "samples" / "laser.dat").values
    ntr = 4000
    print(
        "\n| model (train 4,000 samples, 100 origins in 4,000..9,000) | lag, dim | NRMSE 1 step | NRMSE 10 steps |\n|---|---|---|---|"
    )
    sd = x[ntr:].std()
    pers = {1: [], 10: []}
    for label, kw in [
        ("kernel (default)", {}),
        ("kernel + local linear", dict(local_linear=True)),
        ("kernel + auto", dict(auto=True)),
    ]:
        p = make_predictor("kernel", **kw).fit(x[:ntr])
        err = {1: [], 10: []}
        for o in range(ntr, 9000, 50):
            f = p.forecast_from(x[:o], 10)
            for h in (1, 10):
                err[h].append(f[h - 1, 0] - x[o + h - 1, 0])
                if label.startswith("kernel (default)"):
                    pers[h].append(x[o - 1, 0] - x[o + h - 1, 0])
        r = {h: np.sqrt(np.mean(np.square(err[h]))) / sd for h in err}
        print(f"| {label} | {p.summary().layout.lags[0]}, {p.summary().layout.dims[0]} | {r[1]:.3f} | {r[10]:.3f} |")
    r = {h: np.sqrt(np.mean(np.square(pers[h]))) / sd for h in pers}
    print(f"| persistence (repeat last value) | - | {r[1]:.3f} | {r[10]:.3f} |")


def lag_rule() -> None:
    """Strict first minimum of MI against the flat-bottom rule, and the forecast error of each."""
    from series_data import benchmarks, score

    print(
        "\n| series (train; origins) | strict first minimum: lag, dim | NRMSE @1/@10/@50 "
        "| flat-bottom rule: lag, dim | NRMSE @1/@10/@50 | persistence @1/@10/@50 |\n|---|---|---|---|---|---|"
    )
    for name, (x, ntr, orig) in benchmarks().items():
        tr = x[:ntr, None]
        cells = [f"{name} ({ntr}; {len(orig)})"]
        for tol in (0.0, 2.0):
            est = estimate_embedding(tr, flat_tol=tol, keep_curves=False)
            p = make_predictor("kernel", local_linear=True, estimate=est).fit(tr)
            r = score(lambda h, s: p.forecast_from(h[:, None], s)[:, 0], x, ntr, orig)
            cells += [f"{est.lags[0]}, {est.dims[0]}", " / ".join(f"{v:.4f}" for v in r.values())]
        r = score(lambda h, s: np.repeat(h[-1], s), x, ntr, orig)
        cells.append(" / ".join(f"{v:.3f}" for v in r.values()))
        print("| " + " | ".join(cells) + " |")


def pixel_lags() -> None:
    """Per-pixel lags of the 64x64 clips (100 frames) under the strict and the flat-bottom rule."""
    from chaosynth.io.video import read_video

    d = ROOT.parent / "shared" / "data" / "dynamic-textures" / "gpeyre-siims2014"
    print(
        "\n| clip (64x64 grey pixels) | strict: median lag (mean), median dim | flat-bottom rule: median lag "
        "(mean), median dim | pixels whose lag / dim changed |\n|---|---|---|---|"
    )
    for f in sorted(d.glob("*.avi")):
        fr = read_video(f, gray=True).frames[..., 0]
        x = fr.reshape(fr.shape[0], -1).astype(float)
        e0, e1 = (estimate_embedding(x, keep_curves=False, flat_tol=tol) for tol in (0.0, 2.0))
        a = ~e0.constant
        cells = [f"{f.stem} ({fr.shape[0]} frames)"]
        for e in (e0, e1):
            cells.append(f"{np.median(e.lags[a]):.0f} ({e.lags[a].mean():.2f}), {np.median(e.dims[a]):.0f}")
        cells.append(f"{(e0.lags != e1.lags)[a].mean():.0%} / {(e0.dims != e1.dims)[a].mean():.0%}")
        print("| " + " | ".join(cells) + " |")


def startup() -> None:
    """Import time of chaosynth.embedding and wall time of `chaosynth series` on a 1,000-sample CSV."""
    import subprocess
    import tempfile

    from series_data import lorenz

    env = {**__import__("os").environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1"}
    py = sys.executable

    def wall(args, repeat=7, env=env):
        ts = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run([py, *args], env=env, check=True, capture_output=True)
            ts.append(time.perf_counter() - t0)
        return min(ts), float(np.median(ts))

    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "lorenz1000.csv"
        np.savetxt(csv, lorenz(1000)[:, None], delimiter=",", header="x", comments="")
        series = ["-m", "chaosynth.cli.main", "series", str(csv), "--steps", "100", "-o", str(Path(tmp) / "o.csv")]
        series += ["--force", "-q"]
        mi_fnn = [*series, "--select", "mi-fnn"]
        env_all = {k: v for k, v in env.items() if k != "OPENBLAS_NUM_THREADS"}
        rows = [
            ("python -c 'import numpy'", wall(["-c", "import numpy"])),
            ("python -c 'import chaosynth.embedding'", wall(["-c", "import chaosynth.embedding"])),
            (
                "chaosynth series lorenz1000.csv --steps 100 -o out.csv --select mi-fnn (start-up included)",
                wall(mi_fnn),
            ),
            (
                "same, OPENBLAS_NUM_THREADS unset (OpenBLAS starts its thread pool at import)",
                wall(mi_fnn, env=env_all),
            ),
            ("same with the default --select skill (and N_n, h)", wall(series, repeat=3)),
        ]
    print("\n| command | wall s, best of 7 (3 for skill) | median |\n|---|---|---|")
    for name, (b, med) in rows:
        print(f"| `{name}` | {b:.3f} | {med:.3f} |")


def skill() -> None:
    """MI/FNN choice against skill-based selection (and with N_n, h), on the series benchmarks."""
    from chaosynth.embedding.skill import select_by_skill
    from series_data import benchmarks, score

    opts = dict(local_linear=True)  # the series command's model
    print(
        "\n| series | selection | lag, dim (N_n, h) | held-out error | NRMSE @1 / @10 / @50 | selection s |"
        "\n|---|---|---|---|---|---|"
    )
    gm = {False: [], True: []}
    for name, (x, ntr, orig) in benchmarks().items():
        tr = x[:ntr, None]
        t0 = time.perf_counter()
        base = estimate_embedding(tr, keep_curves=False)
        t_base = time.perf_counter() - t0
        p = make_predictor("kernel", estimate=base, **opts).fit(tr)
        r0 = score(lambda h, s: p.forecast_from(h[:, None], s)[:, 0], x, ntr, orig)
        rows = []
        for kh in (False, True):
            t0 = time.perf_counter()
            sel = select_by_skill(tr, estimate=base, tune_kh=kh, model_options=opts)
            ts = time.perf_counter() - t0 + t_base
            p = make_predictor(
                "kernel", estimate=sel.estimate, **{**opts, "neighbours": sel.neighbours, "bandwidth": sel.bandwidth}
            ).fit(tr)
            r = score(lambda h, s: p.forecast_from(h[:, None], s)[:, 0], x, ntr, orig)
            gm[kh] += [np.log(r[h] / r0[h]) for h in r]
            rows.append(("skill, N_n and h too" if kh else "skill", sel, r, ts))
        print(
            f"| {name} | MI + FNN | {base.lags[0]}, {base.dims[0]} (8, 0.5) | {rows[0][1].base_score:.4f} | "
            + " / ".join(f"{v:.4f}" for v in r0.values())
            + f" | {t_base:.2f} |"
        )
        for label, sel, r, ts in rows:
            print(
                f"| | {label} | {sel.estimate.lags[0]}, {sel.estimate.dims[0]} ({sel.neighbours}, {sel.bandwidth:g}) | "
                f"{sel.score:.4f} | " + " / ".join(f"{v:.4f}" for v in r.values()) + f" | {ts:.2f} |"
            )
    for kh, v in gm.items():
        won = sum(1 for u in v if u < 0)
        print(
            f"\n{'skill + N_n, h' if kh else 'skill'} against MI + FNN: geometric mean of the NRMSE ratios "
            f"{np.exp(np.mean(v)):.2f}, lower in {won} of {len(v)} (series, horizon) cells"
        )


SECTIONS = {
    "skill": skill,
    "startup": startup,
    "speed": speed,
    "fig5": fig5,
    "laser": laser,
    "lag": lag_rule,
    "pixels": pixel_lags,
}

if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("sections", nargs="*", default=list(SECTIONS), help=f"any of {list(SECTIONS)} (default all)")
    args = ap.parse_args()
    with threadpool_limits(1):
        for sec in args.sections:
            SECTIONS[sec]()
