"""Errors raised by the solvers package (all are ``ValueError`` subclasses)."""

from __future__ import annotations

__all__ = ["SolverError", "InvalidGameError", "VerificationError", "PGSolverFormatError"]


class SolverError(ValueError):
    """Base class of every error the solvers package raises on bad input."""


class InvalidGameError(SolverError):
    """A game graph, vertex set or player argument is malformed."""


class VerificationError(SolverError):
    """A solution failed its certificate check; the message names the first bad vertex."""

    def __init__(self, message: str, vertex: int | None = None) -> None:
        super().__init__(message)
        self.vertex = vertex


class PGSolverFormatError(SolverError):
    """A PGSolver file is malformed; the message names the line."""
