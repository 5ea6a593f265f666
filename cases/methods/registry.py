"""The table of solving methods, keyed by name (Oink's solver table, for case games).

>>> from cases.methods import get_method
>>> get_method("explicit").proves.steps
'exact'
"""

from __future__ import annotations

from abstraction import InputError
from cases.methods.protocol import SolvingMethod

__all__ = ["register_method", "unregister_method", "get_method", "method_names"]

_METHODS: dict[str, SolvingMethod] = {}
_BUILT_IN: set[str] = set()


def mark_built_in() -> tuple[str, ...]:
    """Freeze the methods registered so far as built-in (called once, by :mod:`cases`).

    Returns
    -------
    tuple of str
        Their names.
    """
    _BUILT_IN.update(_METHODS)
    return tuple(_METHODS)


def register_method(method: type[SolvingMethod] | SolvingMethod, *, replace: bool = False) -> SolvingMethod:
    """Add a solving method to the table (usable as a class decorator).

    A kind tries the methods it lists (:attr:`cases.CaseKind.methods`);
    :meth:`cases.CaseKind.add_method` puts a registered method in a kind's
    list.

    Parameters
    ----------
    method : SolvingMethod subclass or instance
        Its ``name`` is the key; it needs a one-line ``description``.
    replace : bool
        Allow replacing a method of the same name (not a built-in one).

    Returns
    -------
    SolvingMethod
        The registered instance.

    Raises
    ------
    InputError
        For a method without a name or description, a built-in name, or a
        name already taken.

    Examples
    --------
    >>> from cases.methods import SolvingMethod, Proves
    >>> class Never(SolvingMethod):
    ...     name, description = "never-doc", "decides nothing (an example)"
    ...     proves = Proves(frozenset(), "bounds")
    >>> register_method(Never).name
    'never-doc'
    >>> unregister_method("never-doc")
    """
    instance = method() if isinstance(method, type) else method
    if not isinstance(instance, SolvingMethod):
        raise InputError(f"a solving method must subclass cases.methods.SolvingMethod, got "
                         f"{type(instance).__name__}")
    name = instance.name
    if not isinstance(name, str) or not name:
        raise InputError(f"a solving method needs a non-empty name, got {name!r}")
    if not isinstance(instance.description, str) or not instance.description.strip():
        raise InputError(f"solving method {name!r} needs a one-line description")
    if name in _BUILT_IN:
        raise InputError(f"{name!r} is a built-in solving method; choose another name")
    if name in _METHODS and not replace:
        raise InputError(f"a solving method named {name!r} is registered already (pass replace=True)")
    _METHODS[name] = instance
    return instance


def unregister_method(name: str) -> None:
    """Remove a solving method from the table (the built-in ones stay).

    Parameters
    ----------
    name : str
        The method's name.

    Raises
    ------
    InputError
        For an unknown name or a built-in method.
    """
    get_method(name)
    if name in _BUILT_IN:
        raise InputError(f"the built-in solving method {name!r} cannot be removed")
    del _METHODS[name]


def get_method(name: str) -> SolvingMethod:
    """The registered solving method called ``name``.

    Parameters
    ----------
    name : str
        The method's name.

    Returns
    -------
    SolvingMethod

    Raises
    ------
    InputError
        For an unknown name; the message lists the registered ones.
    """
    try:
        return _METHODS[str(name)]
    except KeyError:
        raise InputError(f"unknown solving method {name!r}; methods: {', '.join(_METHODS)}") from None


def method_names() -> tuple[str, ...]:
    """The names of every registered solving method, in registration order.

    Returns
    -------
    tuple of str
    """
    return tuple(_METHODS)
