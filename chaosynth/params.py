"""Settings passed from the CLI (or a notebook) down to the pipelines, as frozen dataclasses."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

from chaosynth.presets import MODEL

if TYPE_CHECKING:  # pragma: no cover
    from chaosynth.predict.base import Predictor


@dataclass(frozen=True)
class PredictParams:
    """How to build the forecasting model.

    ``method`` names a registered predictor (``kernel`` or a baseline); the other
    fields configure the kernel model and are ignored by baselines except
    ``seed`` and ``n_components``.  The defaults are the paper's settings,
    :data:`chaosynth.presets.MODEL`; each command's measured settings are
    :data:`chaosynth.presets.TEXTURE_PARAMS`, :data:`~chaosynth.presets.MOCAP_PARAMS`
    and :data:`~chaosynth.presets.SERIES_PARAMS`.
    """

    method: str = MODEL["method"]
    neighbours: int = MODEL["neighbours"]
    bandwidth: float = MODEL["bandwidth"]
    kernel: str = MODEL["kernel"]
    univariate: bool = MODEL["univariate"]
    lags: tuple[int, ...] | None = MODEL["lags"]
    dims: tuple[int, ...] | None = MODEL["dims"]
    max_lag: int | None = MODEL["max_lag"]
    max_dim: int = MODEL["max_dim"]
    dim_method: str = MODEL["dim_method"]
    fnn_threshold: float = MODEL["fnn_threshold"]
    pull: float = MODEL["pull"]
    local_linear: bool = MODEL["local_linear"]
    branch: bool = MODEL["branch"]
    consistent: bool = MODEL["consistent"]
    auto: bool = MODEL["auto"]
    standardize: str = MODEL["standardize"]
    n_components: int = MODEL["n_components"]
    seed: int = MODEL["seed"]

    def kernel_options(self) -> dict[str, Any]:
        """These settings as :class:`~chaosynth.predict.kernel.KernelPredictor` keyword arguments (without ``method`` and ``n_components``)."""
        d = asdict(self)
        for k in ("method", "n_components"):
            d.pop(k)
        return d

    def build(self, **overrides: Any) -> Predictor:
        """A fresh, unfitted predictor for these settings."""
        from chaosynth.predict import make_predictor

        opts: dict[str, Any]
        if self.method == "kernel":
            opts = self.kernel_options()
            opts.update(overrides)
            return make_predictor("kernel", **opts)
        opts = {}
        if self.method in ("lds", "lds-stable", "lds-noisefree", "lds-det", "pca-ar"):
            opts["n_components"] = self.n_components
        if self.method not in ("loop", "last"):
            opts["seed"] = self.seed
        return make_predictor(self.method, **opts)


@dataclass(frozen=True)
class TextureParams:
    """Texture synthesis settings: the arguments of :func:`chaosynth.texture.pipeline.synthesize_texture` in one bundle.

    ``patch``/``overlap`` ``None``: from the content for ``coherent``,
    :data:`~chaosynth.presets.KERNEL_PATCH`/:data:`~chaosynth.presets.KERNEL_OVERLAP`
    for ``kernel``; ``predict`` defaults to :data:`chaosynth.presets.TEXTURE_PARAMS`.
    """

    frames: int
    patch: int | None = None
    overlap: int | None = None
    gray: bool = False
    start: int | None = None
    continuation_only: bool = False
    jobs: int | None = None
    predict: PredictParams = field(default_factory=lambda: _texture_params())


def _texture_params() -> PredictParams:
    from chaosynth import presets

    return presets.TEXTURE_PARAMS
