"""The product game's two layouts of an environment stage's edges (padded and ranked rows) build the same game."""

from __future__ import annotations

import numpy as np
import pytest

import abstraction.product as product
from cases import build_case, build_case_spec, build_world, resolve_scenario

TINY = build_world([[0, 1.6], [0, 1.2]], 0.2, [0.2, 0.2], [1.4, 1.0], [[[0.4, 0.8], [0.0, 0.8]]], name="tiny")
DATA = __import__("pathlib").Path(__file__).resolve().parents[1] / "data"

CASES = [
    ("2a", dict(region=[[0.8, 1.2], [0.0, 1.2]], count=2, period=2)),
    ("2b", dict(region=[[0.8, 1.6], [0.0, 1.2]], count=1, max_total=2)),
    ("3", dict(count=1, max_total=2, period=2)),
    ("1", dict(region=[[0.8, 1.6], [0.0, 1.2]], count=2)),
]


def models():
    for kind, options in CASES:
        spec = build_case_spec(TINY, kind, **options)
        yield TINY, build_case(TINY, spec), spec.period
    for name in ("doorway-mover-penned.toml", "doorway-mover-blocks.toml"):
        world, spec = resolve_scenario(DATA / name)
        yield world, build_case(world, spec), 2


@pytest.mark.parametrize("collision", ["forbid", "lose"])
def test_padded_and_ranked_layouts_give_the_same_game(monkeypatch, collision):
    for world, model, period in models():
        face = model.rules.game_face(model)
        games = []
        for limit in (0.0, np.inf):  # 0: always ranked rows; inf: always padded
            monkeypatch.setattr(product, "_PAD_LIMIT", limit)
            game, _ = product.build_product_game(face, world.grid, world.static_blocked, world.start_cell,
                                                 world.goal_cell, period, collision=collision)
            games.append(game)
        ranked, padded = games
        assert np.array_equal(ranked.indptr, padded.indptr)
        assert np.array_equal(ranked.indices, padded.indices)
        assert np.array_equal(ranked.owner, padded.owner)
