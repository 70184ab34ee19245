"""Predictors: the kernel model and its baselines behind one interface."""

from chaosynth.predict.base import Predictor, available_methods, make_predictor, register

__all__ = ["Predictor", "available_methods", "make_predictor", "register"]
