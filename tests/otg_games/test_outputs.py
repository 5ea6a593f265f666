"""Outputs are never lost or corrupted: atomic writes, no clobbering unasked, one writer, a full disk is exit 2."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from otg_games.cli import main
from otg_games.outputs import OutputError, OutputLock, atomic_text, atomic_write, check_output


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".partial" in p.name or p.name.endswith(".lock"))


def test_an_interrupted_write_keeps_the_old_file_and_leaves_nothing_beside(tmp_path):
    target = tmp_path / "trace.json"
    atomic_text(target, "old")

    def half_then_interrupt(tmp: Path) -> None:
        tmp.write_text("{\"half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, half_then_interrupt)
    assert target.read_text() == "old" and _leftovers(tmp_path) == []


def test_a_full_disk_is_one_clear_error_and_the_old_file_stays(tmp_path, monkeypatch):
    target = tmp_path / "trace.json"
    atomic_text(target, "good")
    real_fsync = os.fsync

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OutputError, match="No space left on device"):
        atomic_text(target, "x" * 100_000)
    monkeypatch.setattr(os, "fsync", real_fsync)
    assert target.read_text() == "good" and _leftovers(tmp_path) == []


@pytest.fixture
def tiny_disk(tmp_path):
    """A 64 KiB tmpfs (needs root and mount; skipped with the reason where the machine lacks them)."""
    folder = tmp_path / "tiny"
    folder.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here ({done.stderr.decode().strip() or 'mount failed'})")
    yield folder
    subprocess.run(["umount", str(folder)], check=False)


def test_a_trace_on_a_full_disk_keeps_the_good_file(tiny_disk, capsys):
    good = tiny_disk / "t.json"
    assert main(["simulate", "paper-2d", "--case", "static", "--trace", str(good)]) == 0
    before = good.read_bytes()
    json.loads(before)
    (tiny_disk / "filler").write_bytes(b"\0" * (64 * 1024 - len(before) - 8 * 1024))
    assert main(["simulate", "paper-2d", "--case", "4", "--max-steps", "300", "--trace", str(good), "--force"]) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and err.count("\n") == 1 and "Traceback" not in err
    assert good.read_bytes() == before and _leftovers(tiny_disk) == []


def test_stdout_on_a_full_device_is_exit_2_with_one_line():
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "otg_games.cli", "worlds", "--json"], stdout=full,
                              stderr=subprocess.PIPE, text=True)
    assert done.returncode == 2, done.stderr
    assert "No space left on device" in done.stderr and done.stderr.count("\n") == 1


def test_an_existing_output_is_refused_unless_forced(tmp_path, capsys):
    trace = tmp_path / "t.json"
    trace.write_text("precious")
    assert main(["simulate", "paper-2d", "--case", "static", "--trace", str(trace)]) == 2
    assert "exists; pass --force" in capsys.readouterr().err and trace.read_text() == "precious"
    assert main(["simulate", "paper-2d", "--case", "static", "--trace", str(trace), "--force"]) == 0
    assert json.loads(trace.read_text())["summary"]["outcome"] == "reached"
    with pytest.raises(OutputError, match="exists"):
        check_output(trace, "--out")


def test_an_interrupted_paper_run_keeps_an_index_of_its_finished_figures(tmp_path, monkeypatch):
    from otg_games import paper, plotting

    made = []
    real = plotting.save_frame

    def save_then_stop(*args, **kwargs):
        if made:
            raise KeyboardInterrupt
        made.append(real(*args, **kwargs))

    monkeypatch.setattr(plotting, "save_frame", save_then_stop)
    with pytest.raises(KeyboardInterrupt):
        paper.make_paper_figures(tmp_path, kinodynamic=False)
    index = (tmp_path / "index.html").read_text()
    assert "setup-paper-2d.png" in index and "setup-paper-3d-a.png" not in index
    assert sorted(p.name for p in tmp_path.iterdir()) == ["README.md", "index.html", "setup-paper-2d.png"]
    assert main(["paper", "--out", str(tmp_path)]) == 2  # a folder with an earlier run's index needs --force


def test_a_second_writer_is_refused_while_the_first_holds_the_lock(tmp_path):
    target = tmp_path / "runs.csv"
    with OutputLock(target, "--out"):
        holder = subprocess.run([sys.executable, "-c", (
            "import sys; from otg_games.outputs import OutputLock, OutputError\n"
            f"try:\n    OutputLock({str(target)!r}, '--out').acquire()\n"
            "except OutputError as e:\n    print(e); sys.exit(3)\n")], capture_output=True, text=True)
        assert holder.returncode == 3 and f"pid {os.getpid()}" in holder.stdout
    with OutputLock(target):  # released: the next writer takes it
        pass
    assert _leftovers(tmp_path) == []


def test_a_damaged_or_foreign_trace_is_refused_before_drawing(tmp_path, capsys):
    good = tmp_path / "t.json"
    assert main(["simulate", "paper-2d", "--case", "1", "--trace", str(good)]) == 0
    data = json.loads(good.read_text())
    cases = {"short.json": dict(data, positions=data["positions"][:3]),
             "positions.json": dict(data, positions="abc"),
             "cells.json": dict(data, cells=[True] * len(data["cells"])),
             "index.json": dict(data, env_index=[99] * len(data["env_index"]))}
    words = {"short.json": "each step needs one of each", "positions.json": "'positions' must be a list",
             "cells.json": "'cells' must be whole numbers", "index.json": "points past its environment states"}
    for name, content in cases.items():
        (tmp_path / name).write_text(json.dumps(content))
        capsys.readouterr()
        assert main(["plot", str(tmp_path / name), "--png", str(tmp_path / "x.png")]) == 2
        err = capsys.readouterr().err
        assert words[name] in err and err.count("\n") == 1
    assert main(["plot", str(good), "--world", "paper-3d-a", "--png", str(tmp_path / "x.png")]) == 2
    assert "the trace is 2D but paper-3d-a is 3D" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_ctrl_c_during_a_sweep_keeps_the_finished_runs_in_one_line_and_no_dask_traceback(tmp_path):
    import signal
    import time

    out = tmp_path / "runs.csv"
    proc = subprocess.Popen([sys.executable, "-m", "otg_games.cli", "sweep", "paper-2d", "--case", "2a", "--runs",
                             "2000", "--workers", "1", "--chunk", "10", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            # a suite started in the background (``cmd &``) inherits SIGINT ignored, and Python
                            # then never raises KeyboardInterrupt: give the sweep the terminal's default
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:  # until some chunks are written beside the target
        partial = [p for p in tmp_path.iterdir() if ".partial" in p.name]
        if partial and partial[0].stat().st_size > 1500:
            break
        time.sleep(0.2)
    # 2,000 runs take minutes: far more than can finish before the signal (400 once did, on a quiet machine)
    assert proc.poll() is None, "the sweep finished before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        raise AssertionError(f"the sweep did not stop within 120 s of Ctrl-C; its stderr: {err[-2000:]}") from None
    assert proc.returncode == 130
    assert err.count("\n") == 1 and "finished runs kept in" in err and "Traceback" not in err, err
    kept = int(err.split("interrupted; ")[1].split(" finished")[0])
    assert len(out.read_text().splitlines()) == kept + 1 and _leftovers(tmp_path) == []
