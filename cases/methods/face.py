"""The product game on a kind's game face: ``face-product`` (explicit CSR) and ``bitset`` (bit rows).

The face over-approximates the simulator (DESIGN.md, "two faces"): the
planner winning there wins the real case (with the face's minimax as an
upper bound, exact where the face is: :attr:`cases.CaseKind.face_exact`);
the environment winning there is a real counterexample only when its play
replays under the simulator's rule, which the driver checks.  A kind that
refines its face (case 4) does so here, driven by the replay's typed
violation (:meth:`cases.CaseKind.refine`).  The product models a constant
period only.
"""

from __future__ import annotations

import time

from abstraction import GameTooLargeError, InputError, UnsupportedParameterError, bitset_applies, \
    estimate_product_size
from cases.methods.protocol import (
    Budget, MethodResult, NoCertificate, NotApplicable, ParameterRefused, Proves, ScheduleRefused, ShapeRefused,
    SolvingMethod, Status,
)
from cases.methods.registry import register_method

__all__ = ["FaceProductMethod", "BitsetMethod", "face_of"]


def face_of(model):
    """The kind's game face of ``model``, built once per model.

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    EnvModel
    """
    return model.cached("game-face", lambda: model.rules.game_face(model))


def _face_refusal(method: str, model):
    """Why the face product cannot represent the model (schedule, or no finite face)."""
    rules = model.rules
    if model.spec.schedule != "constant" and rules.schedule_matters(model):
        return ScheduleRefused(method, model.spec.schedule, "a constant period (the product game on the face)")
    try:
        face_of(model)
    except (GameTooLargeError, InputError, NotImplementedError) as exc:
        return ShapeRefused(method, needs=f"a face that fits ({exc})")
    return None


def _result(method: SolvingMethod, model, solved, t0: float) -> MethodResult:
    """A product solution as a method result (steps exact where the face is)."""
    status = Status.WINNABLE if solved.winnable else Status.NOT_WINNABLE
    fields = dict(product=solved, vertices=solved.vertices, edges=solved.edges, build_seconds=solved.build_seconds,
                  solve_seconds=solved.solve_seconds, refinement=solved.refinement, reason=solved.reason,
                  work=solved.vertices)
    if solved.winnable:
        steps = solved.start_moves
        exact = model.rules.face_exact and solved.refinement is None
        return method.result(status, steps_lower=steps if exact else None, steps_upper=steps,
                             strategy=solved.strategy_object(), observe=solved.observer(model.rules), **fields)
    return method.result(status, **fields)


#: Why a loss on a face that over-approximates the environment proves nothing (face-product's unknown).
_OVER_APPROXIMATED = ("its environment wins the face game and the play replays under the simulator's rule against the "
                      "best-effort robot, but the face gives the environment moves the real case lacks, so that is "
                      "no proof against every robot")


class FaceProductMethod(SolvingMethod):
    """The explicit product game on the kind's face (module docstring)."""

    name = "face-product"
    description = "the product game on the kind's game face, constant period (a loss only where the face is exact)"
    proves = Proves(frozenset({"winnable", "not winnable"}), "upper bound")
    work_unit = "vertices"

    def applies(self, model):
        # A constant period (or a kind whose schedule does not matter) and a face that fits.
        return _face_refusal(self.name, model)

    def estimate_bytes(self, model) -> int:
        # The product's own guard (before allocating).
        world = model.world
        return estimate_product_size(face_of(model), world.grid, world.static_blocked, model.spec.period).bytes

    def solve(self, model, budget: Budget) -> MethodResult:
        # The product game, refined while the kind refines a spurious play's violation.
        t0 = time.perf_counter()
        rules = model.rules
        solved = None
        start = rules.initial_refinement(model, budget.max_bytes)
        if start is not None:
            try:
                solved = rules.solve_product(model, method="explicit", max_bytes=budget.max_bytes, refinement=start)
            except GameTooLargeError:
                solved = None  # the estimate was a guess from the coarse face; the real guard refused
        if solved is None:
            solved = rules.solve_product(model, method="explicit", max_bytes=budget.max_bytes)
        result = _result(self, model, solved, t0)
        if start is not None and solved.refinement is not None:
            result = result.with_(reason=(result.reason + "; " if result.reason else "")
                                  + f"solved on the face whose anchors divide every step (refinement {start})")
        refinement, rounds = solved.refinement, 0
        while result.status is Status.NOT_WINNABLE:
            from cases.replay import check_counterexample

            play = check_counterexample(model, result)
            if play is not None and not play.spurious and not rules.face_exact:
                # one play against the best-effort robot replays; but the face gives the environment moves the
                # real case lacks, so another robot may still win: no proof of a loss
                return self.unknown(NoCertificate(self.name, _OVER_APPROXIMATED), replay=play, product=solved,
                                    refinement=solved.refinement, vertices=solved.vertices, edges=solved.edges,
                                    build_seconds=solved.build_seconds, solve_seconds=solved.solve_seconds)
            if play is None or not play.spurious:
                return result.with_(replay=play)
            nxt = rules.refine(model, refinement, play.violation)
            if nxt is None:
                return result.with_(replay=play)
            del solved, result
            try:
                solved = rules.solve_product(model, method="explicit", max_bytes=budget.max_bytes, refinement=nxt)
            except GameTooLargeError as exc:
                from cases.methods.protocol import SpuriousCounterexample

                return self.unknown(SpuriousCounterexample(self.name, play.violation),
                                    reason=f"its counterexample is spurious ({play.violation}) and the refined face "
                                           f"would not fit: {exc}", replay=play)
            refinement, rounds = nxt, rounds + 1
            result = _result(self, model, solved, t0)
            result = result.with_(reason=(result.reason + "; " if result.reason else "")
                                  + f"after {rounds} refinement{'s' if rounds != 1 else ''} of the face ({nxt})")
        return result


class BitsetMethod(SolvingMethod):
    """The product game against one one-cell mover as bit rows, no edge stored (module docstring)."""

    name = "bitset"
    description = "the face's product game as bit rows over (mover cell, agent cell): one one-cell mover, T = 1"
    proves = Proves(frozenset({"winnable", "not winnable"}), "upper bound")
    work_unit = "vertices"

    def applies(self, model):
        # The face product's conditions, and bitset_applies on the face.
        refusal = _face_refusal(self.name, model)
        if refusal is not None:
            return refusal
        if model.spec.period != 1:
            return ParameterRefused(self.name, "period", model.spec.period, "T = 1")
        world = model.world
        why = bitset_applies(face_of(model), world.grid, world.static_blocked, model.spec.period)
        return NotApplicable(self.name, why.removeprefix("the bitset method does not apply: ")) if why else None

    def solve(self, model, budget: Budget) -> MethodResult:
        # The bitset attractor; its counter-strategy is the explicit game's, so a loss is replayed on that one.
        t0 = time.perf_counter()
        try:
            solved = model.rules.solve_product(model, method="bitset", max_bytes=budget.max_bytes)
        except (GameTooLargeError, UnsupportedParameterError) as exc:
            return self.unknown(ShapeRefused(self.name, needs=str(exc)))
        if solved.winnable is False:
            try:  # the counterexample needs both strategies: the explicit game of the same face
                full = model.rules.solve_product(model, method="explicit", max_bytes=budget.max_bytes)
            except GameTooLargeError as exc:
                return self.unknown(ShapeRefused(self.name, needs=f"the explicit game for its counterexample ({exc})"))
            return _result(self, model, full, t0).with_(method=self.name)
        return _result(self, model, solved, t0)


register_method(FaceProductMethod)
register_method(BitsetMethod)
