"""The peers' side of bench_peers.py: runs inside the separate .venv-peers (pyEDM, teaspoon), never the project's.

Usage: .venv-peers/bin/python benchmarks/peers_worker.py TASK [DATA.npy]; prints one JSON object.
Imports numpy, the peers, series_data.py and timing.py only (chaosynth is not installed in that environment).
"""

from __future__ import annotations

import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from series_data import benchmarks, lorenz, score  # noqa: E402
from timing import best_of  # noqa: E402

warnings.filterwarnings("ignore")


def task_mi() -> dict:
    from teaspoon.parameter_selection.MI_delay import MI_basic, MI_for_delay

    x = lorenz(10_000)
    t_loop, mi = best_of(lambda: [MI_basic(x[:-d], x[d:]) for d in range(1, 101)], 3)
    t_auto, tau = best_of(lambda: MI_for_delay(x), 3)
    return {
        "mi_lags_1_100_s": t_loop,
        "mi_for_delay_s": t_auto,
        "mi_for_delay_tau": int(tau),
        "mi_curve": [float(v) for v in mi],
    }


def task_fnn() -> dict:
    from teaspoon.parameter_selection.FNN_n import FNN_n

    x = lorenz(10_000)
    FNN_n(x, 17, maxDim=11, threshold=-1)  # first call imports scipy.spatial and matplotlib inside FNN_n
    t_full, (frac, _) = best_of(lambda: FNN_n(x, 17, maxDim=11, threshold=-1), 7)
    t_own, (_, dim) = best_of(lambda: FNN_n(x, 17), 7)
    return {
        "fnn_d1_10_s": t_full,
        "fnn_fractions": [float(v) / 100 for v in frac],
        "fnn_own_stop_s": t_own,
        "fnn_dim": int(dim),
    }


def task_pixels(path: str) -> dict:
    from teaspoon.parameter_selection.FNN_n import FNN_n
    from teaspoon.parameter_selection.MI_delay import MI_for_delay

    px = np.load(path)  # (4096, 100)
    FNN_n(px[0], 1)

    def run():
        lags, dims = [], []
        for s in px:
            if np.ptp(s) == 0:
                lags.append(1)
                dims.append(1)
                continue
            tau = max(1, MI_for_delay(s))
            lags.append(tau)
            dims.append(int(FNN_n(s, tau)[1]))
        return lags, dims

    t, (lags, dims) = best_of(run, 1)
    return {"pixels_s": t, "lags": lags, "dims": dims}


def _edm_forecaster(kind, train, lag, e, theta):
    import pandas as pd
    from pyEDM import Simplex, SMap

    span = lag * (e - 1)

    def forecast_from(history, steps):
        # library: the training rows only (targets inside it); the query: the true history up to the
        # origin, then each prediction appended and the next one predicted from it (iterated)
        ntr = train.size
        vals = list(np.concatenate([train, history[-(span + 1) :]]))
        out = []
        for _ in range(steps):
            df = pd.DataFrame({"time": np.arange(1, len(vals) + 1), "x": vals})
            kw = dict(
                dataFrame=df,
                columns="x",
                target="x",
                lib=f"1 {ntr - 1}",
                pred=f"{len(vals) - 1} {len(vals)}",
                E=e,
                tau=-lag,
                Tp=1,
                kdWorkers=1,
            )
            if kind == "simplex":
                r = Simplex(**kw)
            else:
                r = SMap(**kw, theta=theta)["predictions"]
            v = float(r["Predictions"].iloc[-1])
            out.append(v)
            vals.append(v)
        return np.array(out)

    return forecast_from


def task_forecast(lag_arg: str) -> dict:
    import pandas as pd
    from pyEDM import EmbedDimension, PredictNonlinear

    lag = int(lag_arg)
    out = {}
    x, ntr, orig = benchmarks(["lorenz"])["lorenz"]
    train = x[:ntr]
    df = pd.DataFrame({"time": np.arange(1, ntr + 1), "x": train})
    half = ntr // 2
    t0 = time.perf_counter()
    ed = EmbedDimension(
        dataFrame=df,
        columns="x",
        target="x",
        maxE=10,
        lib=f"1 {half}",
        pred=f"{half + 1} {ntr - 1}",
        tau=-lag,
        numProcess=1,
        showPlot=False,
    )
    e = int(ed["E"].iloc[int(np.argmax(ed["rho"].to_numpy()))])
    out["embed_dimension_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    pn = PredictNonlinear(
        dataFrame=df,
        columns="x",
        target="x",
        E=e,
        lib=f"1 {half}",
        pred=f"{half + 1} {ntr - 1}",
        tau=-lag,
        numProcess=1,
        showPlot=False,
    )
    theta = float(pn["theta"].iloc[int(np.argmax(pn["rho"].to_numpy()))])
    out["predict_nonlinear_s"] = time.perf_counter() - t0
    out["E"], out["theta"], out["tau"] = e, theta, -lag
    for kind in ("simplex", "smap"):
        t0 = time.perf_counter()
        r = score(_edm_forecaster(kind, train, lag, e, theta), x, ntr, orig)
        out[kind] = {"nrmse": {str(k): v for k, v in r.items()}, "seconds": time.perf_counter() - t0}
    return out


if __name__ == "__main__":
    task = sys.argv[1]
    fn = {"mi": task_mi, "fnn": task_fnn, "pixels": task_pixels, "forecast": task_forecast}[task]
    res = fn(*sys.argv[2:])
    print(json.dumps(res))
