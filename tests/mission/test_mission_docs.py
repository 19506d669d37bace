"""docs/mission-language.md embeds the generated reference, so documented units and ranges are enforced ones."""

from __future__ import annotations

from pathlib import Path

from executive.mission.kinds import KINDS
from executive.mission.reference import reference_markdown
from skills.spec import SKILLS

DOC = Path(__file__).resolve().parents[2] / "docs" / "mission-language.md"


def test_documented_reference_is_up_to_date() -> None:
    assert reference_markdown() in DOC.read_text(encoding="utf-8"), \
        "regenerate the reference section with: python3 -m executive.mission.reference"


def test_reference_lists_every_kind_and_skill_with_its_parameters() -> None:
    text = reference_markdown()
    for name in [*KINDS, *SKILLS]:
        assert f"#### `{name}`" in text
    for spec in SKILLS.values():
        for param in spec.params:
            assert f"| `{param.name}` |" in text
