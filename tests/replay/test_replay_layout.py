"""The shipped Foxglove layout is the generated one and names only topics that exist."""

from __future__ import annotations

import json
from pathlib import Path

from bus_schemas.registry import TOPICS
from common.foxglove_channels import DERIVED_TYPES
from debug.layout import layout_json

LAYOUT = Path(__file__).resolve().parents[2] / "docs" / "foxglove-layout.json"


def topics_named(node, found: set[str]) -> set[str]:
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "topics" and isinstance(value, dict):
                found |= set(value)
            elif key in ("imageTopic", "topicToRender") and isinstance(value, str):
                found.add(value)
            elif key == "topicPath" and isinstance(value, str):
                found.add(value.split(".")[0])
            else:
                topics_named(value, found)
    elif isinstance(node, list):
        for value in node:
            topics_named(value, found)
    return found


def test_shipped_layout_is_the_generated_layout():
    assert LAYOUT.read_text() == layout_json(), "regenerate: python3 -m debug.layout docs/foxglove-layout.json"


def test_layout_names_only_bus_topics_and_their_foxglove_channels():
    known = set(TOPICS) | set(DERIVED_TYPES)
    named = topics_named(json.loads(LAYOUT.read_text()), set())
    assert named and named <= known, named - known
