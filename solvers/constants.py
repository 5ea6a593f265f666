"""Constants shared by every solver, defined once."""

from __future__ import annotations

__all__ = ["NO_MOVE", "PLAYER_PLANNER", "PLAYER_ENVIRONMENT"]

#: The one value meaning "no move" in every strategy array.
NO_MOVE: int = -1
#: Player 0, the planner (existential player).
PLAYER_PLANNER: int = 0
#: Player 1, the environment (universal player).
PLAYER_ENVIRONMENT: int = 1
