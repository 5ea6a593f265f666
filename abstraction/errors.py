"""Errors for bad user input (worlds, scenarios, grids): ``ValueError`` subclasses."""

from __future__ import annotations

__all__ = ["InputError", "GameTooLargeError", "UnsupportedParameterError", "MemoryCeilingExceeded"]


class InputError(ValueError):
    """A world, scenario, grid or argument is invalid; the message names the field."""


class GameTooLargeError(InputError):
    """A game graph would not fit in the memory ceiling; raised before allocating."""


class UnsupportedParameterError(InputError):
    """A method cannot represent a parameter exactly (it refuses rather than ignore it)."""


class MemoryCeilingExceeded(GameTooLargeError):
    """A structural method's tables would not fit in the memory ceiling (raised before they are allocated).

    Parameters
    ----------
    method : str
        Whose tables.
    need, max_bytes : int
        The estimate and the ceiling, in bytes.
    """

    def __init__(self, method: str, need: int, max_bytes: int) -> None:
        super().__init__(f"{method} needs about {need / 2**30:.2f} GiB, over the ceiling of {max_bytes / 2**30:.2f} GiB")
        self.method, self.need, self.max_bytes = method, int(need), int(max_bytes)
