"""The registry of case kinds, keyed by name."""

from __future__ import annotations

from abstraction import InputError
from cases.kinds.base import CaseKind

__all__ = ["register_case_kind", "unregister_case_kind", "get_case_kind", "case_kind_names"]

_REGISTRY: dict[str, CaseKind] = {}
_BUILT_IN: set[str] = set()


def mark_built_in() -> tuple[str, ...]:
    """Freeze the kinds registered so far as built-in (called once, by :mod:`cases.kinds`).

    Returns
    -------
    tuple of str
        Their names.
    """
    _BUILT_IN.update(_REGISTRY)
    return tuple(_REGISTRY)


def register_case_kind(kind: type[CaseKind] | CaseKind, *, replace: bool = False) -> CaseKind:
    """Add a case kind to the registry (usable as a class decorator).

    Parameters
    ----------
    kind : CaseKind subclass or instance
        Its ``name`` is the key.
    replace : bool
        Allow replacing a kind of the same name.

    Returns
    -------
    CaseKind
        The registered instance.

    Raises
    ------
    InputError
        When the name is empty, not a string, a built-in kind's, or already
        taken.

    Examples
    --------
    >>> from cases.kinds.static import StaticKind
    >>> class Frozen(StaticKind):
    ...     name, title = "frozen-doc", "a frozen world"
    >>> register_case_kind(Frozen).name
    'frozen-doc'
    >>> "frozen-doc" in case_kind_names()
    True
    >>> unregister_case_kind("frozen-doc")
    """
    instance = kind() if isinstance(kind, type) else kind
    if not isinstance(instance, CaseKind):
        raise InputError(f"a case kind must subclass cases.CaseKind, got {type(instance).__name__}")
    name = instance.name
    if not isinstance(name, str) or not name:
        raise InputError(f"a case kind needs a non-empty name, got {name!r}")
    if name in _BUILT_IN:
        raise InputError(f"{name!r} is a built-in case kind; choose another name")
    if name in _REGISTRY and not replace:
        raise InputError(f"a case kind named {name!r} is registered already (pass replace=True)")
    _REGISTRY[name] = instance
    return instance


def unregister_case_kind(name: str) -> None:
    """Remove a case kind from the registry (the built-in ones stay).

    Parameters
    ----------
    name : str
        The kind's name, as registered.

    Raises
    ------
    InputError
        For an unknown name or a built-in kind.
    """
    get_case_kind(name)
    if name in _BUILT_IN:
        raise InputError(f"the built-in case kind {name!r} cannot be removed")
    del _REGISTRY[name]


def get_case_kind(name: str) -> CaseKind:
    """The registered case kind called ``name``.

    Parameters
    ----------
    name : str
        The kind's name, as registered.

    Returns
    -------
    CaseKind

    Raises
    ------
    InputError
        For an unknown name; the message lists the registered ones.

    Examples
    --------
    >>> get_case_kind("2a").waits_when_blocked
    True
    """
    try:
        return _REGISTRY[str(name)]
    except KeyError:
        raise InputError(f"unknown case {name!r}; cases: {', '.join(_REGISTRY)}") from None


def case_kind_names() -> tuple[str, ...]:
    """The names of every registered case kind, in registration order.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> case_kind_names()[:6]
    ('static', '1', '2a', '2b', '3', '4')
    """
    return tuple(_REGISTRY)
