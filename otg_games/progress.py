"""Progress bars for long commands: on stderr when it is a terminal, silent otherwise.

A thin wrapper over tqdm (a well-kept library; nothing hand-written), so
that piped or captured output (CI, ``--json``) never carries a bar.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from typing import Iterator

__all__ = ["progress_bar", "stage_progress", "start_progress"]


class _Silent:
    def update(self, n: int = 1) -> None:
        pass

    def set_postfix(self, **values) -> None:
        pass

    def close(self) -> None:
        pass


def start_progress(total: int | None, desc: str, *, enabled: bool | None = None, delay: float = 0.0):
    """A bar to ``update()`` and ``close()`` by hand (see :func:`progress_bar`).

    Parameters
    ----------
    total : int or None
        None: no total (elapsed time and count only).
    desc : str
        The bar's label.
    enabled : bool, optional
        Force it on or off (default: whether stderr is a terminal).
    delay : float
        Seconds before the bar appears (a job done sooner shows none).

    Returns
    -------
    object
        With ``update(n=1)`` and ``close()``.
    """
    if not (sys.stderr.isatty() if enabled is None else enabled):
        return _Silent()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, file=sys.stderr, leave=False, delay=delay)


@contextmanager
def stage_progress(desc: str, *, enabled: bool | None = None, delay: float = 2.0) -> Iterator:
    """A bar for a job of named stages: ``stage(name)`` shows where it is, with the elapsed time.

    Parameters
    ----------
    desc : str
        The bar's label.
    enabled : bool, optional
        Force it on or off (default: whether stderr is a terminal).
    delay : float
        Seconds before it appears.

    Yields
    ------
    callable
        ``stage(name)``: the job has moved on to ``name``.

    Examples
    --------
    >>> with stage_progress("solve", enabled=False) as stage:
    ...     stage("building the game")
    """
    bar = start_progress(None, desc, enabled=enabled, delay=delay)

    def stage(name: str) -> None:
        bar.set_postfix_str(name) if hasattr(bar, "set_postfix_str") else None
        bar.update(1)

    try:
        yield stage
    finally:
        bar.close()


@contextmanager
def progress_bar(total: int, desc: str, *, enabled: bool | None = None) -> Iterator:
    """A bar of ``total`` steps, or a silent stand-in when stderr is not a terminal.

    Parameters
    ----------
    total : int
        The steps of the job.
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
