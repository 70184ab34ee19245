"""chaosynth: make short recordings of repetitive motion last as long as you like.

The numerical core (``chaosynth.embedding``, ``chaosynth.neighbours``,
``chaosynth.predict``) works on numpy arrays only; file formats live in
``chaosynth.io`` and ``chaosynth.mocap``; the command line in ``chaosynth.cli``.

The names below are importable from ``chaosynth`` itself.  Each one is loaded
from its home module on first use (PEP 562), so ``import chaosynth`` imports
neither numpy nor any submodule.

==========================  =====================================================
pipelines                   :func:`synthesize_texture` (``chaosynth texture``;
                            ``method="coherent"`` runs :func:`synthesize_coherent`,
                            the coherent renderer), :func:`synthesize_motion`,
                            :func:`synthesize_positions` (``chaosynth mocap``),
                            :func:`forecast_series` (``chaosynth series``),
                            :func:`make_predictor` and :class:`PredictParams`
                            (fit a model to a series, forecast it)
evaluation                  :func:`evaluate_video`, :func:`evaluate_motion`,
                            :func:`evaluate_series` (``chaosynth evaluate``)
analysis                    :func:`analyze_series`, :func:`analyze_video`
                            (``chaosynth analyze``), :func:`estimate_embedding`
                            (lag and dimension per channel),
                            :func:`select_by_skill` (by held-out forecast skill)
defaults                    :mod:`presets` (every default of every command)
readers and writers         :func:`read_video`, :func:`write_video`,
                            :func:`probe_video`, :func:`iter_video_frames`,
                            :class:`VideoWriter`, :class:`Clip`;
                            :func:`read_series`, :func:`write_series`;
                            :func:`read_asf`, :func:`read_amc`, :func:`write_amc`,
                            :func:`read_bvh`, :func:`write_bvh`,
                            :func:`write_bvh_like`
errors                      :class:`ChaosynthError` and its subclasses
                            :class:`ParameterError` (a bad argument) and
                            :class:`InputError` (a bad input file)
==========================  =====================================================

Examples
--------
>>> import chaosynth
>>> chaosynth.presets.TEXTURE_PARAMS.method
'coherent'
>>> issubclass(chaosynth.InputError, chaosynth.ChaosynthError)
True

Each exported function has an ``Examples`` section of its own (doctested by
``tests/test_doctests.py``), e.g. ``help(chaosynth.forecast_series)``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: Every name of the namespace and the module it is read from (its stable import path).
#: A name equal to the last part of its module's path is that module (``presets``).
_EXPORTS: dict[str, str] = {
    # pipelines
    "synthesize_texture": "chaosynth.texture.pipeline",
    "synthesize_coherent": "chaosynth.texture.coherent",
    "synthesize_motion": "chaosynth.mocap.pipeline",
    "synthesize_positions": "chaosynth.mocap.positions",
    "forecast_series": "chaosynth.forecast",
    "make_predictor": "chaosynth.predict",
    "PredictParams": "chaosynth.params",
    # evaluation
    "evaluate_video": "chaosynth.evaluation",
    "evaluate_motion": "chaosynth.evaluation",
    "evaluate_series": "chaosynth.evaluation",
    # analysis
    "analyze_series": "chaosynth.analysis",
    "analyze_video": "chaosynth.analysis",
    "estimate_embedding": "chaosynth.embedding",
    "select_by_skill": "chaosynth.embedding.skill",
    # defaults
    "presets": "chaosynth.presets",
    # readers and writers
    "Clip": "chaosynth.io.video",
    "VideoWriter": "chaosynth.io.video",
    "read_video": "chaosynth.io.video",
    "write_video": "chaosynth.io.video",
    "probe_video": "chaosynth.io.video",
    "iter_video_frames": "chaosynth.io.video",
    "read_series": "chaosynth.io.series",
    "write_series": "chaosynth.io.series",
    "read_asf": "chaosynth.mocap.formats.asf",
    "read_amc": "chaosynth.mocap.formats.amc",
    "write_amc": "chaosynth.mocap.formats.amc",
    "read_bvh": "chaosynth.mocap.formats.bvh",
    "write_bvh": "chaosynth.mocap.formats.bvh",
    "write_bvh_like": "chaosynth.mocap.formats.bvh",
    # errors
    "ChaosynthError": "chaosynth.errors",
    "ParameterError": "chaosynth.errors",
    "InputError": "chaosynth.errors",
}

__all__ = sorted(_EXPORTS)

if TYPE_CHECKING:  # pragma: no cover - for type checkers and editors; kept equal to _EXPORTS by a test
    from chaosynth import presets as presets
    from chaosynth.analysis import analyze_series as analyze_series, analyze_video as analyze_video
    from chaosynth.embedding import estimate_embedding as estimate_embedding
    from chaosynth.embedding.skill import select_by_skill as select_by_skill
    from chaosynth.errors import (
        ChaosynthError as ChaosynthError,
        InputError as InputError,
        ParameterError as ParameterError,
    )
    from chaosynth.evaluation import (
        evaluate_motion as evaluate_motion,
        evaluate_series as evaluate_series,
        evaluate_video as evaluate_video,
    )
    from chaosynth.forecast import forecast_series as forecast_series
    from chaosynth.io.series import read_series as read_series, write_series as write_series
    from chaosynth.io.video import (
        Clip as Clip,
        VideoWriter as VideoWriter,
        iter_video_frames as iter_video_frames,
        probe_video as probe_video,
        read_video as read_video,
        write_video as write_video,
    )
    from chaosynth.mocap.formats.amc import read_amc as read_amc, write_amc as write_amc
    from chaosynth.mocap.formats.asf import read_asf as read_asf
    from chaosynth.mocap.formats.bvh import (
        read_bvh as read_bvh,
        write_bvh as write_bvh,
        write_bvh_like as write_bvh_like,
    )
    from chaosynth.mocap.pipeline import synthesize_motion as synthesize_motion
    from chaosynth.mocap.positions import synthesize_positions as synthesize_positions
    from chaosynth.params import PredictParams as PredictParams
    from chaosynth.predict import make_predictor as make_predictor
    from chaosynth.texture.coherent import synthesize_coherent as synthesize_coherent
    from chaosynth.texture.pipeline import synthesize_texture as synthesize_texture


def __getattr__(name: str) -> Any:
    """Import ``name``'s module on first access and keep the value here (PEP 562)."""
    try:
        module_name = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    module = importlib.import_module(module_name)
    value = module if module_name == f"{__name__}.{name}" else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
