"""Settings passed from the CLI (or a notebook) down to the pipelines, as frozen dataclasses."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from chaosynth.predict import make_predictor
from chaosynth.predict.base import Predictor


@dataclass(frozen=True)
class PredictParams:
    """How to build the forecasting model.

    ``method`` names a registered predictor (``kernel`` or a baseline); the other
    fields configure the kernel model and are ignored by baselines except
    ``seed`` and ``n_components``.
    """

    method: str = "kernel"
    neighbours: int = 8
    bandwidth: float = 0.5
    kernel: str = "gaussian"
    univariate: bool = False
    lags: tuple[int, ...] | None = None
    dims: tuple[int, ...] | None = None
    max_lag: int | None = None
    max_dim: int = 10
    dim_method: str = "fnn"
    fnn_threshold: float = 0.05
    pull: float = 1.0
    local_linear: bool = False
    branch: bool = True
    consistent: bool = True
    auto: bool = False
    standardize: str = "channel"
    n_components: int = 20
    seed: int = 0

    def kernel_options(self) -> dict:
        d = asdict(self)
        for k in ("method", "n_components"):
            d.pop(k)
        return d

    def build(self, **overrides) -> Predictor:
        """A fresh, unfitted predictor for these settings."""
        if self.method == "kernel":
            opts = self.kernel_options()
            opts.update(overrides)
            return make_predictor("kernel", **opts)
        opts: dict = {}
        if self.method in ("lds", "lds-stable", "lds-noisefree", "lds-det", "pca-ar"):
            opts["n_components"] = self.n_components
        if self.method not in ("loop", "last"):
            opts["seed"] = self.seed
        return make_predictor(self.method, **opts)


@dataclass(frozen=True)
class TextureParams:
    """Texture synthesis settings (see ``chaosynth.texture.pipeline``)."""

    frames: int
    patch: int = 25
    overlap: int = 6
    gray: bool = False
    start: int | None = None
    continuation_only: bool = False
    jobs: int | None = None
    predict: PredictParams = field(default_factory=lambda: PredictParams(standardize="none"))
