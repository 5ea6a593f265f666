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
from typing import NamedTuple

import numpy as np

from solvers.errors import PGSolverFormatError
from solvers.graph import GameGraph

__all__ = ["read_pgsolver", "write_pgsolver", "parse_pgsolver"]

_HEADER = re.compile(r"^\s*parity\s+(\d+)\s*;\s*$")
_START = re.compile(r"^\s*start\s+(\d+)\s*;\s*$")
_VERTEX = re.compile(r'^\s*(\d+)\s+(\d+)\s+(\d+)\s+([0-9,\s]*?)\s*(?:"((?:[^"\\]|\\.)*)")?\s*;\s*$')


class _Rows(NamedTuple):
    """What a parse pass collects, one entry per vertex line, before checks across lines."""

    ids: np.ndarray        # int64[r]
    prios: np.ndarray      # int64[r]
    owners: np.ndarray     # int8[r]
    lengths: np.ndarray    # int64[r]: successors per line
    dst: np.ndarray        # int64[sum(lengths)]
    line_numbers: np.ndarray  # int64[r], 1-based
    labels: list[str] | None  # per row, or None when not wanted
    declared: int | None   # the header's N
    seen_content: bool     # any non-comment line at all


def parse_pgsolver(text: str, source: str = "<string>") -> tuple[GameGraph, np.ndarray, list[str]]:
    """Parse PGSolver text.

    Well-formed files go through one vectorised pass over their bytes
    (numpy); anything outside the common layout (escaped quotes, comments
    between statements with quotes in them, odd spacing) falls back to a
    line-by-line reader with the same result, and every malformed file gets
    the line reader's message naming the line.

    Parameters
    ----------
    text : str
        The file's content.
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
    try:
        data = text.encode("ascii")
    except UnicodeEncodeError:
        rows = None
    else:
        rows = _scan_pieces(data, want_labels=True)
    if rows is None:
        rows = _scan_lines(text, source, want_labels=True)
    game, priority = _assemble(rows, source)
    names = [""] * game.n_vertices
    for vid, label in zip(rows.ids.tolist(), rows.labels):
        names[vid] = label
    return game, priority, names


def _scan_lines(text: str, source: str, want_labels: bool) -> _Rows:
    """The line-by-line reader: the reference, and the one that names a bad line."""
    ids: list[int] = []
    prios: list[int] = []
    owners: list[int] = []
    succ_lists: list[list[int]] = []
    labels: list[str] = []
    numbers: list[int] = []
    declared = None
    seen_header = False
    for number, raw in enumerate(text.splitlines(), start=1):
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
        if len(prio) > _MAX_DIGITS or len(vid) > _MAX_DIGITS:
            raise PGSolverFormatError(f"{where}: {'priority' if len(prio) > _MAX_DIGITS else 'vertex id'} "
                                      f"{(prio if len(prio) > _MAX_DIGITS else vid)[:20]}... does not fit in 64 bits")
        if any(len(p) > _MAX_DIGITS for p in parts):
            raise PGSolverFormatError(f"{where}: a successor id does not fit in 64 bits")
        ids.append(int(vid))
        prios.append(int(prio))
        owners.append(int(owner))
        succ_lists.append([int(p) for p in parts])
        labels.append(label or "")
        numbers.append(number)
    lengths = np.fromiter((len(s) for s in succ_lists), dtype=np.int64, count=len(succ_lists))
    dst = np.fromiter((t for s in succ_lists for t in s), dtype=np.int64, count=int(lengths.sum()))
    return _Rows(np.asarray(ids, dtype=np.int64), np.asarray(prios, dtype=np.int64),
                 np.asarray(owners, dtype=np.int8), lengths, dst, np.asarray(numbers, dtype=np.int64),
                 labels if want_labels else None, declared, seen_header)


# the bytes a vertex line may hold outside its label
_VERTEX_BYTES = np.zeros(256, dtype=bool)
_VERTEX_BYTES[[ord(c) for c in "0123456789 \t\r\n,;"]] = True
_MAX_DIGITS = 18  # every 18-digit number fits in int64
_MAX_SPECIAL_LINES = 10_000  # header, start and comment lines are read one by one


#: Bytes per piece of the vectorised pass: pieces that stay in the processor's cache run ~1.5-2x faster.
_PIECE_BYTES = 1 << 20


def _scan_pieces(data: bytes, want_labels: bool) -> _Rows | None:
    """:func:`_scan_bytes` piece by piece (cut at line ends), the pieces' rows joined; None as it says."""
    if len(data) <= 2 * _PIECE_BYTES:
        return _scan_bytes(data, want_labels)
    pieces: list[_Rows] = []
    start, lines_before = 0, 0
    while start < len(data):
        stop = len(data) if len(data) - start <= _PIECE_BYTES else data.find(b"\n", start + _PIECE_BYTES) + 1
        if stop <= 0:
            stop = len(data)
        rows = _scan_bytes(data[start:stop], want_labels)
        if rows is None or (pieces and rows.declared is not None):
            return None  # the line reader decides (a header after the first piece is an error it names)
        pieces.append(rows._replace(line_numbers=rows.line_numbers + lines_before))
        lines_before += data.count(b"\n", start, stop)
        start = stop
    return _Rows(*(np.concatenate([getattr(r, f) for r in pieces]) for f in ("ids", "prios", "owners", "lengths",
                                                                             "dst", "line_numbers")),
                 [label for r in pieces for label in r.labels] if want_labels else None,
                 pieces[0].declared, True)


