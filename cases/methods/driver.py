"""The one driver of every case kind: its methods tried in order, refusals collected, answers checked.

``solve_with_methods(kind, model, method, budget)``:

* ``method="auto"``: for each method the kind lists (:attr:`cases.CaseKind.methods`),
  a typed refusal (:meth:`SolvingMethod.applies`) or a memory estimate over
  the ceiling is noted and the next method tried; otherwise the method
  runs.  The first definite answer is returned.  When its steps are only
  bounds, the methods after it that prove exact steps are still tried
  (within the same budget), and the first exact one tightens them; two
  methods that disagree on the verdict are a bug, raised as such.  When no
  method decides, the answer is *unknown*, with every refusal and the
  tightest bounds any method found.
* ``method=NAME``: that method only; a method the kind does not list, a
  refusal, or a memory estimate over the ceiling is an error naming why
  (:class:`MethodRefusedError`, :class:`abstraction.GameTooLargeError`).

Every *not winnable* answer is replayed under the simulator's own rule
(:func:`cases.replay.check_counterexample`); a spurious one becomes
unknown, saying which rule it broke.  Every answer's steps are bounds of
the real minimax: never below the static shortest path.
"""

from __future__ import annotations

from abstraction import GameTooLargeError, grid_distances
from cases.methods.protocol import (
    Budget, MemoryRefused, ceiling_of, MethodRefusedError, MethodResult, NoCertificate, NotListed, Refusal, SolvingMethod,
    SpuriousCounterexample, Status,
)
from cases.methods.registry import get_method

__all__ = ["solve_with_methods", "static_lower_bound", "MethodsDisagreeError"]


class MethodsDisagreeError(RuntimeError):
    """Two methods proved opposite verdicts for one model: a bug in one of them.

    Parameters
    ----------
    first, second : MethodResult
        The two answers.
    """

    def __init__(self, first: MethodResult, second: MethodResult) -> None:
        super().__init__(f"solving methods disagree: {first.method} says {first.status.value}, "
                         f"{second.method} says {second.status.value}")
        self.first, self.second = first, second


def static_lower_bound(model) -> int:
    """The static world's shortest path from the start: every play needs at least this many moves (-1: walled off).

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    int
    """
    world = model.world
    return int(grid_distances(world.grid, world.static_blocked, world.goal_cell)[world.start_cell])


def _bounded(result: MethodResult, lower: int) -> MethodResult:
    """The result with its steps as bounds of the real minimax (never below the static shortest path)."""
    if result.status is Status.NOT_WINNABLE:
        return result.with_(steps_lower=None, steps_upper=None)
    lo = result.steps_lower
    lo = lower if lo is None else max(int(lo), lower)
    hi = result.steps_upper
    if result.status is Status.WINNABLE and hi is not None and hi < lo:
        raise RuntimeError(f"{result.method}: its bound {hi} is below the static shortest path {lo}")
    return result.with_(steps_lower=lo if lower >= 0 else result.steps_lower, steps_upper=hi)


def _run(method: SolvingMethod, model, budget: Budget, lower: int) -> MethodResult:
    """Run one method; a not-winnable answer stands only when its counterexample replays as real."""
    result = method.solve(model, budget)
    if result.method != method.name:
        result = result.with_(method=method.name)
    if result.status is Status.NOT_WINNABLE:
        from cases.replay import check_counterexample

        play = result.replay if result.replay is not None else check_counterexample(model, result)
        if play is None:
            result = method.unknown(NoCertificate(method.name, "its environment win carries no counter-strategy "
                                                               "to replay"), steps_lower=lower)
        elif play.spurious:
            result = method.unknown(SpuriousCounterexample(method.name, play.violation), steps_lower=lower,
                                    product=result.product, refinement=result.refinement, vertices=result.vertices,
                                    edges=result.edges, build_seconds=result.build_seconds,
                                    solve_seconds=result.solve_seconds, replay=play)
        else:
            result = result.with_(replay=play)
    return _bounded(result, lower)


