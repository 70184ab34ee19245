"""matplotlib for every chaosynth figure: imported lazily with the Agg backend, PNGs written atomically."""

from __future__ import annotations

from chaosynth.io.atomic import atomic_path

__all__ = ["_plt", "_save"]


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    _plt().close(fig)
