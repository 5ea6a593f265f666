"""The example scripts run headless, as a user would run them."""

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_doorway_game_example(tmp_path):
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "doorway_game.py"), str(tmp_path)],
                          capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"}, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    assert "count = 1: winnable" in proc.stdout and "count = 2: not winnable" in proc.stdout
    assert (tmp_path / "blockage.json").exists() and (tmp_path / "blockage.gif").exists()


def test_custom_case_kind_example(tmp_path):
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "custom_case_kind.py"), str(tmp_path)],
                          capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"}, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "contract:" in proc.stdout and "case door" in proc.stdout and "winnable" in proc.stdout
    assert (tmp_path / "door.toml").exists()


def test_scots_vehicle_example(tmp_path):
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "scots_vehicle.py"), str(tmp_path)],
                          capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"}, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "35,772,302 transitions; winning domain 48,018 cells" in proc.stdout
    assert "value 462" in proc.stdout and "reached the target" in proc.stdout
    assert (tmp_path / "vehicle.png").stat().st_size > 10_000