def _refusal(method: SolvingMethod, model, budget: Budget) -> Refusal | None:
    """Why ``method`` is not tried on ``model``: its own refusal, or its memory estimate over the ceiling."""
    refusal = method.applies(model)
    if refusal is not None:
        return refusal
    need = int(method.estimate_bytes(model))
    if need > budget.max_bytes:
        return MemoryRefused(method.name, need, budget.max_bytes)
    return None


def solve_with_methods(kind, model, method: str = "auto", budget: Budget | None = None) -> MethodResult:
    """Decide ``model`` with ``kind``'s methods (module docstring), under ``budget``'s memory ceiling.

    Parameters
    ----------
    kind : CaseKind
        The kind whose methods are tried.
    model : CaseModel
        The world and case.
    method : str
        ``auto``, or the name of one of the kind's methods.
    budget : Budget, optional
        Default :class:`Budget`.  Its ``max_bytes`` is also the ceiling of
        what a model builds once for its methods (:func:`ceiling_of`).

    Returns
    -------
    MethodResult

    Raises
    ------
    MethodRefusedError
        For a forced method that is not the kind's or refuses the model.
    GameTooLargeError
        For a forced method whose memory estimate is over the ceiling.
    MethodsDisagreeError
        When two methods prove opposite verdicts (a bug).
    """
    budget = Budget() if budget is None else budget
    with ceiling_of(budget):
        return _solve_with_methods(kind, model, method, budget)


def _solve_with_methods(kind, model, method: str, budget: Budget) -> MethodResult:
    """:func:`solve_with_methods` inside its memory ceiling."""
    lower = static_lower_bound(model)
    if method != "auto":
        if method not in kind.methods:
            get_method(method)  # an unknown name gets the registry's message
            raise MethodRefusedError(NotListed(method, kind.name, tuple(kind.methods)))
        chosen = get_method(method)
        refusal = _refusal(chosen, model, budget)
        if isinstance(refusal, MemoryRefused):
            raise GameTooLargeError(refusal.message + "; reduce it: a coarser h, a smaller region, fewer or smaller "
                                                      "obstacles, fewer movers")
        if refusal is not None:
            raise MethodRefusedError(refusal)
        return _run(chosen, model, budget, lower)
    notes: list[Refusal] = []
    best: MethodResult | None = None
    lo, hi = lower, None
    for name in kind.methods:
        chosen = get_method(name)
        if best is not None and (chosen.proves.steps != "exact" or "winnable" not in chosen.proves.verdicts):
            continue  # only an exact method can tighten a bound
        refusal = _refusal(chosen, model, budget)
        if refusal is not None:
            notes.append(refusal)
            continue
        result = _run(chosen, model, budget, lower)
        if not result.definite:
            notes.append(result.refusal or NoCertificate(name, result.reason))
            if result.steps_lower is not None:
                lo = max(lo, int(result.steps_lower))
            if result.steps_upper is not None:
                hi = int(result.steps_upper) if hi is None else min(hi, int(result.steps_upper))
            continue
        if best is not None:
            if result.winnable != best.winnable:
                raise MethodsDisagreeError(best, result)
            if result.steps_exact:
                return result.with_(notes=tuple(notes))
            continue
        if result.winnable is False or result.steps_exact:
            return result.with_(notes=tuple(notes))
        best = result.with_(notes=tuple(notes))
    if best is not None:
        return best
    known = [n.message for n in notes]
    bounds = ""
    if lo is not None and lo >= 0:
        bounds = f"; what is known: a win, if there is one, takes at least {lo} moves"
        if hi is not None:
            bounds += f" and a strategy of at most {hi} moves wins"
    elif lo is not None and lo < 0:
        bounds = "; the static obstacles wall the goal off"
    return MethodResult(method="none", status=Status.UNKNOWN, steps_lower=lo if lo >= 0 else None,
                        steps_upper=hi, refusal=notes[-1] if notes else None, notes=tuple(notes),
                        reason=f"no method of {kind.title or kind.name} decides it: " + "; ".join(known) + bounds)

