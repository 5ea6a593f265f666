"""PGSolver format: round trip, malformed files, and the SYNTCOMP suite."""

import numpy as np
import pytest

from solvers import (
    Parity, PGSolverFormatError, parse_pgsolver, read_pgsolver, solve_parity, verify_solution,
    write_pgsolver,
)

from tests.solvers.games import random_edges, to_game


@pytest.mark.parametrize("seed", range(5))
def test_round_trip(tmp_path, seed):
    rng = np.random.default_rng(seed)
    owner, edges = random_edges(rng, 40, dead_fraction=0.0)
    game = to_game(owner, edges)
    prio = rng.integers(0, 9, size=40)
    path = tmp_path / "g.pg"
    write_pgsolver(game, prio, path)
    back, back_prio = read_pgsolver(path)
    assert back.owner.tolist() == game.owner.tolist()
    assert back.indptr.tolist() == game.indptr.tolist()
    assert back.indices.tolist() == game.indices.tolist()
    assert back_prio.tolist() == prio.tolist()


def test_header_as_count_or_highest_id():
    body = '0 1 0 1;\n1 2 1 0 "x";\n'
    for header in ("parity 1;", "parity 2;"):
        game, prio, labels = parse_pgsolver(header + "\n" + body)
        assert game.n_vertices == 2 and prio.tolist() == [1, 2] and labels == ["", "x"]


@pytest.mark.parametrize(
    "text, words",
    [
        ("", "empty file"),
        ("parity x;\n", "line 1: expected header"),
        ("parity 2;\n0 1 0 1;\n1 1 3 0;\n", "line 3: owner must be 0 or 1"),
        ("parity 2;\n0 1 0 1;\n1 1 1 7;\n", "line 3: successor 7"),
        ("parity 2;\n0 1 0 1;\n0 1 1 0;\n", "vertex 0 is declared more than once"),
        ("parity 3;\n0 1 0 2;\n2 1 1 0;\n", "vertex 1 is never declared"),
        ("parity 1;\n0 1 0 1;\n1 1 0 0;\n2 0 0 0;\n", "line 4: vertex id 2 exceeds"),
        ("parity 2;\n0 1 0 ;\n", "line 2"),
    ],
)
def test_malformed_files_name_the_line(text, words):
    with pytest.raises(PGSolverFormatError, match=words):
        parse_pgsolver(text)


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(PGSolverFormatError, match="cannot read"):
        read_pgsolver(tmp_path / "nope.pg")


def test_every_syntcomp_game_solves_and_verifies(shared_data):
    folder = shared_data / "pgsolver" / "syntcomp"
    files = sorted(folder.glob("*.pg"))
    assert len(files) == 272, f"expected the 272 SYNTCOMP games in {folder}, found {len(files)}"
    won_by = np.zeros(2, dtype=np.int64)
    for path in files:
        game, prio = read_pgsolver(path)
        sol = solve_parity(game, prio)
        verify_solution(game, Parity(prio), sol)
        won_by += np.bincount(sol.winner, minlength=2)
    assert won_by.min() > 0  # both players win somewhere across the suite


def test_the_header_is_optional():
    from solvers import parse_pgsolver

    with_header, _, _ = parse_pgsolver("parity 1;\n0 2 0 1;\n1 1 1 0;\n")
    without, prio, _ = parse_pgsolver("0 2 0 1;\n1 1 1 0;\n")
    assert without.indices.tolist() == with_header.indices.tolist() and prio.tolist() == [2, 1]


def test_huge_numbers_and_binary_files_are_format_errors(tmp_path):
    from solvers import parse_pgsolver, read_pgsolver

    with pytest.raises(PGSolverFormatError, match="line 2: priority 9+\\.\\.\\. does not fit"):
        parse_pgsolver("parity 1;\n0 99999999999999999999999 0 1;\n1 1 1 0;\n")
    binary = tmp_path / "x.pg"
    binary.write_bytes(b"parity 1;\n\x00\xff\xfe garbage")
    with pytest.raises(PGSolverFormatError, match="line 2: not a text PGSolver file"):
        read_pgsolver(binary)


