"""Predictors: the kernel model and its baselines behind one interface."""

from chaosynth.predict.base import ModelSummary, Predictor, available_methods, make_predictor, register

__all__ = ["ModelSummary", "Predictor", "available_methods", "make_predictor", "register"]
