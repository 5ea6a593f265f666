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
