"""Progress bars: on stderr for a terminal, silent for pipes (CI, --json)."""

from otg_games.progress import progress_bar, start_progress


def test_silent_when_stderr_is_not_a_terminal(capsys):
    with progress_bar(5, "frames") as bar:
        bar.update(5)
    other = start_progress(2, "figures")
    other.update()
    other.close()
    assert capsys.readouterr().err == ""


def test_shown_when_asked(capsys):
    with progress_bar(4, "frames", enabled=True) as bar:
        bar.update(4)
    assert "frames" in capsys.readouterr().err


def test_gif_rendering_stays_silent_in_a_pipe(tmp_path, capsys):
    from cases import get_world, paper_case
    from otg_games import plotting, run_on_the_go

    world = get_world("paper-2d")
    trace = run_on_the_go(world, paper_case("static"), max_steps=3)
    plotting.save_gif(trace, world, tmp_path / "t.gif")
    assert capsys.readouterr().err == "" and (tmp_path / "t.gif").exists()


class _Terminal:
    """A stand-in for stderr that says it is a terminal and keeps what is written."""

    def __init__(self):
        self.text = ""

    def isatty(self):
        return True

    def write(self, s):
        self.text += s

    def flush(self):
        pass


def test_long_runs_and_solves_show_where_they_are_on_a_terminal(monkeypatch):
    import otg_games.progress as progress
    from cases import get_world, paper_case
    from otg_games import run_on_the_go
    from otg_games.verdicts.verdict import solve_case

    terminal = _Terminal()
    monkeypatch.setattr(progress.sys, "stderr", terminal)
    import otg_games.loop as loop

    real = progress.start_progress
    at_once = lambda *a, **k: real(*a, **{**k, "delay": 0.0})  # noqa: E731
    monkeypatch.setattr(progress, "start_progress", at_once)
    monkeypatch.setattr(loop, "start_progress", at_once)
    world = get_world("paper-2d")
    trace = run_on_the_go(world, paper_case("static"))
    assert "paper-2d case static" in terminal.text and "/2000" in terminal.text  # steps out of the budget
    assert trace.outcome.value == "reached"
    terminal.text = ""
    solve_case(world, paper_case("1", world))
    assert "solving paper-2d case 1" in terminal.text and "checking the verdict" in terminal.text


def test_short_jobs_show_nothing_even_on_a_terminal(monkeypatch):
    import otg_games.progress as progress
    from cases import get_world, paper_case
    from otg_games import run_on_the_go

    terminal = _Terminal()
    monkeypatch.setattr(progress.sys, "stderr", terminal)
    run_on_the_go(get_world("paper-2d"), paper_case("static"))  # well under the 2 s delay
    assert terminal.text.strip() == ""
