"""Gymnasium environments of parachute_env."""

from .descent import ParachuteDescentEnv

__all__ = ["ParachuteDescentEnv"]