# --- the vectorised reader against the line reader ---------------------------------------------------------

from hypothesis import given, settings, strategies as st  # noqa: E402

from solvers.pgsolver import _assemble, _scan_bytes, _scan_lines  # noqa: E402


def _outcome(rows, text):
    """What a reader makes of ``text``: the game and labels, or the error message."""
    try:
        game, prio = _assemble(rows if rows is not None else _scan_lines(text, "<s>", True), "<s>")
    except PGSolverFormatError as exc:
        return ("error", str(exc))
    return ("game", game.owner.tolist(), game.indptr.tolist(), game.indices.tolist(), prio.tolist())


@st.composite
def pgsolver_texts(draw):
    """Valid files in many layouts: spacing, commas or blanks, labels, comments, start lines, CRLF."""
    n = draw(st.integers(1, 8))
    blank = st.sampled_from([" ", "  ", "\t", " \t "])
    lines = []
    if draw(st.booleans()):
        lines.append(draw(st.sampled_from(["// a comment", "# another", "  // 1 2 3;"])))
    if draw(st.booleans()):
        lines.append(f"parity {draw(st.sampled_from([n, n - 1]))};")
    if draw(st.booleans()):
        lines.append("start 0;")
    order = draw(st.permutations(range(n)))
    for v in order:
        succ = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=4))
        seps = [draw(st.sampled_from([",", ", ", " ", " , "])) for _ in succ[1:]]
        succ_text = str(succ[0]) + "".join(s + str(t) for s, t in zip(seps, succ[1:]))
        label = draw(st.sampled_from(["", ' "x"', ' "a b;c,1 2"', '"7"', ' ""']))
        lead, mid, tail = draw(blank) if draw(st.booleans()) else "", draw(blank), draw(st.sampled_from(["", " "]))
        lines.append(f"{lead}{v}{mid}{draw(st.integers(0, 10**12))}{draw(blank)}{draw(st.integers(0, 1))}"
                     f"{draw(blank)}{succ_text}{label}{tail};{tail}")
        if draw(st.integers(0, 5)) == 0:
            lines.append(draw(st.sampled_from(["", "   ", "# mid 3 4;", "start 1;"])))
    end = draw(st.sampled_from(["\n", "\r\n"]))
    return end.join(lines) + draw(st.sampled_from(["", end]))


@settings(max_examples=300, deadline=None)
@given(pgsolver_texts())
def test_the_vectorised_reader_reads_what_the_line_reader_reads(text):
    rows = _scan_bytes(text.encode(), want_labels=True)
    assert rows is not None, "the common layout should take the fast path"
    assert _outcome(rows, text) == _outcome(None, text)
    assert rows.labels == _scan_lines(text, "<s>", True).labels


@settings(max_examples=400, deadline=None)
@given(pgsolver_texts(), st.data())
def test_a_damaged_file_gets_the_same_answer_either_way(text, data):
    """Mutate bytes: the fast path either declines or agrees (same game, or the line reader's message)."""
    raw = bytearray(text.encode())
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(raw) - 1))
        raw[i] = ord(data.draw(st.sampled_from(list('0123456789 ,;"\n\r\tx#/-'))))
    damaged = raw.decode()
    rows = _scan_bytes(bytes(raw), want_labels=True)
    if rows is None:
        return  # the line reader decides
    try:
        reference = _scan_lines(damaged, "<s>", True)
    except PGSolverFormatError as exc:
        pytest.fail(f"the fast path accepted a line the line reader rejects: {exc}")
    assert _outcome(rows, damaged) == _outcome(reference, damaged)
    assert rows.labels == reference.labels


