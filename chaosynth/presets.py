"""Every default of chaosynth, in one place.

The library functions (:func:`chaosynth.texture.pipeline.synthesize_texture`,
:func:`chaosynth.mocap.pipeline.synthesize_motion`, :class:`chaosynth.params.PredictParams`),
the command-line options, ``chaosynth evaluate`` and ``configs/default.toml``
all read their defaults from here, so a library call and the command with the
same inputs use the same settings.  The measured values and how they were
chosen are in BENCHMARKS.md; the test ``tests/test_presets.py`` checks the
click options and ``configs/default.toml`` against this module.

This module is pure data (no numpy, no click).  The :class:`~chaosynth.params.PredictParams`
objects (:data:`TEXTURE_PARAMS`, :data:`MOCAP_PARAMS`, :data:`SERIES_PARAMS`)
are built on first use, so that ``chaosynth.params`` can take its own field
defaults from :data:`MODEL` without an import cycle.

The coherent texture renderer (``--method coherent``, the texture default)
keeps its own measured settings in :class:`chaosynth.texture.coherent.CoherentParams`
(:data:`COHERENT_PARAMS` is its default instance); the pipeline passes it the
patch grid, ``neighbours`` and a single given lag or dimension.

Examples
--------
>>> from chaosynth import presets
>>> presets.TEXTURE_PARAMS.method, presets.TEXTURE_PARAMS.bandwidth
('coherent', 0.25)
>>> presets.command_defaults("mocap")["neighbours"]
2
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from chaosynth.params import PredictParams
    from chaosynth.texture.coherent import CoherentParams

__all__ = [
    "MODEL", "MODEL_DEFAULTS", "MODEL_OPTIONS",
    "TEXTURE_METHOD", "TEXTURE_MODEL", "TEXTURE_STANDARDIZE", "KERNEL_PATCH", "KERNEL_OVERLAP", "TEXTURE_MIN_FRAMES",
    "MOCAP_MODEL", "MOCAP_STANDARDIZE", "MOCAP_MODEL_OPTIONS", "MOCAP_DETREND", "MOCAP_MIN_FRAMES", "MOCAP_FPS",
    "SERIES_MODEL", "SERIES_MIN_LENGTH",
    "EVAL_TRAIN_FRACTION", "EVAL_LENGTH",
    "TEXTURE_PARAMS", "MOCAP_PARAMS", "SERIES_PARAMS", "COHERENT_PARAMS",
    "COMMANDS", "command_defaults",
]  # fmt: skip

# --- the kernel model ---------------------------------------------------------------------------

#: The kernel model's settings as the paper gives them (section 3: N_n = 8 neighbours, a Gaussian
#: kernel of bandwidth 0.5 nearest-neighbour spacings, eq. 5 with consistent delay rows), plus the
#: estimation and scaling choices.  These are :class:`~chaosynth.params.PredictParams`' field
#: defaults and the base every command's defaults start from.
MODEL: dict[str, Any] = dict(
    method="kernel",
    neighbours=8,
    bandwidth=0.5,
    kernel="gaussian",
    univariate=False,
    lags=None,
    dims=None,
    max_lag=None,
    max_dim=10,
    dim_method="fnn",
    fnn_threshold=0.05,
    pull=1.0,
    local_linear=False,
    branch=True,
    consistent=True,
    auto=False,
    standardize="channel",
    n_components=20,
    seed=0,
)

#: The model options the commands share (``--method``, ``--neighbours``, ... ; click parameter
#: names: ``lag``/``dim`` for the ``lags``/``dims`` fields), at the paper's values.
MODEL_OPTIONS: dict[str, Any] = dict(
    method=MODEL["method"],
    neighbours=MODEL["neighbours"],
    bandwidth=MODEL["bandwidth"],
    kernel=MODEL["kernel"],
    univariate=MODEL["univariate"],
    lag=MODEL["lags"],
    dim=MODEL["dims"],
    dim_method=MODEL["dim_method"],
    pull=MODEL["pull"],
    local_linear=MODEL["local_linear"],
    consistent=MODEL["consistent"],
    auto=MODEL["auto"],
    seed=MODEL["seed"],
)

#: The subset a command may override with its own measured values (formerly
#: ``chaosynth.cli.options.MODEL_DEFAULTS``).
MODEL_DEFAULTS: dict[str, Any] = {
    k: MODEL_OPTIONS[k] for k in ("method", "neighbours", "bandwidth", "kernel", "pull", "local_linear", "consistent")
}

# --- texture ------------------------------------------------------------------------------------

#: The texture command's default method (BENCHMARKS.md, "Texture appearance"): patches show source
#: moments chosen by the chaotic model (:mod:`chaosynth.texture.coherent`).
TEXTURE_METHOD = "coherent"
#: Measured settings of the kernel model for textures (BENCHMARKS.md, "Texture settings"); with
#: ``method="coherent"`` only ``neighbours`` is used (source moments proposed per patch).
TEXTURE_MODEL: dict[str, Any] = dict(bandwidth=0.25, neighbours=8, pull=0.8, consistent=False)
#: Pixels are all intensities: no per-channel scaling before embedding.
TEXTURE_STANDARDIZE = "none"
#: Patch grid of the per-patch kernel forecast (``method="kernel"``): the paper's 25x25
#: neighbourhoods, overlapping by 10 (BENCHMARKS.md, "Texture settings").  ``coherent`` chooses its
#: grid from the clip (:func:`chaosynth.texture.moments.auto_patch`) unless given.
KERNEL_PATCH = 25
KERNEL_OVERLAP = 10
#: Fewest frames a clip needs to be modelled (or its delays estimated).
TEXTURE_MIN_FRAMES = 12

# --- motion capture -----------------------------------------------------------------------------

#: Kernel settings chosen for CMU walks (BENCHMARKS.md, "Motion capture"): few neighbours with a
#: narrow kernel (the attractor of a 2-3 stride clip is sparse, and averaging strides damps them),
#: pull 0.8 (loop seams blended over a few frames, state held near the attractor).
MOCAP_MODEL: dict[str, Any] = dict(neighbours=2, bandwidth=0.5, pull=0.8, local_linear=False)
#: Degrees kept as they are ("global"), so the big limbs, not the noisy near-still channels, choose
#: the neighbours.
MOCAP_STANDARDIZE = "global"
#: Extra kernel arguments for mocap: a short embedding span (3% of the clip: 9 frames of 316) leaves
#: rows for two whole strides, and ``loop`` makes the model cycle through all of them (see
#: :func:`chaosynth.mocap.pipeline.fit_series`) instead of settling into the last stride.
MOCAP_MODEL_OPTIONS: dict[str, Any] = {"max_span_fraction": 0.03, "loop": True}
#: Which encoded columns are levelled before modelling (:func:`chaosynth.mocap.pipeline.level_series`):
#: those whose linear trend spans more than 1.5 standard deviations over the clip -- the root height
#: on the tilted CMU floor, slow head turns -- so the continuation holds their last level.
MOCAP_DETREND = 1.5
#: Fewest input frames accepted (the embedding needs a few cycles' worth of rows).
MOCAP_MIN_FRAMES = 32
#: Frame rate of an AMC motion, which does not store it (CMU records at 120 Hz).
MOCAP_FPS = 120.0

# --- series -------------------------------------------------------------------------------------

#: The series command's own model settings (also used by ``analyze`` for its skill selection);
#: the lag/dimension selection defaults are :data:`chaosynth.embedding.skill.SERIES_SELECT` and
#: :data:`~chaosynth.embedding.skill.SERIES_TUNE_KH`.
SERIES_MODEL: dict[str, Any] = dict(local_linear=True)
#: Fewest samples a series needs to be embedded.
SERIES_MIN_LENGTH = 8

# --- evaluation ---------------------------------------------------------------------------------

#: The held-out split of every held-out figure (``chaosynth evaluate`` for every kind of input, and
#: ``mocap --held-out``): train on the first ``round(0.67 T)`` frames
#: (:func:`chaosynth.evaluation.protocol.split_point`).
EVAL_TRAIN_FRACTION = 0.67
#: Length of ``evaluate``'s long synthesis as a multiple of the input.
EVAL_LENGTH = 3.0

# --- per command --------------------------------------------------------------------------------

#: The commands that build a model, and their click defaults beyond :data:`MODEL_OPTIONS`.
COMMANDS: dict[str, dict[str, Any]] = {
    "texture": {"method": TEXTURE_METHOD, **TEXTURE_MODEL, "patch": None, "overlap": None},
    "mocap": {**MOCAP_MODEL, "standardize": MOCAP_STANDARDIZE},
    "series": {**SERIES_MODEL},
}


def command_defaults(name: str) -> dict[str, Any]:
    """The defaults of command ``name``'s model options (click parameter names).

    Parameters
    ----------
    name : {"texture", "mocap", "series", "batch"}
        ``batch`` runs the texture pipeline and has the texture defaults.

    Returns
    -------
    dict
        A fresh dict: :data:`MODEL_OPTIONS` updated with the command's own
        values (``texture`` adds ``patch``/``overlap``, ``None`` meaning
        "from the method"; ``mocap`` adds ``standardize``).

    Examples
    --------
    >>> command_defaults("texture")["bandwidth"]
    0.25
    >>> command_defaults("series")["local_linear"]
    True
    """
    key = "texture" if name == "batch" else name
    if key not in COMMANDS:
        raise KeyError(f"no preset for command {name!r} (presets: {', '.join(COMMANDS)}, batch)")
    return {**MODEL_OPTIONS, **COMMANDS[key]}


# --- PredictParams objects, built on first use --------------------------------------------------


def _build(name: str):
    from chaosynth.params import PredictParams

    if name == "TEXTURE_PARAMS":
        return PredictParams(method=TEXTURE_METHOD, **TEXTURE_MODEL, standardize=TEXTURE_STANDARDIZE)
    if name == "MOCAP_PARAMS":
        return PredictParams(**MOCAP_MODEL, standardize=MOCAP_STANDARDIZE)
    if name == "SERIES_PARAMS":
        return PredictParams(**SERIES_MODEL)
    from chaosynth.texture.coherent import CoherentParams

    return CoherentParams()


_LAZY = ("TEXTURE_PARAMS", "MOCAP_PARAMS", "SERIES_PARAMS", "COHERENT_PARAMS")

if TYPE_CHECKING:  # pragma: no cover
    #: The texture command's model (``method="coherent"``, the kernel settings of :data:`TEXTURE_MODEL`).
    TEXTURE_PARAMS: PredictParams
    #: The mocap command's model (:data:`MOCAP_MODEL`, ``standardize="global"``).
    MOCAP_PARAMS: PredictParams
    #: The series command's model (:data:`SERIES_MODEL`).
    SERIES_PARAMS: PredictParams
    #: The coherent renderer's measured settings.
    COHERENT_PARAMS: CoherentParams


def __getattr__(name: str):
    if name in _LAZY:
        value = _build(name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
