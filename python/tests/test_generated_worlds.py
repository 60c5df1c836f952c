"""Generated worlds from Python: sonarq.World.generate(kind, seed, **params), specs
gen:<kind>:<seed>[:key=value...] wherever a world is taken, and families in train."""

from __future__ import annotations

import numpy as np
import pytest
import sonarq

KINDS = ["maze", "rooms", "hall", "network"]


@pytest.mark.parametrize("kind", KINDS)
def test_one_seed_gives_one_world_and_another_seed_another(kind: str) -> None:
    a = sonarq.World.generate(kind, 4)
    b = sonarq.World.generate(kind, 4)
    assert np.array_equal(a.segments, b.segments) and a.start == b.start
    assert a.name == a.source == f"gen:{kind}:4"
    c = sonarq.World.generate(kind, 5)
    assert a.segments.shape != c.segments.shape or not np.array_equal(a.segments, c.segments)


def test_parameters_are_keywords_and_the_spec_names_them() -> None:
    w = sonarq.World.generate("maze", 3, width=1.4, cols=8)
    assert w.source == "gen:maze:3:cols=8:width=1.4"
    again = sonarq.World.load("gen:maze:3:width=1.4:cols=8")
    assert np.array_equal(w.segments, again.segments)
    x_min, y_min, x_max, y_max = w.bounds
    assert x_max - x_min == pytest.approx(8 * 1.4 + 9 * 0.2)
    assert y_max - y_min == pytest.approx(5 * 1.4 + 6 * 0.2), "rows keeps its default, 5"
    assert set(sonarq.World.generated_kinds()) == set(KINDS)
    assert sonarq.World.generated_kinds()["maze"]["width"] == (2.0, 1.0, 5.0)


def test_an_env_starts_free_in_every_kind() -> None:
    for kind in KINDS:
        env = sonarq.Env(f"gen:{kind}:1", seed=0)
        readings = env.reset()
        assert min(readings) > 0.25, (kind, readings)


def test_bad_kinds_and_parameters_are_value_errors_naming_them() -> None:
    with pytest.raises(ValueError, match=r'"tunnel".*maze, rooms, hall, network'):
        sonarq.World.generate("tunnel", 1)
    with pytest.raises(ValueError, match=r"maze\.width = 0\.3.*\[1, 5\]"):
        sonarq.World.generate("maze", 1, width=0.3)
    with pytest.raises(ValueError, match=r'"depth"'):
        sonarq.World.generate("hall", 1, depth=2)
    with pytest.raises(TypeError, match=r"maze\.width"):
        sonarq.World.generate("maze", 1, width="wide")
    with pytest.raises(ValueError, match=r'"tunnel"'):
        sonarq.World.load("gen:tunnel:1")


def test_train_takes_specs_and_families() -> None:
    one = sonarq.train(world="gen:maze:3", steps=1000, seed=2)
    assert one["world_source"] == "gen:maze:3"
    many = sonarq.train(world=["gen:hall:0..2", "corridor"], steps=1500, seed=2)
    assert [w["source"] for w in many["worlds"]] == ["gen:hall:0", "gen:hall:1", "shipped:corridor"]
    again = sonarq.train(world="gen:maze:3", steps=1000, seed=2)
    assert again["failures"] == one["failures"] and again["distance_m"] == one["distance_m"]
