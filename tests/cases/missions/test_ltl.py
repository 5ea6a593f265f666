"""The formula syntax: precedence, the GF shorthand, and messages that say where a formula breaks."""

from __future__ import annotations

import re

import pytest

from cases.missions.ltl import LTLSyntaxError, conjuncts, parse_ltl


@pytest.mark.parametrize("text,expected", [
    ("a & b | c", "(a & b) | c"),
    ("a -> b -> c", "a -> (b -> c)"),
    ("!a U b U c", "!a U (b U c)"),
    ("GF a", "G (F a)"),
    ("FG !a", "F (G !a)"),
    ("G (a -> X !a)", "G (a -> (X !a))"),
    ("a <-> b", "a <-> b"),
    ("a && b || c", "(a & b) | c"),
    ("~a", "!a"),
    ("true & false", "true & false"),
])
def test_precedence_and_shorthands(text, expected):
    assert str(parse_ltl(text)) == expected


def test_parse_of_its_own_text_is_the_same_formula():
    f = parse_ltl("G (request -> F (dock & X !dock)) & (a U b)")
    assert parse_ltl(str(f)) == f


@pytest.mark.parametrize("text,message", [
    ("a &", "expected a formula at the end"),
    ("(a | b", "expected ')' at the end"),
    ("a b", "unexpected text at position 2"),
    ("a $ b", "unexpected '$' at position 2"),
    ("", "the formula is empty"),
    (") a", "unexpected ')' at position 0"),
])
def test_bad_formulas_say_where(text, message):
    with pytest.raises(LTLSyntaxError, match=re.escape(message)):
        parse_ltl(text, "mission.ltl")


def test_a_formula_must_be_text():
    with pytest.raises(LTLSyntaxError, match="must be a string"):
        parse_ltl(3)


def test_conjuncts_and_atoms():
    f = parse_ltl("a & (G b & F c)")
    assert [str(c) for c in conjuncts(f)] == ["a", "G b", "F c"]
    assert f.atoms() == {"a", "b", "c"}
    assert parse_ltl("G (a -> X X b)").next_depth() == 2
