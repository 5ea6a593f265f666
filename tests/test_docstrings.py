"""Docstrings are checked for content, as python-control's docstrings_test does.

For every public function and every public method of a public class (the
names in each package's ``__all__``, and what those classes define):

* a numpydoc docstring;
* a ``Parameters`` section naming exactly the signature's parameters (no
  undocumented one, no misspelt one), each described in a phrase under
  its ``name : type`` line;
* a ``Returns`` (or ``Yields``) section unless the function returns None;
* every exception the function raises itself (``raise Name(...)``) listed
  under ``Raises``.

Doctests run with the suite (``--doctest-modules``).
"""

from __future__ import annotations

import ast
import importlib
import inspect
import re
import textwrap

import pytest

PACKAGES = ["solvers", "abstraction", "cases", "otg_games"]
SECTIONS = ("Parameters", "Returns", "Yields", "Raises", "Notes", "Examples", "References", "See Also",
            "Attributes", "Warns", "Other Parameters", "Class attributes")


def sections(doc: str) -> dict[str, list[str]]:
    """Split a numpydoc docstring into its sections (the lines under each underlined header)."""
    lines = inspect.cleandoc(doc).splitlines()
    out: dict[str, list[str]] = {}
    current = "summary"
    out[current] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if i + 1 < len(lines) and line.strip() in SECTIONS and re.fullmatch(r"-{3,}", lines[i + 1].strip()):
            current = line.strip()
            out[current] = []
            i += 2
            continue
        out[current].append(line)
        i += 1
    return out


def documented_names(lines: list[str]) -> set[str]:
    """Names of the entries of a Parameters section (``a, b : type`` documents a and b)."""
    names: set[str] = set()
    for line in lines:
        if not line or line[0].isspace():
            continue
        head = line.split(" : ")[0].strip()
        for name in head.split(","):
            names.add(name.strip().lstrip("*"))
    return names


def undescribed(lines: list[str]) -> list[str]:
    """Entries of a Parameters section with no description line under them (``name : type`` alone)."""
    blank = []
    for i, line in enumerate(lines):
        if not line or line[0].isspace():
            continue
        below = lines[i + 1] if i + 1 < len(lines) else ""
        if not (below[:1].isspace() and below.strip()):
            blank.append(line.split(" : ")[0].strip())
    return blank


def raised_names(func) -> set[str]:
    """Exception class names the function raises itself (not in nested functions)."""
    try:
        source = textwrap.dedent(inspect.getsource(func))
    except (OSError, TypeError):
        return set()
    tree = ast.parse(source)
    root = tree.body[0]
    found: set[str] = set()

    def visit(node, top):
        if not top and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            return
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(exc, ast.Name) and exc.id[0].isupper():
                found.add(exc.id)
            elif isinstance(exc, ast.Attribute):
                found.add(exc.attr)
        for child in ast.iter_child_nodes(node):
            visit(child, False)

    for child in ast.iter_child_nodes(root):
        visit(child, False)
    return found


def signature_names(func) -> list[str]:
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values() if p.name not in ("self", "cls")]


def returns_none(func) -> bool:
    try:
        ann = inspect.signature(func).return_annotation
    except (TypeError, ValueError):
        return False
    return ann in (None, "None", type(None))


def public_callables():
    seen = set()
    for package in PACKAGES:
        module = importlib.import_module(package)
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isfunction(obj) and obj not in seen:
                seen.add(obj)
                yield f"{package}.{name}", obj
            elif inspect.isclass(obj) and obj.__module__.split(".")[0] in PACKAGES and obj not in seen:
                seen.add(obj)
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if isinstance(member, (staticmethod, classmethod)):
                        member = member.__func__
                    if inspect.isfunction(member) and member not in seen:
                        seen.add(member)
                        yield f"{package}.{name}.{attr}", member


CALLABLES = sorted(public_callables(), key=lambda item: item[0])


def problems(func) -> list[str]:
    doc = inspect.getdoc(func)
    if not doc:
        return ["no docstring"]
    found = []
    parts = sections(doc)
    params = signature_names(func)
    documented = documented_names(parts.get("Parameters", []))
    missing = [p for p in params if p not in documented]
    if missing:
        found.append(f"undocumented parameter(s) {missing}")
    extra = sorted(documented - set(params))
    if extra:
        found.append(f"documented but not in the signature {extra}")
    blank = undescribed(parts.get("Parameters", []))
    if blank:
        found.append(f"parameter(s) {blank} have a type but no description")
    if not returns_none(func) and "Returns" not in parts and "Yields" not in parts:
        found.append("no Returns section")
    listed = documented_names(parts.get("Raises", []))
    unlisted = sorted(raised_names(func) - listed)
    if unlisted:
        found.append(f"raises {unlisted} without listing them under Raises")
    return found


@pytest.mark.parametrize("package", PACKAGES)
def test_packages_have_docstrings_and_every_public_name_one(package):
    module = importlib.import_module(package)
    assert module.__doc__, f"{package} has no package docstring"
    missing = [name for name in module.__all__
               if (inspect.isclass(getattr(module, name)) or inspect.isfunction(getattr(module, name)))
               and not inspect.getdoc(getattr(module, name))]
    assert not missing, f"{package}: undocumented public names {missing}"


@pytest.mark.parametrize("name, func", CALLABLES, ids=[n for n, _ in CALLABLES])
def test_docstring_documents_the_signature(name, func):
    found = problems(func)
    assert not found, f"{name}: " + "; ".join(found)


def test_the_checker_catches_each_defect():
    def undocumented(a, b):
        """Summary.

        Parameters
        ----------
        a : int
        c : int

        Returns
        -------
        int
        """
        raise KeyError(a)

    found = " ".join(problems(undocumented))
    assert "undocumented parameter(s) ['b']" in found
    assert "parameter(s) ['a', 'c'] have a type but no description" in found
    assert "not in the signature ['c']" in found
    assert "raises ['KeyError']" in found

    def no_returns(a: int) -> int:
        """Summary.

        Parameters
        ----------
        a : int
        """
        return a

    assert problems(no_returns) == ["parameter(s) ['a'] have a type but no description", "no Returns section"]


def every_documented_function():
    """Every function and method defined in the packages' modules (public or not) that has a docstring."""
    import pkgutil

    seen = set()
    for package in PACKAGES:
        root = importlib.import_module(package)
        modules = [root] + [importlib.import_module(info.name)
                            for info in pkgutil.walk_packages(root.__path__, package + ".")]
        for module in modules:
            for name, obj in vars(module).items():
                if getattr(obj, "__module__", None) != module.__name__:
                    continue
                members = [(name, obj)] if inspect.isfunction(obj) else []
                if inspect.isclass(obj):
                    for attr, member in vars(obj).items():
                        member = member.__func__ if isinstance(member, (staticmethod, classmethod)) else member
                        member = member.fget if isinstance(member, property) else member
                        if inspect.isfunction(member):
                            members.append((f"{name}.{attr}", member))
                for qual, func in members:
                    if func not in seen and inspect.getdoc(func):
                        seen.add(func)
                        yield f"{module.__name__}.{qual}", func


def test_every_documented_parameter_is_described_in_a_phrase():
    """Private helpers too: a ``name : type`` line alone teaches nothing."""
    blank = [f"{name}: {', '.join(undescribed(sections(inspect.getdoc(func)).get('Parameters', [])))}"
             for name, func in every_documented_function()
             if undescribed(sections(inspect.getdoc(func)).get("Parameters", []))]
    assert not blank, "parameters without a description:\n" + "\n".join(blank)
