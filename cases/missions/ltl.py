"""A small LTL syntax over named atoms: the formulas a mission is written in.

Grammar (loosest binding first; ``->`` and ``U`` group to the right)::

    formula := iff
    iff     := implies ( "<->" implies )*
    implies := or ( "->" implies )?
    or      := and ( ("|" | "||") and )*
    and     := until ( ("&" | "&&") until )*
    until   := unary ( "U" until )?
    unary   := ("!" | "G" | "F" | "X") unary | "(" formula ")" | "true" | "false" | atom

An atom is a name (letters, digits and ``_``, not starting with a digit).
``G``, ``F``, ``X`` and ``U`` are reserved, and so is every word made of the
letters G, F and X only: ``GF a`` reads as ``G F a`` and ``FG a`` as
``F G a`` (so no atom may be called ``GF``).

Positions are the robot's steps: position 0 is the start, and every atom
is read on the state after each step (the robot's cell, the environment
after its change, the inputs of that step).

>>> f = parse_ltl("G F a & G (request -> F b)")
>>> str(f)
'(G (F a)) & (G (request -> (F b)))'
>>> sorted(f.atoms())
['a', 'b', 'request']
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from abstraction import InputError

__all__ = ["Formula", "parse_ltl", "LTLSyntaxError", "TEMPORAL", "conjuncts"]

#: The temporal operators.
TEMPORAL = frozenset({"G", "F", "X", "U"})
_BINARY = {"&": "&", "&&": "&", "|": "|", "||": "|", "->": "->", "<->": "<->", "U": "U"}
_TOKEN = re.compile(r"\s*(?:(<->|->|&&|\|\||[!&|()~])|([A-Za-z_][A-Za-z0-9_]*)|(\S))")


class LTLSyntaxError(InputError):
    """A formula that does not parse; the message says where."""


@dataclass(frozen=True)
class Formula:
    """One node of a formula.

    Attributes
    ----------
    op : str
        ``"atom"``, ``"true"``, ``"false"``, ``"!"``, ``"&"``, ``"|"``,
        ``"->"``, ``"<->"``, ``"G"``, ``"F"``, ``"X"`` or ``"U"``.
    args : tuple of Formula
        The operands (none for atoms and constants).
    name : str
        The atom's name (empty otherwise).
    """

    op: str
    args: tuple["Formula", ...] = ()
    name: str = ""

    def __str__(self) -> str:
        if self.op == "atom":
            return self.name
        if self.op in ("true", "false"):
            return self.op
        if self.op in ("!", "G", "F", "X"):
            inner = str(self.args[0])
            return f"{self.op}{'' if self.op == '!' else ' '}{_wrap(self.args[0], inner)}"
        left, right = (_wrap(a, str(a)) for a in self.args)
        return f"{left} {self.op} {right}"

    def atoms(self) -> set[str]:
        """The atom names it reads.

        Returns
        -------
        set of str
        """
        if self.op == "atom":
            return {self.name}
        found: set[str] = set()
        for a in self.args:
            found |= a.atoms()
        return found

    def is_temporal(self) -> bool:
        """Whether any temporal operator occurs in it.

        Returns
        -------
        bool
        """
        return self.op in TEMPORAL or any(a.is_temporal() for a in self.args)

    def next_depth(self) -> int:
        """The most ``X`` nested on any path (0 for a state formula).

        Returns
        -------
        int
        """
        inner = max((a.next_depth() for a in self.args), default=0)
        return inner + (1 if self.op == "X" else 0)


def _wrap(node: Formula, text: str) -> str:
    return text if node.op in ("atom", "true", "false", "!") else f"({text})"


def conjuncts(formula: Formula) -> list[Formula]:
    """The top-level conjuncts of a formula (``a & (b & c)`` -> ``[a, b, c]``).

    Parameters
    ----------
    formula : Formula
        Any formula.

    Returns
    -------
    list of Formula

    Examples
    --------
    >>> [str(c) for c in conjuncts(parse_ltl("a & (G b & F c)"))]
    ['a', 'G b', 'F c']
    """
    if formula.op == "&":
        return conjuncts(formula.args[0]) + conjuncts(formula.args[1])
    if formula.op == "true":
        return []
    return [formula]


def _tokens(text: str, where: str) -> list[tuple[str, str, int]]:
    out: list[tuple[str, str, int]] = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        symbol, word, junk = m.groups()
        start = m.start(1) if symbol else (m.start(2) if word else m.start(3))
        if junk is not None:
            raise LTLSyntaxError(f"{where}: unexpected {junk!r} at position {start} of {text!r}")
        if symbol is not None:
            out.append(("op", "!" if symbol == "~" else symbol, start))
        elif word in ("true", "false"):
            out.append(("const", word, start))
        elif set(word) <= {"G", "F", "X"}:
            out.extend(("op", letter, start + k) for k, letter in enumerate(word))
        elif word == "U":
            out.append(("op", "U", start))
        else:
            out.append(("atom", word, start))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text: str, where: str) -> None:
        self.text, self.where = text, where
        self.toks = _tokens(text, where)
        self.i = 0

    def peek(self) -> tuple[str, str, int] | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def fail(self, what: str) -> LTLSyntaxError:
        tok = self.peek()
        at = f"at position {tok[2]}" if tok else "at the end"
        return LTLSyntaxError(f"{self.where}: {what} {at} of {self.text!r}")

    def take(self, value: str) -> bool:
        tok = self.peek()
        if tok and tok[0] == "op" and tok[1] == value:
            self.i += 1
            return True
        return False

    def binary(self, ops: tuple[str, ...], sub, right: bool = False) -> Formula:
        left = sub()
        while True:
            tok = self.peek()
            if not (tok and tok[0] == "op" and tok[1] in ops):
                return left
            self.i += 1
            op = _BINARY[tok[1]]
            rhs = self.binary(ops, sub, right) if right else sub()
            left = Formula(op, (left, rhs))
            if right:
                return left

    def formula(self) -> Formula:
        return self.binary(("<->",), self.implies)

    def implies(self) -> Formula:
        return self.binary(("->",), self.disjunction, right=True)

    def disjunction(self) -> Formula:
        return self.binary(("|", "||"), self.conjunction)

    def conjunction(self) -> Formula:
        return self.binary(("&", "&&"), self.until)

    def until(self) -> Formula:
        return self.binary(("U",), self.unary, right=True)

    def unary(self) -> Formula:
        tok = self.peek()
        if tok is None:
            raise self.fail("expected a formula")
        tag, value, _ = tok
        if tag == "op" and value in ("!", "G", "F", "X"):
            self.i += 1
            return Formula(value, (self.unary(),))
        if tag == "op" and value == "(":
            self.i += 1
            inner = self.formula()
            if not self.take(")"):
                raise self.fail("expected ')'")
            return inner
        if tag == "const":
            self.i += 1
            return Formula(value)
        if tag == "atom":
            self.i += 1
            return Formula("atom", name=value)
        raise self.fail(f"unexpected {value!r}")


def parse_ltl(text: str, where: str = "formula") -> Formula:
    """Parse a formula (module docstring for the grammar).

    Parameters
    ----------
    text : str
        The formula.
    where : str
        Where it was written, for messages (a TOML field, say).

    Returns
    -------
    Formula

    Raises
    ------
    LTLSyntaxError
        Naming the position of the first token that does not fit.

    Examples
    --------
    >>> str(parse_ltl("!a U (b | c)"))
    '!a U (b | c)'
    >>> try:
    ...     parse_ltl("a &", "mission.ltl")
    ... except LTLSyntaxError as exc:
    ...     print(exc)
    mission.ltl: expected a formula at the end of 'a &'
    """
    if not isinstance(text, str):
        raise LTLSyntaxError(f"{where}: a formula must be a string, got {type(text).__name__}")
    parser = _Parser(text, where)
    if not parser.toks:
        raise LTLSyntaxError(f"{where}: the formula is empty")
    result = parser.formula()
    if parser.peek() is not None:
        raise parser.fail("unexpected text")
    return result
