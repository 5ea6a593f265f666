"""Outputs that are never lost or corrupted: written beside, renamed into place, one writer at a time.

Every file ``otg`` writes (traces, pictures, GIFs, exported games, sweep
tables, the paper's figures and index) goes through this module, the way
databases and well-kept data tools write:

* **Atomic.**  The content is written to a temporary file beside the
  target (same folder, so the rename cannot cross file systems), flushed
  and synced, and renamed into place only when complete
  (:func:`atomic_path`, :func:`atomic_text`).  A failure or an interrupt
  half-way removes the temporary file and leaves the old target, if any,
  untouched.
* **Never clobbered unasked.**  :func:`check_output` refuses an existing
  target unless the caller says ``force`` (``otg ... --force``); a sweep's
  table is continued only through ``--resume``.
* **One writer per output.**  :class:`OutputLock` holds an exclusive,
  non-blocking ``flock`` on a lock file beside the target for as long as it
  is written; a second writer is refused with the holder's process id.  The
  kernel drops the lock when its holder dies, so a crash leaves no stale
  lock that blocks the next run.
* **Clear failures.**  An unwritable folder, a full disk or a read-only
  file system is an :class:`OutputError` (exit 2 in the CLI) with one line
  that names the file and the system's reason, never a traceback.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> atomic_text(folder / "a.txt", "hello\\n")
>>> (folder / "a.txt").read_text()
'hello\\n'
>>> check_output(folder / "a.txt", "--out")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
otg_games.outputs.OutputError: --out ... exists; pass --force to replace it
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import tempfile
from pathlib import Path
from typing import Callable, Iterator

from abstraction import InputError

__all__ = ["OutputError", "check_output", "atomic_path", "atomic_text", "atomic_write", "OutputLock", "fsync_file"]


class OutputError(InputError):
    """An output that cannot be written: it exists (and no ``--force``), it is locked, or the system refused it."""


def _reason(exc: OSError) -> str:
    """The system's reason in words ("No space left on device")."""
    return exc.strerror or os.strerror(exc.errno or 0) or type(exc).__name__


def check_output(path: str | os.PathLike, what: str = "output", *, force: bool = False) -> Path:
    """Refuse an output that exists, unless ``force``; return it as a Path.

    Parameters
    ----------
    path : path-like
        The target file.
    what : str
        How the message names it (a flag such as ``"--trace"``).
    force : bool
        Replace an existing file (it is still replaced atomically, when the
        new content is complete).

    Returns
    -------
    Path

    Raises
    ------
    OutputError
        When the target exists and ``force`` is false, or is a folder.
    """
    target = Path(path)
    if target.is_dir():
        raise OutputError(f"{what} {target} is a folder; give a file name")
    if target.exists() and not force:
        raise OutputError(f"{what} {target} exists; pass --force to replace it")
    return target


def fsync_file(handle) -> None:
    """Flush a Python file object and sync it to the disk.

    Parameters
    ----------
    handle : file object
        Open for writing.
    """
    handle.flush()
    os.fsync(handle.fileno())


def _temporary_beside(target: Path) -> Path:
    """A fresh temporary file in the target's folder, with the target's suffix (writers infer formats from it)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=f".partial{target.suffix}", dir=target.parent)
    os.close(fd)
    return Path(name)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, what: str = "output") -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; renamed onto ``path`` when the block ends normally.

    For writers that take a file name (matplotlib, Pillow, pyarrow).  When
    the block raises (an error, a full disk, ``KeyboardInterrupt``) the
    temporary file is removed and ``path`` keeps its old content.

    Parameters
    ----------
    path : path-like
        The target.
    what : str
        How an error message names it.

    Yields
    ------
    Path
        Where to write (same folder and suffix as ``path``).

    Raises
    ------
    OutputError
        When the system refuses the write or the rename (the reason named).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "x.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> target.read_text()
    'done'
    """
    target = Path(path)
    try:
        tmp = _temporary_beside(target)
    except OSError as exc:
        raise OutputError(f"cannot write {what} {target}: {_reason(exc)}") from None
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"cannot write {what} {target}: {_reason(exc)}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_text(path: str | os.PathLike, text: str, what: str = "output") -> None:
    """Write ``text`` to ``path`` atomically (UTF-8).

    Parameters
    ----------
    path : path-like
        The target.
    text : str
        The whole content.
    what : str
        How an error message names it.

    Raises
    ------
    OutputError
        When the system refuses the write (for example a full disk).
    """
    with atomic_path(path, what) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fsync_file(fh)


def atomic_write(path: str | os.PathLike, write: Callable[[Path], None], what: str = "output") -> None:
    """Call ``write(tmp)`` on a temporary path and rename it onto ``path`` when it returns.

    Parameters
    ----------
    path : path-like
        The target.
    write : callable
        Writes the whole content to the path it is given.
    what : str
        How an error message names it.
    """
    with atomic_path(path, what) as tmp:
        write(tmp)


class OutputLock:
    """An exclusive lock on one output, held while it is written (a context manager).

    The lock is an ``flock`` on ``.NAME.lock`` beside the output; the file
    holds the writer's process id, for the message a second writer gets.

    Parameters
    ----------
    path : path-like
        The output.
    what : str
        How the message names it.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "runs.csv"
    >>> with OutputLock(target):
    ...     pass
    """

    def __init__(self, path: str | os.PathLike, what: str = "output") -> None:
        self.path = Path(path)
        self.what = what
        self.lock_path = self.path.with_name(f".{self.path.name}.lock")
        self._fd: int | None = None

    def acquire(self) -> None:
        """Take the lock, or refuse when another process holds it.

        Raises
        ------
        OutputError
            When another writer holds it, or the lock file cannot be made.
        """
        while True:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise OutputError(f"cannot write {self.what} {self.path}: {_reason(exc)}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
                os.close(fd)
                if exc.errno in (errno.EAGAIN, errno.EACCES):
                    raise OutputError(f"{self.what} {self.path} is being written by another process (pid {holder}); "
                                      "wait for it to finish, or write elsewhere") from None
                raise OutputError(f"cannot lock {self.what} {self.path}: {_reason(exc)}") from None
            # the previous holder may have removed the lock file between our open and our lock: lock the new one
            try:
                same = os.fstat(fd).st_ino == os.stat(self.lock_path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        self._fd = fd

    def release(self) -> None:
        """Drop the lock and remove its file."""
        if self._fd is None:
            return
        with contextlib.suppress(OSError):
            self.lock_path.unlink()
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> "OutputLock":
        self.acquire()
        return self

    def __exit__(self, *exc) -> None:
        self.release()
