"""Phase-space reconstruction: lag (mutual information), dimension (FNN / Cao), delay matrices."""

from chaosynth.embedding.delay import CapReport, DelayLayout, cap_layout, embed, reconstruct, state_at
from chaosynth.embedding.estimate import EmbeddingEstimate, estimate_embedding
from chaosynth.embedding.fnn import cao_curves, choose_dim_cao, choose_dim_fnn, false_nearest_neighbours
from chaosynth.embedding.mutual_info import choose_lag, delayed_mutual_information
from chaosynth.embedding.skill import SELECT_METHODS, SkillSelection, select_by_skill

__all__ = [
    "CapReport",
    "DelayLayout",
    "cap_layout",
    "embed",
    "reconstruct",
    "state_at",
    "EmbeddingEstimate",
    "estimate_embedding",
    "cao_curves",
    "choose_dim_cao",
    "choose_dim_fnn",
    "false_nearest_neighbours",
    "choose_lag",
    "delayed_mutual_information",
    "SELECT_METHODS",
    "SkillSelection",
    "select_by_skill",
]