def test_malformed_files_get_the_line_readers_message_through_read(tmp_path):
    path = tmp_path / "bad.pg"
    path.write_text("parity 2;\n0 1 0 1;\n1 1 1 0 x;\n2 0 0 0;\n")
    with pytest.raises(PGSolverFormatError, match="line 3"):
        read_pgsolver(path)
    path.write_text("0 1 0 1;\n1 1 1 7;\n")  # no header: the line number must still be right
    with pytest.raises(PGSolverFormatError, match="line 2: successor 7"):
        read_pgsolver(path)


@settings(max_examples=100, deadline=None)
@given(pgsolver_texts(), st.integers(8, 64))
def test_reading_in_pieces_is_reading_at_once(text, piece):
    import solvers.pgsolver as pg

    data = text.encode()
    whole = _scan_bytes(data, want_labels=True)
    old = pg._PIECE_BYTES
    pg._PIECE_BYTES = piece  # tiny pieces: many cuts, some beside comments, headers and start lines
    try:
        pieces = pg._scan_pieces(data, want_labels=True)
    finally:
        pg._PIECE_BYTES = old
    if pieces is None:
        return  # a piece the fast path declines: the line reader reads the file (tested above)
    assert _outcome(pieces, text) == _outcome(whole, text)
    assert pieces.labels == whole.labels and pieces.declared == whole.declared


def test_a_huge_vertex_id_is_a_clear_error_without_a_huge_allocation(tmp_path):
    """One id of 3e9 among two vertices: the missing ids are named, nothing of 3e9 entries is allocated."""
    import resource

    text = "0 1 0 3000000000;\n3000000000 1 1 0;\n"
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(PGSolverFormatError, match="vertex 1 is never declared"):
        parse_pgsolver(text)
    path = tmp_path / "huge.pg"
    path.write_text(text)
    with pytest.raises(PGSolverFormatError, match="vertex 1 is never declared"):
        read_pgsolver(path)
    with pytest.raises(PGSolverFormatError, match="vertex 3000000000 is declared more than once"):
        parse_pgsolver(text + "3000000000 1 1 0;\n")
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 500 * 1024  # KiB: under 500 MB


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 8), st.data())
def test_a_file_already_in_csr_order_builds_the_game_edges_would(n, data):
    """Vertices 0, 1, ... in order with successor rows that may rise, repeat or fall: the direct CSR
    build and the sort-and-deduplicate build give one game."""
    from solvers import GameGraph

    rows_text, src, dst = [], [], []
    for v in range(n):
        succ = data.draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=4))
        if data.draw(st.booleans()):
            succ = sorted(set(succ))
        rows_text.append(f"{v} {v % 3} {v % 2} {','.join(map(str, succ))};")
        src += [v] * len(succ)
        dst += succ
    text = "\n".join(rows_text) + "\n"
    game, _ = _assemble(_scan_bytes(text.encode(), want_labels=False), "<s>")
    reference = GameGraph.from_edges(np.arange(n) % 2, np.array(src), np.array(dst))
    assert game.indptr.tolist() == reference.indptr.tolist()
    assert game.indices.tolist() == reference.indices.tolist()
    assert game.owner.tolist() == reference.owner.tolist()


def test_from_edges_in_order_and_out_of_order_agree():
    from solvers import GameGraph

    rng = np.random.default_rng(3)
    src, dst = rng.integers(0, 50, 400), rng.integers(0, 50, 400)
    owner = rng.integers(0, 2, 50)
    order = np.lexsort((dst, src))
    keys = np.unique(src[order] * 50 + dst[order])
    shuffled = GameGraph.from_edges(owner, src, dst)
    ordered = GameGraph.from_edges(owner, keys // 50, keys % 50)  # sorted and distinct: no sort, no division
    assert shuffled.indptr.tolist() == ordered.indptr.tolist()
    assert shuffled.indices.tolist() == ordered.indices.tolist()