def _scan_bytes(data: bytes, want_labels: bool) -> _Rows | None:
    """One vectorised pass over a file in the common layout, or None to use the line reader.

    The common layout: one statement per line, ``id prio owner`` separated
    by blanks, successors separated by commas or blanks, an optional label
    without backslashes last, then ``;``; header, start and comment lines
    wherever the line reader accepts them.  Whatever this pass does not
    recognise (including every malformed line) it leaves to the line
    reader, which accepts a superset and names the bad line.  Costs are a
    few passes over the bytes and searches over the statements, never a
    Python loop over lines (only over the header, start and comment lines).
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    size = buf.shape[0]
    if size == 0 or buf.max() >= 128 or (buf == ord("\\")).any():
        return None
    newlines = np.flatnonzero(buf == ord("\n"))
    line_start = np.concatenate([[0], newlines + 1])
    line_stop = np.concatenate([newlines, [size]])
    cr = np.flatnonzero(buf == ord("\r"))
    if cr.size and (cr[-1] + 1 >= size or (buf[cr + 1] != ord("\n")).any()):
        return None  # a lone carriage return ends a line for the line reader

    work = buf.copy()  # labels and special lines get blanked out of it
    quotes = np.flatnonzero(buf == ord('"'))
    if quotes.size % 2:
        return None
    q_open, q_close = quotes[0::2], quotes[1::2]
    if quotes.size:
        q_line = np.searchsorted(newlines, q_open)
        if (np.searchsorted(newlines, q_close) != q_line).any():
            return None
        span = q_close - q_open + 1
        if span.max() <= 32:  # short labels (the usual): blank byte k of every label at once, k = 0, 1, ...
            for k in range(int(span.max())):
                work[np.minimum(q_open + k, q_close)] = ord(" ")
        else:
            offsets = np.repeat(q_open - np.cumsum(span) + span, span)
            offsets += np.arange(offsets.shape[0])
            work[offsets] = ord(" ")
            del offsets

    # header, start and comment lines: those with a byte, outside a label, that no vertex line has
    padded_digit = np.zeros(size + 2, dtype=bool)  # False at both ends, so runs start and stop inside
    digit = padded_digit[1:-1]
    np.less(work - np.uint8(ord("0")), 10, out=digit)
    allowed = digit.copy()
    scratch = np.empty(size, dtype=bool)
    for byte in b" \n,;\t\r":
        np.equal(work, byte, out=scratch)
        allowed |= scratch
    np.logical_not(allowed, out=allowed)
    strange = np.flatnonzero(allowed)
    del allowed, scratch
    special = np.unique(np.searchsorted(newlines, strange))
    if special.size > _MAX_SPECIAL_LINES:
        return None
    declared, header_line, content_lines = None, None, []
    for line in special.tolist():
        a, b = int(line_start[line]), int(line_stop[line])
        text = data[a:b].decode("ascii").strip()
        work[a:b] = ord(" ")
        digit[a:b] = False
        if text.startswith("//") or text.startswith("#"):
            continue
        content_lines.append(line)
        header = _HEADER.match(text)
        if header:
            declared, header_line = int(header.group(1)), line
        elif not _START.match(text):
            return None
    if quotes.size:
        labelled = ~np.isin(q_line, special)  # labels on comment lines are comment
        q_open, q_close = q_open[labelled], q_close[labelled]

    edge = np.flatnonzero(padded_digit[1:] != padded_digit[:-1])
    del digit, padded_digit
    starts, stops = edge[0::2], edge[1::2]  # runs of digits alternate rising and falling edges
    semis = np.flatnonzero(work == ord(";"))
    is_comma = work == ord(",")
    n_commas = int(np.count_nonzero(is_comma))
    if not semis.size or not starts.size:
        return None  # no vertex lines: the line reader says so
    before = np.searchsorted(starts, semis)  # numbers before each ';'
    if before[-1] != starts.shape[0]:
        return None  # numbers after the last ';'
    per_stmt = np.diff(before, prepend=0)
    if (per_stmt < 4).any():
        return None  # too few numbers (or a lone ';')
    first = before - per_stmt
    semi_line = np.searchsorted(newlines, semis)
    if (np.diff(semi_line) == 0).any():
        return None  # two statements on one line
    line_begins = line_start[semi_line]
    if (starts[first] < line_begins).any():
        return None  # a statement across lines, or numbers after a ';'
    n_tokens = starts.shape[0]
    # commas may only stand between successors: after the 4th number, before the last, of a statement
    if n_commas and not _commas_between_successors(is_comma, starts, stops, first, before, per_stmt, n_commas):
        return None
    del work, is_comma

    lengths = stops - starts
    width = int(lengths.max())
    if width > _MAX_DIGITS:
        return None
    # read the `width` bytes before each end, resetting at every non-digit: what is left is the number
    # (narrow types where they suffice: this loop is bound by memory traffic)
    values = np.zeros(n_tokens, dtype=np.int32 if width <= 9 else np.int64)
    ends = stops.astype(np.int32 if size < 2**31 else np.int64)
    shifted = np.concatenate([np.zeros(width, dtype=np.uint8), buf])  # byte 0 is not a digit
    digit_k = np.empty(n_tokens, dtype=np.uint8)
    is_digit = np.empty(n_tokens, dtype=bool)
    for k in range(width, 0, -1):
        shifted[width - k:].take(ends, out=digit_k)  # byte stop - k
        digit_k -= np.uint8(ord("0"))
        np.less(digit_k, 10, out=is_digit)
        values *= 10
        values += digit_k
        values *= is_digit
    del shifted, digit_k, is_digit, ends

    labels = None
    if q_open.size:
        label_stmt = np.searchsorted(semis, q_open)
        if label_stmt[-1] >= semis.size or (semi_line[label_stmt] != np.searchsorted(newlines, q_open)).any():
            return None
        if (np.diff(label_stmt) == 0).any() or (np.searchsorted(semis, q_close) != label_stmt).any():
            return None
        if (stops[before[label_stmt] - 1] > q_open).any():
            return None  # a number after the label
    if want_labels:
        labels = [""] * semis.size
        if q_open.size:
            for s, a, b in zip(label_stmt.tolist(), q_open.tolist(), q_close.tolist()):
                labels[s] = data[a + 1:b].decode("ascii")
    if header_line is not None and header_line != min(content_lines + [int(semi_line[0])]):
        return None  # a header after the first statement is an error the line reader names
    owners = values[first + 2]
    if owners.max() > 1 or (stops[first + 2] - starts[first + 2] != 1).any():
        return None  # the line reader names an owner other than "0" or "1" ("00" included)
    is_succ = np.ones(n_tokens, dtype=bool)
    for k in range(3):
        is_succ[first + k] = False
    as_int64 = lambda a: a.astype(np.int64, copy=False)  # noqa: E731
    return _Rows(as_int64(values[first]), as_int64(values[first + 1]), owners.astype(np.int8), per_stmt - 3,
                 as_int64(values[is_succ]), semi_line + 1, labels, declared, True)


def _commas_between_successors(is_comma: np.ndarray, starts: np.ndarray, stops: np.ndarray, first: np.ndarray,
                                before: np.ndarray, per_stmt: np.ndarray, n_commas: int) -> bool:
    """True when every comma lies between two successors of one statement.

    The usual layout writes each comma right after a number: then it is
    enough to look at the byte after every number (numbers 0-2 and the last
    of a statement must not have one).  Otherwise the commas are counted
    inside each statement's successor span.
    """
    after = is_comma[stops]  # the byte after each number (the last number is followed by ';', inside the piece)
    if int(np.count_nonzero(after)) == n_commas:
        return not (after[first].any() or after[first + 1].any() or after[first + 2].any()
                    or after[before - 1].any())
    commas = np.flatnonzero(is_comma)
    has_succ_list = per_stmt > 4
    lo = stops[first[has_succ_list] + 3]
    hi = starts[before[has_succ_list] - 1]
    return int((np.searchsorted(commas, hi) - np.searchsorted(commas, lo)).sum()) == n_commas


def _assemble(rows: _Rows, source: str) -> tuple[GameGraph, np.ndarray]:
    """Checks across lines (ids declared once, successors declared, the header's N), then the game."""
    if not rows.ids.size:
        what = "empty file" if not rows.seen_content else "no vertex lines"
        raise PGSolverFormatError(f"{source}: {what}; expected ['parity N;' and] 'id priority owner succ,...;' lines")
    id_arr = rows.ids
    n = int(id_arr.max()) + 1
    if rows.declared is not None and n > rows.declared + 1:
        raise PGSolverFormatError(
            f"{source}, line {rows.line_numbers[int(id_arr.argmax())]}: vertex id {n - 1} exceeds the header's "
            f"'parity {rows.declared};'"
        )
    if n > id_arr.shape[0]:
        # ids with gaps (or repeats): found by sorting the declared ids, never by an array as long as the
        # largest id (a single id of 3e9 would otherwise allocate 24 GB)
        ids = np.sort(id_arr)
        repeated = ids[1:][ids[1:] == ids[:-1]]
        if repeated.size:
            raise PGSolverFormatError(f"{source}: vertex {int(repeated[0])} is declared more than once")
        gaps = np.flatnonzero(ids != np.arange(ids.shape[0]))
        missing = int(gaps[0]) if gaps.size else ids.shape[0]
        raise PGSolverFormatError(f"{source}: vertex {missing} is never declared (ids run to {n - 1})")
    counts = np.bincount(id_arr, minlength=n)
    if (counts > 1).any():
        dup = int(np.flatnonzero(counts > 1)[0])
        raise PGSolverFormatError(f"{source}: vertex {dup} is declared more than once")
    dst = rows.dst
    if dst.max() >= n:
        bad = int(np.flatnonzero(dst >= n)[0])
        row = int(np.searchsorted(np.cumsum(rows.lengths), bad, side="right"))
        raise PGSolverFormatError(
            f"{source}, line {rows.line_numbers[row]}: successor {int(dst[bad])} is not a declared vertex"
        )
    owner = np.zeros(n, dtype=np.int8)
    owner[id_arr] = rows.owners
    priority = np.zeros(n, dtype=np.int64)
    priority[id_arr] = rows.prios
    if _rows_are_csr(id_arr, rows.lengths, dst):
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(rows.lengths, out=indptr[1:])
        return GameGraph(owner, indptr, dst), priority
    return GameGraph.from_edges(owner, np.repeat(id_arr, rows.lengths), dst), priority


def _rows_are_csr(ids: np.ndarray, lengths: np.ndarray, dst: np.ndarray) -> bool:
    """True when the file lists vertices 0, 1, ... in order, each with rising successors: already a CSR.

    The usual layout (every writer we know emits it); the game is then built
    without sorting or de-duplicating the edges.
    """
    if ids.shape[0] == 0 or ids[0] != 0 or (np.diff(ids) != 1).any():
        return False
    rising = np.diff(dst) > 0
    row_ends = np.cumsum(lengths)[:-1]  # rising[e - 1] compares the last edge of a row with the next row's first
    rising[row_ends[(row_ends > 0) & (row_ends < dst.shape[0])] - 1] = True
    return bool(rising.all())


def read_pgsolver(path: str | os.PathLike) -> tuple[GameGraph, np.ndarray]:
    """Read a PGSolver file (labels are skipped; :func:`parse_pgsolver` keeps them).

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    game : GameGraph
    priority : int64[n]

    Raises
    ------
    PGSolverFormatError
        When the file is malformed (the message names the line) or cannot
        be read.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "g.pg"
    >>> _ = path.write_text("parity 1;\\n0 2 0 1;\\n1 1 1 0;\\n")
    >>> game, priority = read_pgsolver(path)
    >>> game.n_vertices, priority.tolist()
    (2, [2, 1])
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise PGSolverFormatError(f"cannot read {path}: {exc.strerror}") from None
    rows = _scan_pieces(data, want_labels=False)
    if rows is None:
        try:
            text = data.decode("ascii")
        except UnicodeDecodeError as exc:
            line = data[: exc.start].count(b"\n") + 1
            raise PGSolverFormatError(f"{path}, line {line}: not a text PGSolver file (byte {exc.start} is "
                                      f"{exc.object[exc.start]:#04x})") from None
        rows = _scan_lines(text, str(path), want_labels=False)
    return _assemble(rows, str(path))


def write_pgsolver(game: GameGraph, priority: np.ndarray, path: str | os.PathLike) -> None:
    """Write ``game`` with ``priority`` as a PGSolver file (header = highest id).

    Parameters
    ----------
    game : GameGraph
        The game graph.
    priority : int array (n,)
        A priority per vertex.
    path : path-like
        The file to write.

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
