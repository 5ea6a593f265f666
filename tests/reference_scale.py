"""How many random worlds the reference checks draw: the suite's own number times ``OTG_REFERENCE_SCALE``.

The suite (``python -m pytest``) runs each check against the explicit
product game on enough random worlds to catch a wrong method quickly; the
full reference check runs the same tests on more, for example
``OTG_REFERENCE_SCALE=14 python -m pytest tests/cases/test_gap_routes.py``
(README: "Checked against the reference").
"""

from __future__ import annotations

import os


def _scale() -> int:
    text = os.environ.get("OTG_REFERENCE_SCALE", "1")
    if not text.isdigit() or int(text) < 1:
        raise ValueError(f"OTG_REFERENCE_SCALE must be a whole number of at least 1, got {text!r}")
    return int(text)


SCALE = _scale()


def scaled(n: int) -> int:
    """``n`` times the scale."""
    return n * SCALE
