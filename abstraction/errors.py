"""Errors for bad user input (worlds, scenarios, grids): ``ValueError`` subclasses."""

from __future__ import annotations

__all__ = ["InputError", "GameTooLargeError", "UnsupportedParameterError"]


class InputError(ValueError):
    """A world, scenario, grid or argument is invalid; the message names the field."""


class GameTooLargeError(InputError):
    """A game graph would not fit in the memory ceiling; raised before allocating."""


class UnsupportedParameterError(InputError):
    """A method cannot represent a parameter exactly (it refuses rather than ignore it)."""
