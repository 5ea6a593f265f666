"""The chasing obstacle as a case kind: parameters, simulator, judge, and its own mission method.

See :mod:`cases.chasers` for the family.
"""

from __future__ import annotations

import numpy as np

from abstraction import InputError, check_box
from cases.chasers.evasion import evasion_winning
from cases.chasers.rule import CHASER_MOVES, ChaserRule
from cases.kinds.base import CaseKind, box_inside
from cases.kinds.registry import register_case_kind
from cases.spec import MoverSpec
from cases.violations import RuleBroken

__all__ = ["ChaserKind", "register_chaser"]

#: Bytes per (robot cell, block position) pair at the evasion fixpoint's peak: W0, W1, the layer above's moves,
#: the new pair, the safe set and the shifted temporaries of one erosion, at one bit each (about a dozen arrays),
#: plus the unpacked boolean "inside" array built once (one byte).
_EVASION_BYTES_PER_PAIR = 2
#: Work: one (robot cell, block position) pair for one round of the fixpoint is a bit in about thirty word
#: operations; a budget of vertices allows this many pair-rounds per vertex (about 128 word-rounds).
_PAIR_ROUNDS_PER_VERTEX = 8192


class ChaserKind(CaseKind):
    """A block that chases the robot (module docstring).

    Parameters
    ----------
    name : str
        The registry name.
    moves : {"king", "rook"}
        Its offsets.
    half_speed : bool
        Stand still after every move, unless it spends one of ``case.count`` glitches.
    """

    waits_when_blocked = False
    face_exact = True
    methods = ("explicit",)

    def __init__(self, name: str, *, moves: str = "king", half_speed: bool = False) -> None:
        if moves not in CHASER_MOVES:
            raise InputError(f"moves must be one of {', '.join(CHASER_MOVES)}, got {moves!r}")
        self.name = name
        self.title = f"the chasing obstacle ({name})"
        self.moves = moves
        self.half_speed = bool(half_speed)
        self.parameters = frozenset({"movers", "count"} if half_speed else {"movers"})
        self.count_minimum = 0

    def check_parameters(self, world, *, region, movers, prefix):
        """One cell-aligned box, off the static obstacles; ``step`` (if given) one cell per axis.

        Parameters
        ----------
        world : World
            The world.
        region : None
            Not read (refused when given).
        movers : sequence of dict
            Exactly one.
        prefix : str
            For messages.

        Returns
        -------
        region : None
        movers : tuple of MoverSpec
        """
        if region is not None:
            raise InputError(f"{prefix}.region does not apply to {self.title}; its mover's region is where it roams")
        movers = list(movers or ())
        if len(movers) != 1:
            raise InputError(f"{prefix}.movers: {self.title} has exactly one obstacle, got {len(movers)}")
        mover = movers[0]
        if isinstance(mover, MoverSpec):
            mover = {"box": mover.box, "region": mover.region, "step": mover.step}
        if not isinstance(mover, dict) or set(mover) - {"box", "region", "step"} or "box" not in mover:
            raise InputError(f"{prefix}.movers[0] must be a table with box (and region, step)")
        ndim = world.ndim
        grid = world.grid
        box = check_box(mover["box"], ndim, f"{prefix}.movers[0].box")
        reg = grid.bounds.copy() if mover.get("region") is None else check_box(mover["region"], ndim,
                                                                                f"{prefix}.movers[0].region")
        w = grid.cell_width
        for name, b in (("box", box), ("region", reg)):
            rel = (b - grid.lo[:, None]) / w
            if not np.allclose(rel, np.round(rel), atol=1e-9):
                raise InputError(f"{prefix}.movers[0].{name} {b.tolist()} must be aligned to the cells "
                                 f"(multiples of {w:g} from the box X's corner)")
        if not box_inside(reg, grid.bounds) or not box_inside(box, reg):
            raise InputError(f"{prefix}.movers[0].box must lie in its region, and the region in X")
        step = np.full(ndim, w) if mover.get("step") is None else np.asarray(mover["step"], dtype=float)
        if step.shape != (ndim,) or not np.allclose(step, w):
            raise InputError(f"{prefix}.movers[0].step: {self.title} moves one cell per axis ({w:g}); "
                             f"got {np.asarray(mover.get('step')).tolist()}")
        if world.static_blocked[grid.blocked_by_boxes([box])].any():
            raise InputError(f"{prefix}.movers[0].box covers a static obstacle")
        return None, (MoverSpec(box, reg, step),)

    def explicit_rule(self, model) -> ChaserRule:
        """The kind's exact rule (:class:`ChaserRule`).

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        ChaserRule
        """
        return model.cached(f"chaser-rule-{self.name}", lambda: ChaserRule(self, model))

    def game_face(self, model):
        """No component face: the explicit rule is the game.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Raises
        ------
        NotImplementedError
            Always.
        """
        raise NotImplementedError(f"{self.title} has no game face; its explicit rule is exact")

    def step(self, model, rng, state, history):
        """A uniformly random legal change (the rule's own moves).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        rng : numpy Generator
            The random source.
        state : EnvState
            The state now.
        history : sequence of int
            Cells covered (not read).

        Returns
        -------
        ChaserState
        """
        rule = self.explicit_rule(model)
        _, words = rule.moves(rule.encode(state)[None, :])
        pick = words[int(rng.integers(0, words.shape[0]))]
        return rule.state_of(pick, state, state.changes + 1)

    def check_change(self, model, old, new, history, n_change):
        """The violation of a change (None when it is one of the rule's moves).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        old, new : EnvState
            The states before and after.
        history : sequence of int
            Cells covered.
        n_change : int
            1 for the first change.

        Returns
        -------
        Violation or None
        """
        rule = self.explicit_rule(model)
        _, words = rule.moves(rule.encode(old)[None, :])
        if (words[:, 0] == rule.encode(new)[0]).any():
            return None
        return RuleBroken(n_change, f"{self.title} cannot go from {old.movers[0].tolist()} to "
                                    f"{new.movers[0].tolist()} here")

    def solve_mission(self, model, compiled, max_vertices: int, max_bytes: int | None):
        """The evasion mission ``G !hit`` by :func:`evasion_winning` where it applies, else None.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        compiled : CompiledMission
            The mission.
        max_vertices : int
            Budget: (robot cell, position, layer) triples times fixpoint rounds.
        max_bytes : int or None
            Memory ceiling.

        Returns
        -------
        tuple or None
            ``(realizable, reason, work)`` (``realizable`` None: the budget
            or the memory ran out); None when the mission or the scenario is
            not the one it decides.
        """
        from cases.missions.ltl import Formula

        spec, world = model.spec, model.world
        only_hit = (compiled.guarantee_now == [Formula("!", (Formula("atom", name="hit"),))]
                    and not compiled.guarantee_init and not compiled.guarantee_next
                    and not compiled.guarantee_justice and not compiled.guarantee_persist
                    and not compiled.assumption_init and not compiled.assumption_now
                    and not compiled.assumption_next and not compiled.assumption_justice
                    and not compiled.inputs and not compiled.flags)
        if not only_hit or spec.schedule != "constant" or spec.period != 1 or world.static_blocked.any():
            return None
        rule = self.explicit_rule(model)
        if not rule.allowed.all():
            return None
        layers = rule.glitch_budget + 1 if self.half_speed else 1
        pairs = world.grid.n_cells * int(np.prod(rule.shape))
        need = pairs * _EVASION_BYTES_PER_PAIR
        if max_bytes is not None and need > max_bytes:
            return None, (f"the evasion arrays need {need / 2**20:,.0f} MiB, over the memory ceiling of "
                          f"{max_bytes / 2**20:,.0f} MiB"), 0
        won, rounds = evasion_winning(world.grid.shape, rule.shape, rule.region_lo, rule.size, self.moves,
                                      self.half_speed, rule.glitch_budget, world.start_cell,
                                      rule.initial_position, max_work=max_vertices * _PAIR_ROUNDS_PER_VERTEX, cells_per_round=pairs)
        if won is None:
            return None, (f"the evasion fixpoint passed its budget of {max_vertices * _PAIR_ROUNDS_PER_VERTEX:,} "
                          f"pair-rounds ({rounds} rounds)"), \
                rounds * pairs
        return bool(won), (f"evasion fixpoint on {pairs:,} (robot cell, block position) pairs, {layers} glitch "
                           f"layer{'s' if layers != 1 else ''}, {rounds} rounds"), rounds * pairs


def register_chaser(name: str, *, moves: str = "king", half_speed: bool = False) -> ChaserKind:
    """Register a :class:`ChaserKind` under ``name`` (replacing one of that name).

    Parameters
    ----------
    name : str
        The kind's name (``case.kind``).
    moves : {"king", "rook"}
        Its offsets.
    half_speed : bool
        Half speed with ``case.count`` glitches.

    Returns
    -------
    ChaserKind

    Examples
    --------
    >>> register_chaser("evasion-doc2", half_speed=True).parameters == frozenset({"movers", "count"})
    True
    >>> from cases import unregister_case_kind
    >>> unregister_case_kind("evasion-doc2")
    """
    return register_case_kind(ChaserKind(name, moves=moves, half_speed=half_speed), replace=True)
