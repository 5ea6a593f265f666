"""The README's mission example runs as written and says what the README says it says."""

from __future__ import annotations

import re
from pathlib import Path


def test_readme_mission_example():
    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    code = re.search(r"## Missions.*?```python\n(.*?)```", text, re.S).group(1)
    ns: dict = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["verdicts"] == {"reach": False, "avoid": True, "sequence": True, "patrol": True, "respond": True,
                              "persist": True, "finite": True, "ltl": True, "streett": False}
    report = ns["trace"].mission
    assert report["violations"] == [] and min(report["visit_counts"][k] for k in ("home", "dock")) > 10
