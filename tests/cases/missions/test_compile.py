"""The translation: what it takes, what it refuses (naming the part), and its monitors against their definitions."""

from __future__ import annotations

import numpy as np
import pytest

from cases import get_world
from cases.missions import MissionError, build_mission, compile_mission
from cases.missions.compile import Monitor
from cases.missions.ltl import parse_ltl

WORLD = get_world("paper-2d")
R = {"a": [[0, 1], [0, 1]], "b": [[9, 10], [7, 8]], "c": [[4, 5], [0, 1]]}


def compiled(**kwargs):
    return compile_mission(build_mission(WORLD, regions=R, **kwargs))


@pytest.mark.parametrize("ltl,part", [
    ("G F G a", "'G a' inside 'G F'"),
    ("F (a U b)", "'a U b' inside 'F'"),
    ("X a", "'X a' is not a conjunct"),
    ("G (a -> X X b)", "nests X"),
    ("G (a U b)", "'a U b' inside 'G'"),
    ("(F a) U b", "'F a' on either side of 'U'"),
    ("G (a -> F G b)", "'G b' after"),
    ("F a | F b", "'F a' is not a conjunct"),
])
def test_refusals_name_the_part(ltl, part):
    with pytest.raises(MissionError, match="cannot translate") as info:
        compiled(ltl=ltl)
    assert part in str(info.value)


def test_persistence_assumptions_are_refused():
    with pytest.raises(MissionError, match="persistence assumption"):
        compiled(assume=["F G a"], patrol=["b"])


def test_shapes_land_where_they_belong():
    c = compiled(ltl="a & G !c & G (a -> X !a) & G F b & F a & F (a & F b) & (!c U b) & G (a -> F b) & F G b")
    assert [str(f) for f in c.guarantee_init] == ["a"]
    assert [str(f) for f in c.guarantee_now] == ["!c"]
    assert [str(f) for f in c.guarantee_next] == ["a -> (X !a)"]
    assert [m.shape for m in c.monitors] == ["seen", "sequence", "until", "pending"]
    assert len(c.guarantee_justice) == 5 and c.memo_atoms == ["a"]
    assert [str(f) for f in c.guarantee_persist] == ["b"]


def test_an_implication_alone_is_split_into_assumptions_and_guarantees():
    c = compiled(ltl="G F a -> G F b & G !c")
    assert [k for k, _ in c.assumption_justice] == ["formula"]
    assert len(c.guarantee_justice) == 1 and [str(f) for f in c.guarantee_now] == ["!c"]


def _letters(rng, n):
    return {"p": rng.random(n) < 0.4, "q": rng.random(n) < 0.3, "r": rng.random(n) < 0.3}


@pytest.mark.parametrize("seed", range(20))
def test_monitors_follow_their_definitions_on_random_words(seed):
    rng = np.random.default_rng(seed)
    n = 30
    word = _letters(rng, n)
    p, q, r = parse_ltl("p"), parse_ltl("q"), parse_ltl("r")
    mons = {"seen": Monitor("seen", (p,), 2), "pending": Monitor("pending", (p, q), 2),
            "sequence": Monitor("sequence", (p, q, r), 4), "until": Monitor("until", (p, q), 3)}
    state = {k: np.zeros(1, dtype=np.int64) for k in mons}
    for t in range(n):
        atoms = {k: v[t : t + 1] for k, v in word.items()}
        for k, mon in mons.items():
            state[k] = mon.step(state[k], atoms, 1)
        # the definitions, on the prefix 0..t
        seen = word["p"][: t + 1].any()
        last_q = max([i for i in range(t + 1) if word["q"][i]], default=-1)
        pending = any(word["p"][i] and not word["q"][i:t + 1].any() for i in range(t + 1))
        k, pos = 0, 0
        for sym in ("p", "q", "r"):  # greedy earliest matching of the sequence (several at one step allowed)
            hits = [i for i in range(pos, t + 1) if word[sym][i]]
            if not hits:
                break
            k, pos = k + 1, hits[0]
        first_q = next((i for i in range(t + 1) if word["q"][i]), None)
        if first_q is not None and all(word["p"][i] for i in range(first_q)):
            until = 1
        elif all(word["p"][i] for i in range(t + 1)):
            until = 0
        else:
            until = 2
        assert bool(state["seen"][0]) == seen
        assert bool(state["pending"][0]) == pending, (t, last_q)
        assert int(state["sequence"][0]) == k
        assert int(state["until"][0]) == until


def test_flags_read_their_own_value_before_the_step():
    c = compiled(inputs=["req"], flags={"f": {"set": "req", "clear": "a"}, "g": {"set": "a & f", "clear": "b"}},
                 patrol=["a"])
    base = np.zeros((1, len(c.base_atoms)), dtype=bool)
    a_col = c.base_atoms.index("a")
    q = np.array([c.initial_state])
    q, _, _ = c.read(q, base, np.array([1]))          # request: f set
    atoms = c.atoms_of(q, base)
    assert atoms["f"][0] and not atoms["g"][0]
    in_a = base.copy()
    in_a[0, a_col] = True
    q, _, _ = c.read(q, in_a, np.array([0]))          # in a with f set before: f clears, g sets
    atoms = c.atoms_of(q, in_a)
    assert not atoms["f"][0] and atoms["g"][0]


def test_inputs_are_kept_in_the_state_only_when_read_later():
    assert not compiled(inputs=["req"], respond=[{"when": "req", "visit": "a"}]).inputs_kept
    assert compiled(inputs=["req"], patrol=["req"]).inputs_kept
