"""Read and write parity games in the PGSolver text format.

Format::

    parity 3;
    0 2 0 1,2 "start";
    1 1 1 0;
    2 0 0 2;

A header ``parity N;`` (files in the wild use N both as the vertex count and
as the highest id: both are accepted), optionally ``start S;``, then one line
per vertex: ``id priority owner successor,successor,... "label";``.  The
label is optional.  Ids need not be contiguous in the file but must all be
declared; the game has ``max id + 1`` vertices.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from solvers.errors import PGSolverFormatError
from solvers.graph import GameGraph

__all__ = ["read_pgsolver", "write_pgsolver", "parse_pgsolver"]

_HEADER = re.compile(r"^\s*parity\s+(\d+)\s*;\s*$")
_START = re.compile(r"^\s*start\s+(\d+)\s*;\s*$")
_VERTEX = re.compile(r'^\s*(\d+)\s+(\d+)\s+(\d+)\s+([0-9,\s]*?)\s*(?:"((?:[^"\\]|\\.)*)")?\s*;\s*$')


def parse_pgsolver(text: str, source: str = "<string>") -> tuple[GameGraph, np.ndarray, list[str]]:
    """Parse PGSolver text.

    Parameters
    ----------
    text : str
    source : str
        Where it came from, for messages.

    Returns
    -------
    game : GameGraph
    priority : int64[n]
    labels : list of str

    Raises
    ------
    PGSolverFormatError
        Naming the source and line number of the first malformed line.

    Examples
    --------
    >>> game, prio, labels = parse_pgsolver('parity 1;\\n0 2 0 1 "a";\\n1 1 1 0;\\n')
    >>> game.n_vertices, prio.tolist(), labels
    (2, [2, 1], ['a', ''])
    """
    ids: list[int] = []
    prios: list[int] = []
    owners: list[int] = []
    succ_lists: list[list[int]] = []
    labels: list[str] = []
    declared = None
    lines = text.splitlines()
    seen_header = False
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("//") or line.startswith("#"):
            continue
        where = f"{source}, line {number}"
        if not seen_header:
            seen_header = True
            match = _HEADER.match(line)
            if match:  # the header 'parity N;' is optional in the format
                declared = int(match.group(1))
                continue
            if line.startswith("parity"):
                raise PGSolverFormatError(f"{where}: expected header 'parity N;', got {raw.strip()[:60]!r}")
        if _START.match(line):
            continue
        match = _VERTEX.match(line)
        if not match:
            raise PGSolverFormatError(
                f"{where}: expected 'id priority owner succ,succ,... \"label\";', got {raw.strip()[:60]!r}"
            )
        vid, prio, owner, succ_text, label = match.groups()
        if owner not in ("0", "1"):
            raise PGSolverFormatError(f"{where}: owner must be 0 or 1, got {owner}")
        parts = [p for p in re.split(r"[,\s]+", succ_text.strip()) if p]
        if not parts:
            raise PGSolverFormatError(f"{where}: vertex {vid} lists no successors")
        if len(prio) > 18 or len(vid) > 18:
            raise PGSolverFormatError(f"{where}: {'priority' if len(prio) > 18 else 'vertex id'} "
                                      f"{(prio if len(prio) > 18 else vid)[:20]}... does not fit in 64 bits")
        ids.append(int(vid))
        prios.append(int(prio))
        owners.append(int(owner))
        if any(len(p) > 18 for p in parts):
            raise PGSolverFormatError(f"{where}: a successor id does not fit in 64 bits")
        succ_lists.append([int(p) for p in parts])
        labels.append(label or "")
    if not ids:
        what = "empty file" if not seen_header else "no vertex lines"
        raise PGSolverFormatError(f"{source}: {what}; expected ['parity N;' and] 'id priority owner succ,...;' lines")
    id_arr = np.asarray(ids, dtype=np.int64)
    n = int(id_arr.max()) + 1
    if declared is not None and n > declared + 1:
        line_no = _line_of(lines, int(id_arr.argmax()))
        raise PGSolverFormatError(
            f"{source}, line {line_no}: vertex id {n - 1} exceeds the header's 'parity {declared};'"
        )
    counts = np.bincount(id_arr, minlength=n)
    if (counts > 1).any():
        dup = int(np.flatnonzero(counts > 1)[0])
        raise PGSolverFormatError(f"{source}: vertex {dup} is declared more than once")
    if (counts == 0).any():
        missing = int(np.flatnonzero(counts == 0)[0])
        raise PGSolverFormatError(f"{source}: vertex {missing} is never declared (ids run to {n - 1})")
    lengths = np.fromiter((len(s) for s in succ_lists), dtype=np.int64, count=len(succ_lists))
    src = np.repeat(id_arr, lengths)
    dst = np.fromiter((t for s in succ_lists for t in s), dtype=np.int64, count=int(lengths.sum()))
    if dst.max() >= n:
        bad = int(np.flatnonzero(dst >= n)[0])
        row = int(np.searchsorted(np.cumsum(lengths), bad, side="right"))
        raise PGSolverFormatError(
            f"{source}, line {_line_of(lines, row)}: successor {int(dst[bad])} is not a declared vertex"
        )
    owner = np.zeros(n, dtype=np.int8)
    owner[id_arr] = owners
    priority = np.zeros(n, dtype=np.int64)
    priority[id_arr] = prios
    names = [""] * n
    for vid, label in zip(ids, labels):
        names[vid] = label
    return GameGraph.from_edges(owner, src, dst), priority, names


def _line_of(lines: list[str], vertex_row: int) -> int:
    """1-based line number of the ``vertex_row``-th vertex line."""
    seen = -2  # header line first
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("//") or line.startswith("#") or _START.match(line):
            continue
        seen += 1
        if seen == vertex_row:
            return number
    return len(lines)


def read_pgsolver(path: str | os.PathLike) -> tuple[GameGraph, np.ndarray]:
    """Read a PGSolver file.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    game : GameGraph
    priority : int64[n]

    Raises
    ------
    PGSolverFormatError
        When the file is malformed (the message names the line) or cannot
        be read.
    """
    path = Path(path)
    try:
        text = path.read_bytes().decode("ascii")
    except OSError as exc:
        raise PGSolverFormatError(f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        line = path.read_bytes()[: exc.start].count(b"\n") + 1
        raise PGSolverFormatError(f"{path}, line {line}: not a text PGSolver file (byte {exc.start} is "
                                  f"{exc.object[exc.start]:#04x})") from None
    game, priority, _ = parse_pgsolver(text, source=str(path))
    return game, priority


def write_pgsolver(game: GameGraph, priority: np.ndarray, path: str | os.PathLike) -> None:
    """Write ``game`` with ``priority`` as a PGSolver file (header = highest id).

    Parameters
    ----------
    game : GameGraph
    priority : int array (n,)
    path : path-like

    Raises
    ------
    PGSolverFormatError
        For a priority array of the wrong shape, or a dead end (the format
        needs a successor on every line).
    """
    priority = np.asarray(priority)
    if priority.shape != (game.n_vertices,):
        raise PGSolverFormatError(f"priority must have shape ({game.n_vertices},), got {priority.shape}")
    if (game.out_degree == 0).any():
        dead = int(np.flatnonzero(game.out_degree == 0)[0])
        raise PGSolverFormatError(f"vertex {dead} is a dead end; PGSolver lines need a successor")
    out = [f"parity {game.n_vertices - 1};"]
    for v in range(game.n_vertices):
        succ = ",".join(map(str, game.successors(v).tolist()))
        out.append(f"{v} {int(priority[v])} {int(game.owner[v])} {succ};")
    Path(path).write_text("\n".join(out) + "\n")
