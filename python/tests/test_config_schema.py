"""The one configuration schema: every key ``--print-config`` shows is reachable from a TOML file,
from a config dict and from Python keywords, with the same meaning (the CLI side of the same walk
is ``crates/sonarq-cli/tests/cli/schema.rs``)."""

from __future__ import annotations

import json
from typing import Any

import pytest
import sonarq

# The other value each string key can take (every string key must be listed: a new one fails).
ALTERNATIVES = {
    "learner": "grid",
    "agent.policy": "softmax",
    "linear.traces": "accumulating",
    "env.sonar.reduction": "mean",
    "env.sonar.caster": "query_pipeline",
    "record.compression": "lz4",
    "coding.scale": "log",
    "live.address": "localhost",
    "live.rate": "max",
    "task": "goal",
    "goal.coordination": "arbitrated",
    "goal.task.source": "drawn",
    "goal.task.guidance": "planned",
}


def leaves(tree: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """Every (dotted key, value) whose value is not a table (a tagged table, such as a footprint's
    ``kind = "polygon"`` with its points, is one value)."""
    out = []
    for key, value in tree.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict) and "kind" not in value:
            out += leaves(value, path + ".")
        else:
            out.append((path, value))
    return out


def other(key: str, value: Any) -> Any:
    """A different value of the same type (arrays: their first number moved)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    if isinstance(value, float):
        return value + 0.125
    if isinstance(value, str):
        assert key in ALTERNATIVES, f"no alternative value listed for the string key {key}"
        return ALTERNATIVES[key]
    if isinstance(value, dict):
        name, inner = next((k, v) for k, v in value.items() if k != "kind")
        return {**value, name: other(f"{key}.{name}", inner)}
    if isinstance(value, (list, tuple)) and not value:
        return [0.125, 0.0, 0.0]  # an empty list (no reward terms): one value per default action
    if isinstance(value, (list, tuple)) and value:
        value = list(value)
        first = value[0]
        if isinstance(first, dict):
            name, inner = next(iter(first.items()))
            return [{**first, name: other(key, inner)}, *value[1:]]
        return [other(key, first), *value[1:]]
    raise AssertionError(f"{key}: no other value for {value!r}")


def nested(key: str, value: Any) -> dict[str, Any]:
    parts = key.split(".")
    tree: Any = value
    for part in reversed(parts):
        tree = {part: tree}
    return tree


def toml_text(key: str, value: Any) -> str:
    """A TOML file setting ``key`` (arrays of tables written inline)."""

    def literal(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(literal(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {literal(x)}" for k, x in v.items()) + " }"
        return repr(v)

    *table, leaf = key.split(".")
    header = f"[{'.'.join(table)}]\n" if table else ""
    return f"{header}{leaf} = {literal(value)}\n"


def at(tree: dict[str, Any], key: str) -> Any:
    for part in key.split("."):
        tree = tree[part]
    return plain(tree)


def plain(value: Any) -> Any:
    """Tuples as lists, as JSON sees them."""
    return json.loads(json.dumps(value))


def test_every_key_means_the_same_from_toml_a_dict_and_keywords(tmp_path) -> None:
    defaults = sonarq.config()
    keys = leaves(defaults)
    assert len(keys) > 40, "the walk sees the whole schema"
    for key, value in keys:
        changed = other(key, value)
        file = tmp_path / "c.toml"
        file.write_text(toml_text(key, changed))
        by_file = sonarq.config(config=file, validate=False)
        by_dict = sonarq.config(config=nested(key, changed), validate=False)
        by_keywords = sonarq.config(validate=False, **nested(key, changed))
        assert by_file == by_dict == by_keywords, key
        assert at(by_file, key) == plain(changed), key
        assert by_file != defaults, f"{key}: the change landed somewhere"


def test_unknown_and_mistyped_keys_are_type_errors_naming_the_key() -> None:
    with pytest.raises(TypeError, match=r"agent\.etaa"):
        sonarq.config(agent={"etaa": 1.0})
    with pytest.raises(TypeError, match=r"env\.sonar\.rays"):
        sonarq.config(env={"sonar": {"rays": "five"}})
    with pytest.raises(ValueError, match=r"`agent\.policy`.*random"):
        sonarq.config(agent={"policy": "random"})
    with pytest.raises(ValueError, match=r"env\.sonar\.rays"):
        sonarq.config(env={"sonar": {"rays": 2**64}})
    with pytest.raises(TypeError, match="config"):
        sonarq.config(config=42)
