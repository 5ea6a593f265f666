"""Every public name of every package has a docstring (doctests run with the suite)."""

import importlib
import inspect

import pytest

PACKAGES = ["solvers", "abstraction", "cases", "otg_games"]


@pytest.mark.parametrize("package", PACKAGES)
def test_public_names_are_documented(package):
    module = importlib.import_module(package)
    assert module.__doc__, f"{package} has no package docstring"
    missing = []
    for name in module.__all__:
        obj = getattr(module, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            if not inspect.getdoc(obj):
                missing.append(name)
    assert not missing, f"{package}: undocumented public names {missing}"
