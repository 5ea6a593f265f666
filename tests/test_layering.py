"""Imports point otg_games -> cases -> abstraction -> solvers, never back."""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
ORDER = ["solvers", "abstraction", "cases", "otg_games"]


def imported_packages(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module.split(".")[0]


@pytest.mark.parametrize("package", ORDER)
def test_imports_point_one_way(package):
    allowed = set(ORDER[: ORDER.index(package) + 1])
    for path in (REPO / package).rglob("*.py"):
        for name in imported_packages(path):
            if name in ORDER:
                assert name in allowed, f"{path.relative_to(REPO)} imports {name}: imports must point down"


def test_import_otg_games_does_not_import_matplotlib():
    import subprocess
    import sys

    code = "import sys, otg_games; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_every_subpackage_is_in_the_wheel():
    """pyproject's package list must cover every folder with an __init__.py (a missed one breaks `pip install .`)."""
    import fnmatch

    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib

    include = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]["find"]["include"]
    for package in ORDER:
        for init in (REPO / package).rglob("__init__.py"):
            dotted = ".".join(init.parent.relative_to(REPO).parts)
            assert any(fnmatch.fnmatch(dotted, pattern) for pattern in include), f"{dotted} is not packaged"
