"""Progress bars for long commands: on stderr when it is a terminal, silent otherwise.

A thin wrapper over tqdm (a well-kept library; nothing hand-written), so
that piped or captured output (CI, ``--json``) never carries a bar.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from typing import Iterator

__all__ = ["progress_bar", "start_progress"]


class _Silent:
    def update(self, n: int = 1) -> None:
        pass

    def set_postfix(self, **values) -> None:
        pass

    def close(self) -> None:
        pass


def start_progress(total: int, desc: str, *, enabled: bool | None = None):
    """A bar to ``update()`` and ``close()`` by hand (see :func:`progress_bar`).

    Parameters
    ----------
    total : int
    desc : str
    enabled : bool, optional
        Force it on or off (default: whether stderr is a terminal).

    Returns
    -------
    object
        With ``update(n=1)`` and ``close()``.
    """
    if not (sys.stderr.isatty() if enabled is None else enabled):
        return _Silent()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, file=sys.stderr, leave=False)


@contextmanager
def progress_bar(total: int, desc: str, *, enabled: bool | None = None) -> Iterator:
    """A bar of ``total`` steps, or a silent stand-in when stderr is not a terminal.

    Parameters
    ----------
    total : int
    desc : str
        The bar's label.
    enabled : bool, optional
        Force it on or off (default: whether stderr is a terminal).

    Yields
    ------
    object
        With ``update(n=1)``.

    Examples
    --------
    >>> with progress_bar(3, "frames", enabled=False) as bar:
    ...     bar.update()
    """
    on = sys.stderr.isatty() if enabled is None else enabled
    if not on:
        yield _Silent()
        return
    from tqdm import tqdm

    with tqdm(total=total, desc=desc, file=sys.stderr, leave=False) as bar:
        yield bar
